# RotBondPrms shear, radii 1 and 0.6, strengths 1e6 (no break); dt=1e-4, 2000 steps, bond only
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
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.0001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = RotSphere(id=0, posn=Vec3(-1.0, 0.0, 0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0, -0.01, 0)); p.setAngularVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
p = RotSphere(id=1, posn=Vec3(0.6, 0.0, 0.0), radius=0.6, mass=0.216); p.setLinearVelocity(Vec3(0, 0.01, 0)); p.setAngularVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(RotBondPrms(name="bond", normalK=100000.0, shearK=40000.0, torsionK=40000.0, bendingK=100000.0, normalBrkForce=1000000.0, shearBrkForce=1000000.0, torsionBrkForce=1000000.0, bendingBrkForce=1000000.0, tag=1, scaling=True))
dump(sim, 0, True)
for n in range(1, N + 1):
    sim.runTimeStep()
    if n % 10 == 0:
        dump(sim, n, True)
sim.exit()
