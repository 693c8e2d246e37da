# ESyS-Particle reference run: mpirun -np 3 --oversubscribe esysparticle script.py (2 workers
# along x, which ESyS needs for periodicity); dembatch runs it on one process.
# RotThermalSphere with RotThermalFrictionPrms in a periodic-x box: spinning spheres of unequal
# radius collide obliquely across the periodic boundary and cross it. Rows: step id x y z vx vy
# vz wx wy wz T.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=2, mpiDimList=[2,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)), circDimList=[True, False, False])
specs = [(0, (4.3, 0.2, 0.1), 1.0, 1.0, (1.5, 0.0, 0.05), (0, 0, 2.0), 10.0),
         (1, (-3.8, -0.3, -0.1), 0.8, 0.7, (-1.2, 0.1, 0.0), (1.0, 0, 0.5), 20.0),
         (2, (3.0, 2.2, 0.3), 0.6, 0.5, (2.0, -0.5, 0.0), (0, 3.0, 0), 30.0),
         (3, (-2.5, 1.6, -0.2), 0.9, 1.5, (-0.5, 0.0, 0.1), (0, 0, -1.0), 40.0)]
for i, x, r, m, v, w, T in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTemperature(T)
    sim.createParticle(p)
sim.createInteractionGroup(RotThermalFrictionPrms(name="fr", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, diffusivity=0.5))
sim.setTimeStepSize(0.0005)
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getLinearVelocity(); w = p.getAngularVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.getTemperature())))
sim.exit()
