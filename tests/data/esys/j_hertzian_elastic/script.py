# Hertzian elastic contacts: 4 NRotSpheres of unequal radius colliding obliquely in 3D under
# gravity onto an elastic floor. HertzianElasticPrms(E=1e5, nu=0.3)
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(4000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.6, 1.2, 0.1), 1.0, 1.0, (1.0, 0.0, 0.0), (0, 0, 2.0)),
         (1, (1.5, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.05), (1.0, 0, 0)),
         (2, (0.1, 3.0, 0.3), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 3.0, 0)),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0))]
for i, x, r, m, v, w in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.4,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
prms = HertzianElasticPrms(name="hertz", E=100000.0, nu=0.3)
sim.createInteractionGroup(prms)
for n in range(1, 4001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
