# Tools reference (grainextract / fracextract): a small bonded NRotSphere block (random packing,
# NRotBondPrms bonds, tags 0/1 by height) crushed between two walls moved each step, on two
# workers (two data files per snapshot); CheckPointer snapshots every 200 steps. The snapshot
# files this writes are recorded; ESyS's own tools ran on them.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import *
N = 2000
sim = LsmMpi(numWorkerProcesses=2, mpiDimList=[2,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.1)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(1.0e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
geo = RandomBoxPacker(minRadius=0.3, maxRadius=0.8, cubicPackRadius=1.1, maxInsertFails=1000,
    bBox=BoundingBox(Vec3(-2.0, 0.0, -2.0), Vec3(2.0, 6.0, 2.0)),
    circDimList=[False, False, False], tolerance=1.0e-5)
geo.generate()
parts = geo.getSimpleSphereCollection()
for p in parts:
    p.setTag(1 if p.getPosn()[1] > 3.0 else 0)
sim.createParticles(parts)
sim.createConnections(ConnectionFinder(maxDist=0.005, bondTag=2, pList=parts))
sim.createWall(name="bottom", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createWall(name="top", posn=Vec3(0,6,0), normal=Vec3(0,-1,0))
sim.createInteractionGroup(NRotBondPrms(name="pp_bonds", normalK=10000.0, breakDistance=0.01, tag=2, scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=10000.0, scaling=True))
sim.createExclusion(interactionName1="pp_bonds", interactionName2="elastic")
sim.createInteractionGroup(NRotElasticWallPrms(name="bw", wallName="bottom", normalK=100000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="tw", wallName="top", normalK=100000.0))
sim.createInteractionGroup(LinDampingPrms(name="d1", viscosity=0.01, maxIterations=50))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snap", beginTimeStep=0, endTimeStep=N, timeStepIncr=200))
print("particles", len(parts), flush=True)
for n in range(1, N + 1):
    sim.moveWallBy("top", Vec3(0, -2.0e-4, 0))
    sim.moveWallBy("bottom", Vec3(0, 2.0e-4, 0))
    sim.runTimeStep()
sim.exit()
