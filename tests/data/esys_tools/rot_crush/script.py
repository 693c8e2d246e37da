# Tools reference (grainextract / fracextract): a small bonded RotSphere block (random packing,
# BrittleBeamPrms bonds) crushed between two walls moved each step; CheckPointer snapshots every
# 250 steps. The snapshot files this writes are recorded; ESyS's own tools ran on them.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import *
N = 3000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.1)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(1.0e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
geo = RandomBoxPacker(minRadius=0.3, maxRadius=0.8, cubicPackRadius=1.1, maxInsertFails=1000,
    bBox=BoundingBox(Vec3(-2.0, 0.0, -2.0), Vec3(2.0, 6.0, 2.0)),
    circDimList=[False, False, False], tolerance=1.0e-5)
geo.generate()
parts = geo.getSimpleSphereCollection()
sim.createParticles(parts)
sim.createConnections(ConnectionFinder(maxDist=0.005, bondTag=1, pList=parts))
sim.createWall(name="bottom", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createWall(name="top", posn=Vec3(0,6,0), normal=Vec3(0,-1,0))
sim.createInteractionGroup(BrittleBeamPrms(name="pp_bonds", youngsModulus=100000.0, poissonsRatio=0.25,
    cohesion=100.0, tanAngle=1.0, tag=1))
sim.createInteractionGroup(FrictionPrms(name="friction", youngsModulus=100000.0, poissonsRatio=0.25,
    dynamicMu=0.4, staticMu=0.6))
sim.createExclusion(interactionName1="pp_bonds", interactionName2="friction")
sim.createInteractionGroup(NRotElasticWallPrms(name="bw", wallName="bottom", normalK=100000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="tw", wallName="top", normalK=100000.0))
sim.createInteractionGroup(LinDampingPrms(name="d1", viscosity=0.01, maxIterations=50))
sim.createInteractionGroup(RotDampingPrms(name="d2", viscosity=0.01, maxIterations=50))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snap", beginTimeStep=0, endTimeStep=N, timeStepIncr=250))
print("particles", len(parts), flush=True)
for n in range(1, N + 1):
    sim.moveWallBy("top", Vec3(0, -6.0e-6, 0))
    sim.moveWallBy("bottom", Vec3(0, 6.0e-6, 0))
    sim.runTimeStep()
sim.exit()
