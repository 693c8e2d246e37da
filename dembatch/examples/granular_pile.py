# A block of randomly packed frictional spheres released onto a bonded (rough) floor between
# two side walls; it slumps into a pile. ESyS-Particle script style; NSTEPS shortens the run.
import os

from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import RandomBoxPacker

NSTEPS = int(os.environ.get("NSTEPS", "20000"))
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.1)
sim.setNumTimeSteps(NSTEPS)
sim.setTimeStepSize(1.0e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))

packer = RandomBoxPacker(minRadius=0.2, maxRadius=0.5, cubicPackRadius=1.1, maxInsertFails=1000,
                         bBox=BoundingBox(Vec3(-3, 0, -3), Vec3(3, 6, 3)),
                         circDimList=[False, False, False], tolerance=1.0e-5)
packer.generate()
for sphere in packer.getSimpleSphereCollection():
    if sphere.getPosn()[1] < 1.1 * sphere.getRadius():
        sphere.setTag(7)  # the bottom layer is glued to the floor
    sim.createParticle(sphere)

sim.createWall(name="floor", posn=Vec3(0, 0, 0), normal=Vec3(0, 1, 0))
sim.createWall(name="left", posn=Vec3(-3, 0, 0), normal=Vec3(1, 0, 0))
sim.createWall(name="back", posn=Vec3(0, 0, -3), normal=Vec3(0, 0, 1))
sim.createInteractionGroup(NRotFrictionPrms(name="friction", normalK=1000.0, dynamicMu=0.6,
                                            shearK=100.0, scaling=True))
sim.createInteractionGroup(NRotBondedWallPrms(name="floor_bonds", wallName="floor",
                                              normalK=10000.0, particleTag=7))
sim.createInteractionGroup(NRotElasticWallPrms(name="left_wall", wallName="left",
                                               normalK=10000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="back_wall", wallName="back",
                                               normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="gravity", acceleration=Vec3(0, -9.81, 0)))
sim.createInteractionGroup(LinDampingPrms(name="damping", viscosity=0.1, maxIterations=100))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="pile", beginTimeStep=0,
                                      endTimeStep=NSTEPS, timeStepIncr=NSTEPS // 4 or 1))

print("particles", sim.getNumParticles(), flush=True)
for n in range(NSTEPS):
    sim.runTimeStep()
    if (n + 1) % (NSTEPS // 10 or 1) == 0:
        heights = [p.getPosn()[1] + p.getRadius() for p in sim.getParticleList()]
        print("step", n + 1, "pile height", "%.3f" % max(heights), flush=True)
sim.exit()
