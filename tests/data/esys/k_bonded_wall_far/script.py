# NRotBondedWall: a wall (normal +y) bonded to tag 1 pulled up obliquely; the tagged particle id 1
# is farther than gridSpacing from it, so it is not bonded (ESyS takes only the particles near
# the plane at each update); id 2 (tag 3) meets it elastically. A second wall (normal +x) with
# tagMask (NRotBondedWallPrms(name, wallName, normalK, particleTag=2, tagMask=2)) is bonded to
# id 3 (tag 6) and pushed. Rows "step id x y z vx vy vz".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(600)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (0.0, 0.5, 0.0), 0.5, 1), (1, (3.0, 4.0, 0.0), 0.5, 1), (2, (6.0, 0.5, 0.0), 0.5, 3),
         (3, (-1.5, 3.0, 1.0), 0.5, 6)]
for i, x, r, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="w", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createWall(name="w2", posn=Vec3(-2,0,0), normal=Vec3(1,0,0))
sim.createInteractionGroup(NRotBondedWallPrms(name="bw", wallName="w", normalK=100.0, particleTag=1))
sim.createInteractionGroup(NRotBondedWallPrms("bw2", "w2", 80.0, 2, 2))
for n in range(1, 601):
    if n <= 300:
        sim.moveWallBy("w", Vec3(0.001, 0.001, 0.0))
        sim.moveWallBy("w2", Vec3(0.001, 0.0, 0.0005))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
