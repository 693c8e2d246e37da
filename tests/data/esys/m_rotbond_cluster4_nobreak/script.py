# RotBondPrms cluster of four RotSpheres of unequal radii, bonded 0-3, 0-1, 2-0 (given in that order and direction) and 3-2 (stretched from the start), mixed motion; strengths 1e6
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
N = 3000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.0001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = RotSphere(id=0, posn=Vec3(0.0, 0.0, 0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.01, 0.0, -0.005)); p.setAngularVelocity(Vec3(0.05, -0.02, 0.03)); sim.createParticle(p)
p = RotSphere(id=1, posn=Vec3(1.6, 0.0, 0.0), radius=0.6, mass=0.216); p.setLinearVelocity(Vec3(-0.01, 0.02, 0.0)); p.setAngularVelocity(Vec3(-0.03, 0.06, 0.01)); sim.createParticle(p)
p = RotSphere(id=2, posn=Vec3(0.55, 1.4, 0.0), radius=0.5, mass=0.125); p.setLinearVelocity(Vec3(0.0, -0.01, 0.015)); p.setAngularVelocity(Vec3(0.02, 0.0, -0.07)); sim.createParticle(p)
p = RotSphere(id=3, posn=Vec3(0.6, 0.5, 1.25), radius=0.45, mass=0.091125); p.setLinearVelocity(Vec3(0.005, 0.005, -0.02)); p.setAngularVelocity(Vec3(0.0, 0.04, 0.02)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 3, 1), TaggedIdConnection(0, 1, 1), TaggedIdConnection(2, 0, 1), TaggedIdConnection(3, 2, 1)])
sim.createInteractionGroup(RotBondPrms(name="bond", normalK=1e5, shearK=4e4, torsionK=4e4, bendingK=1e5, normalBrkForce=1e6, shearBrkForce=1e6, torsionBrkForce=1e6, bendingBrkForce=1e6, tag=1, scaling=True))
for fld, fn in (("potential_energy", "epot.dat"), ("count", "count.dat")):
    sim.createFieldSaver(InteractionScalarFieldSaverPrms(interactionName="bond", fieldName=fld, fileName=fn, fileFormat="SUM", beginTimeStep=0, endTimeStep=N, timeStepIncr=10))
dump(sim, 0, True)
for n in range(1, N + 1):
    sim.runTimeStep()
    if n % 10 == 0:
        dump(sim, n, True)
sim.exit()
