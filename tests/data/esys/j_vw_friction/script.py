# Velocity-weakening friction: NRotSpheres of unequal radius sliding over each other under
# gravity onto an elastic floor, in 3D. VWFrictionPrms(normalK=1000, staticMu=0.5, shearK=500,
# alpha=0.5). (ESyS 2.3.5 builds this group as a plain "Friction" group, without alpha, with the
# time step it held when created: 0, so no shear force.)
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.0, 0.0, 0.0), 1.0, 1.0, (1.0, 0.0, 0.2)),
         (1, (0.4, 1.4, 0.1), 0.7, 0.5, (-1.5, -0.5, 0.0)),
         (2, (1.6, -0.3, -0.2), 0.8, 0.8, (-0.5, 0.3, 0.0))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-1.5,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=1000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(VWFrictionPrms(name="vw", normalK=1000.0, staticMu=0.5, shearK=500.0, alpha=0.5))
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
