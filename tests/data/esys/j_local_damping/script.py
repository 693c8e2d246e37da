# RotSphere oblique collisions with friction and torques, 4 spheres with spin, gravity onto an
# elastic floor; LocalDamping + RotLocalDamping (force-proportional, non-viscous damping)
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(4000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.6, 1.2, 0.1), 1.0, 1.0, (1.0, 0.0, 0.0), (0, 0, 2.0)),
         (1, (1.5, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.05), (1.0, 0, 0)),
         (2, (0.1, 3.0, 0.3), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 3.0, 0)),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0))]
for i, x, r, m, v, w in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w))
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.4,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, scaling=True))
sim.createInteractionGroup(LocalDampingPrms(name="local", viscosity=0.1))
sim.createInteractionGroup(RotLocalDampingPrms(name="rotlocal", viscosity=0.2))
for n in range(1, 4001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity(); w = p.getAngularVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2])))
sim.exit()
