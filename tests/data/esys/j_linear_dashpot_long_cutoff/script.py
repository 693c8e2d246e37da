# A linear dashpot whose cut-off (1.3 (r1 + r2)) reaches beyond the Verlet range
# (r1 + r2 + verletDist): NRotSpheres of unequal radius approach from afar, collide elastically
# and part, in 3D; the dashpot acts on a pair only once the neighbour search has found it.
# NRotElasticPrms(normalK=1000) + LinearDashpotPrms(damp=1.0, cutoff=1.3), verletDist=0.1
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.1)
sim.setNumTimeSteps(4000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-2.0, 0.1, 0.0), 1.0, 1.0, (1.0, 0.0, 0.0)),
         (1, (1.5, -0.1, 0.05), 0.6, 0.5, (-1.0, 0.0, 0.0)),
         (2, (0.0, 3.5, 0.0), 0.8, 0.8, (0.0, -0.9, 0.1))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createInteractionGroup(NRotElasticPrms(name="el", normalK=1000.0, scaling=False))
sim.createInteractionGroup(LinearDashpotPrms(name="dash", damp=1.0, cutoff=1.3))
for n in range(1, 4001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
