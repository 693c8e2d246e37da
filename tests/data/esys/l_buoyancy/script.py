# Buoyancy: spheres falling under gravity into a fluid of level 1.0 above y = 0 (-acceleration points
# up): some start above it, some partly and some fully below it; collisions, an elastic floor
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(4000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.0, 0.5, 0.0), 0.5, (0.5, 1.0, 0.2)),
         (1, (0.2, 1.5, 0.1), 0.6, (-1.0, 0.0, 0.0)),
         (2, (1.5, 0.4, -0.1), 0.5, (0.0, 2.0, 0.0)),
         (3, (2.7, 1.2, 0.0), 0.7, (-0.5, -1.0, 0.3)),
         (4, (4.0, 0.3, 0.2), 0.5, (1.0, 0.0, -0.4)),
         (5, (5.1, 0.9, -0.2), 0.6, (-1.5, 0.5, 0.0)),
         (6, (6.5, 0.6, 0.0), 0.5, (0.0, 0.0, 1.0)),
         (7, (8.0, 2.0, 0.1), 0.8, (0.7, -2.0, 0.0))]
for i, x, r, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-0.6,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=5000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=5000.0, scaling=True))
sim.createBuoyancy(BuoyancyPrms(name="buoy", acceleration=Vec3(0,-9.81,0), fluidDensity=0.2, fluidHeight=1.0))
sim.createInteractionGroup(LinDampingPrms(name="lin", viscosity=0.05, maxIterations=100))
for n in range(1, 4001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
