# A bonded NRotSphere block (NRotBondPrms) squeezed between two walls until bonds break, with a
# CheckPointer every 500 steps (the input of tests/test_vtk.py's comparison with ESyS's own
# dump2vtk, without -rot).
from esys.lsm import *
from esys.lsm.util import *
from esys.lsm.geometry import *
NSTEPS = 1500
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.0, verletDist=0.05)
sim.setNumTimeSteps(NSTEPS)
sim.setTimeStepSize(1.0e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))
geo = RandomBoxPacker(minRadius=0.3, maxRadius=0.6, cubicPackRadius=2.2, maxInsertFails=300,
                      bBox=BoundingBox(Vec3(-1.5, 0.0, -1.5), Vec3(1.5, 3.0, 1.5)),
                      circDimList=[False, False, False], tolerance=1.0e-05)
geo.generate()
parts = geo.getSimpleSphereCollection()
sim.createParticles(parts)
sim.createConnections(ConnectionFinder(maxDist=0.005, bondTag=2, pList=parts))
sim.createWall(name="bottom_wall", posn=Vec3(0.0, 0.0, 0.0), normal=Vec3(0.0, 1.0, 0.0))
sim.createWall(name="top_wall", posn=Vec3(0.0, 3.0, 0.0), normal=Vec3(0.0, -1.0, 0.0))
sim.createInteractionGroup(NRotBondPrms(name="bonds", normalK=1000.0, breakDistance=0.02, tag=2,
                                        scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="repel", normalK=1000.0, scaling=True))
sim.createExclusion(interactionName1="bonds", interactionName2="repel")
sim.createInteractionGroup(NRotElasticWallPrms(name="bottom_wall_repel", wallName="bottom_wall",
                                               normalK=1000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="top_wall_repel", wallName="top_wall",
                                               normalK=1000.0))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snapshot", beginTimeStep=0,
                                      endTimeStep=NSTEPS, timeStepIncr=500))
for n in range(NSTEPS):
    sim.moveWallBy("top_wall", Vec3(0.0, -0.0005, 0.0))
    sim.moveWallBy("bottom_wall", Vec3(0.0, 0.0005, 0.0))
    sim.runTimeStep()
print("particles", len(parts), flush=True)
sim.exit()
