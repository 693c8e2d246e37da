# Tagged linear dashpots (createInteractionGroupTagged(LinearDashpotPrms, tag1, mask1, tag2,
# mask2)): three pairs of NRotSpheres (unequal radii) with tags (1,2), (2,2) and (1,3) collide
# in 3D under an elastic law for all pairs; the dashpot acts only on tag pairs (1,2) (and (2,1)).
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
tags = [(1, 2), (2, 2), (1, 3)]
for k, (ta, tb) in enumerate(tags):
    y = -6.0 + 6.0 * k
    for j, (x, r, m, vx, t) in enumerate(((-1.3, 1.0, 1.0, 0.8, ta), (1.2, 0.6, 0.5, -1.0, tb))):
        p = NRotSphere(id=2 * k + j, posn=Vec3(x, y + 0.2 * j, 0.1 * j), radius=r, mass=m)
        p.setTag(t)
        p.setLinearVelocity(Vec3(vx, 0.05 * j, 0.0))
        sim.createParticle(p)
sim.createInteractionGroup(NRotElasticPrms(name="el", normalK=1000.0, scaling=False))
sim.createInteractionGroupTagged(LinearDashpotPrms(name="dash", damp=2.0, cutoff=1.1), 2, -1, 1, -1)
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
