# RotThermalSphere with RotThermalBondPrms: a chain of three spheres of unequal radius, bonded
# 0-1 and 1-2 at centre distances other than r1 + r2, with velocities and spins that stretch,
# shear, bend and twist the bonds. Rows: step id x y z vx vy vz wx wy wz T. Variant: 2D, no break
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0002)
sim.force2dComputations(True)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.9, 0.1, 0.0), 1.0, 1.0, (-0.5, 0.2, 0.0), (0.0, 0.0, 0.5), 10.0),
         (1, (0.0, 0.0, 0.0), 0.8, 0.7, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 20.0),
         (2, (1.35, 0.3, 0.0), 0.6, 0.5, (0.3, -0.6, 0.0), (0.0, 0.0, -2.0), 30.0)]
for i, x, r, m, v, w, T in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTemperature(T)
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(1, 2, 1)])
sim.createInteractionGroup(RotThermalBondPrms(name="bond", normalK=10000.0, shearK=5000.0, torsionK=1000.0, bendingK=2000.0, normalBrkForce=1.0e6, shearBrkForce=1.0e6, torsionBrkForce=1.0e6, bendingBrkForce=1.0e6, diffusivity=0.5, tag=1))
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getLinearVelocity(); w = p.getAngularVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.getTemperature())))
sim.exit()
