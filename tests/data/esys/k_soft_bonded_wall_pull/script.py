# NRotSoftBondedWall: particles of tag & 1 == 1 (tags 1, 3, 5; not 2) within gridSpacing of the
# wall (normal (0, 2, 0), not of unit length) get separate normal and shear springs
# (scaling=True: pi r k in 3D); the wall is pulled obliquely, then pushed back; id 6 (tagged,
# far from the wall) falls into range later; NRotElastic between the particles.
# Rows "step id x y z vx vy vz"; id 900: the wall's force and position.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1500)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (0.0, 0.5, 0.0), 0.5, 1), (1, (1.0, 0.55, 0.1), 0.5, 3), (2, (2.0, 0.5, 0.0), 0.5, 2),
         (3, (3.05, 0.6, -0.1), 0.6, 1), (4, (4.2, 0.45, 0.0), 0.45, 5),
         (5, (0.5, 1.4, 0.0), 0.4, 1), (6, (2.0, 2.4, 0.0), 0.5, 1)]
for i, x, r, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setTag(t)
    if i == 6:
        p.setLinearVelocity(Vec3(0.0, -1.5, 0.0))
    sim.createParticle(p)
sim.createWall(name="w", posn=Vec3(0,0,0), normal=Vec3(0,2,0))
sim.createInteractionGroup(NRotSoftBondedWallPrms(name="sbw", wallName="w", normalK=100.0, shearK=40.0,
                                                  particleTag=1, tagMask=1, scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
for n in range(1, 1501):
    if n <= 400:
        sim.moveWallBy("w", Vec3(0.0005, 0.001, 0.0002))
    elif n <= 800:
        sim.moveWallBy("w", Vec3(-0.001, -0.0015, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
        f = sim.getWallForce("w"); o = sim.getWallPosition("w")
        print(n, 900, ' '.join(f17(c) for c in (f[0], f[1], f[2], o[0], o[1], o[2])))
sim.exit()
