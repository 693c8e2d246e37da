# ESyS-Particle reference run: mpirun -np 3 --oversubscribe esysparticle script.py (2 workers
# along x, which ESyS needs for periodicity); dembatch runs it on one process.
# RotThermalSphere with RotThermalBondPrms across a periodic-x boundary: a bonded pair made
# across the boundary drifts through it, spinning and stretching the bond, and a free sphere
# (RotThermalElastic, excluded from the bond) meets it. Rows: step id x y z vx vy vz wx wy wz T.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=2, mpiDimList=[2,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)), circDimList=[True, False, False])
specs = [(0, (4.3, 0.0, 0.0), 0.5, 0.5, (1.0, 0.05, 0.0), (0.0, 0.0, 1.0), 10.0),
         (1, (-4.8, 0.1, 0.05), 0.45, 0.4, (0.8, -0.1, 0.02), (0.5, 0.0, 0.0), 20.0),
         (2, (2.0, 0.3, 0.0), 0.6, 0.5, (-0.8, 0.0, 0.0), (0.0, 1.0, 0.0), 30.0)]
for i, x, r, m, v, w, T in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTemperature(T)
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(RotThermalBondPrms(name="bond", normalK=10000.0, shearK=5000.0, torsionK=1000.0, bendingK=2000.0, normalBrkForce=1.0e6, shearBrkForce=1.0e6, torsionBrkForce=1.0e6, bendingBrkForce=1.0e6, diffusivity=0.5, tag=1))
sim.createInteractionGroup(RotThermalElasticPrms(name="el", normalK=10000.0, diffusivity=0.5))
sim.createExclusion("bond", "el")
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getLinearVelocity(); w = p.getAngularVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.getTemperature())))
sim.exit()
