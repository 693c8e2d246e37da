# NRotSoftBondedWall, scaling=False, servoed: applyForceToWall pulls the wall (normal +y) up with a
# force ramped to 30 then pushes it down; five particles of tag 2 bonded to it (tagMask=-1),
# one of tag 4 not; NRotElastic between the particles.
# Rows "step id x y z vx vy vz"; id 900: the wall's force and position.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1500)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (0.0, 0.5, 0.0), 0.5, 2), (1, (1.0, 0.55, 0.1), 0.5, 2), (2, (2.0, 0.5, 0.0), 0.5, 4),
         (3, (3.05, 0.6, -0.1), 0.6, 2), (4, (4.2, 0.45, 0.0), 0.45, 2), (5, (0.5, 1.4, 0.0), 0.4, 2)]
for i, x, r, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="w", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotSoftBondedWallPrms("sbw", "w", 60.0, 25.0, 2, -1, False))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
for n in range(1, 1501):
    if n <= 600:
        F = Vec3(0.3, 30.0 * n / 600.0, 0.0)
    else:
        F = Vec3(0.0, -20.0, 0.1)
    sim.applyForceToWall("sbw", F)
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
        f = sim.getWallForce("w"); o = sim.getWallPosition("w")
        print(n, 900, ' '.join(f17(c) for c in (f[0], f[1], f[2], o[0], o[1], o[2])))
sim.exit()
