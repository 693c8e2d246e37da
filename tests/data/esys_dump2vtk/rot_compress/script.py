# A small rot_compress.py (ESyS-Particle 2.3.5 tutorial, section 3.2) with a CheckPointer: a bonded
# RotSphere block crushed between two walls fast enough to break bonds; snapshots every 1000 steps
# (the input of tests/test_vtk.py's comparison with ESyS's own dump2vtk).
from esys.lsm import *
from esys.lsm.util import *
from esys.lsm.geometry import *
from WallLoader import WallLoaderRunnable
NSTEPS = 4000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.0, verletDist=0.05)
sim.setNumTimeSteps(NSTEPS)
sim.setTimeStepSize(2.0e-6)
sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))
geo = RandomBoxPacker(minRadius=0.3, maxRadius=0.6, cubicPackRadius=2.2, maxInsertFails=300,
                      bBox=BoundingBox(Vec3(-1.5, 0.0, -1.5), Vec3(1.5, 4.5, 1.5)),
                      circDimList=[False, False, False], tolerance=1.0e-05)
geo.generate()
parts = geo.getSimpleSphereCollection()
sim.createParticles(parts)
sim.createConnections(ConnectionFinder(maxDist=0.005, bondTag=1, pList=parts))
sim.createWall(name="bottom_wall", posn=Vec3(0.0, 0.0, 0.0), normal=Vec3(0.0, 1.0, 0.0))
sim.createWall(name="top_wall", posn=Vec3(0.0, 4.5, 0.0), normal=Vec3(0.0, -1.0, 0.0))
sim.createInteractionGroup(BrittleBeamPrms(name="pp_bonds", youngsModulus=100000.0,
                                           poissonsRatio=0.25, cohesion=20.0, tanAngle=1.0, tag=1))
sim.createInteractionGroup(FrictionPrms(name="friction", youngsModulus=100000.0,
                                        poissonsRatio=0.25, dynamicMu=0.4, staticMu=0.6))
sim.createExclusion(interactionName1="pp_bonds", interactionName2="friction")
sim.createInteractionGroup(NRotElasticWallPrms(name="bottom_wall_repel", wallName="bottom_wall",
                                               normalK=100000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="top_wall_repel", wallName="top_wall",
                                               normalK=100000.0))
sim.createInteractionGroup(LinDampingPrms(name="damping1", viscosity=0.002, maxIterations=50))
sim.createInteractionGroup(RotDampingPrms(name="damping2", viscosity=0.002, maxIterations=50))
wall_loader1 = WallLoaderRunnable(LsmMpi=sim, wallName="top_wall", vPlate=Vec3(0.0, -2.0, 0.0),
                                  startTime=0, rampTime=200)
sim.addPreTimeStepRunnable(wall_loader1)
wall_loader2 = WallLoaderRunnable(LsmMpi=sim, wallName="bottom_wall", vPlate=Vec3(0.0, 2.0, 0.0),
                                  startTime=0, rampTime=200)
sim.addPreTimeStepRunnable(wall_loader2)
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snapshot", beginTimeStep=0,
                                      endTimeStep=NSTEPS, timeStepIncr=1000))
print("particles", len(parts), flush=True)
sim.run()
