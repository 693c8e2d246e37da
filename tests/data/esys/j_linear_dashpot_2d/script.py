# Linear dashpot beside an elastic contact: NRotSpheres of unequal radius approach, enter the
# dashpot's range (cutoff 1.1 of r1 + r2) before touching, collide obliquely and part, in 2D (the cross section is 2 r_avg there, pi r_avg^2 in 3D).
# NRotElasticPrms(normalK=1000) + LinearDashpotPrms(damp=2.0, cutoff=1.1)
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-1.4, 0.2, 0.0), 1.0, 1.0, (1.0, 0.0, 0.0)),
         (1, (1.3, -0.1, 0.0), 0.6, 0.5, (-1.2, 0.05, 0.0)),
         (2, (0.2, 2.2, 0.0), 0.8, 0.8, (0.0, -1.0, 0.0)),
         (3, (4.0, 0.0, 0.0), 0.5, 0.3, (0.0, 0.0, 0.0))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createInteractionGroup(NRotElasticPrms(name="el", normalK=1000.0, scaling=False))
sim.createInteractionGroup(LinearDashpotPrms(name="dash", damp=2.0, cutoff=1.1))
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
