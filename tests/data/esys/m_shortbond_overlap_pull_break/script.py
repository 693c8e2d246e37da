# NRotShortBondPrms overlap_pull_break: radii 1 and 0.5, initial distance 1.2, breakDistance 0.02; dt=0.001, 2000 steps; field savers (SUM, every 10th step): potential_energy -> epot.dat, count -> count.dat
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
def f17(v): return '%.17g' % v
def dump(sim, n, rot):
    for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
        x = p.getPosn(); v = p.getVelocity()
        vals = [x[0], x[1], x[2], v[0], v[1], v[2]]
        if rot:
            w = p.getAngularVelocity(); vals += [w[0], w[1], w[2]]
        print(n, p.getId(), ' '.join(f17(c) for c in vals))
N = 2000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = NRotSphere(id=0, posn=Vec3(-1.0, 0.0, 0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
p = NRotSphere(id=1, posn=Vec3(0.2, 0.0, 0.0), radius=0.5, mass=0.125); p.setLinearVelocity(Vec3(3.0, 0.0, 0.0)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(NRotShortBondPrms(name="bond", normalK=1000.0, breakDistance=0.02, tag=1))
for fld, fn in (("potential_energy", "epot.dat"), ("count", "count.dat")):
    sim.createFieldSaver(InteractionScalarFieldSaverPrms(interactionName="bond", fieldName=fld, fileName=fn, fileFormat="SUM", beginTimeStep=0, endTimeStep=N, timeStepIncr=10))
dump(sim, 0, False)
for n in range(1, N + 1):
    sim.runTimeStep()
    if n % 10 == 0:
        dump(sim, n, False)
sim.exit()
