# Triggered vector field savers (MaxTriggerPrms): two spheres bouncing on an elastic floor
# under gravity; the trigger switches on when a speed exceeds 0.8 and off when all are below
# 0.3, with a ring buffer of 3 frames and a tail of 2; several triggers over the run
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(900)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
for i, x, t in [(0, (0.0, 0.6, 0.0), 1), (1, (3.0, 0.5, 0.0), 2)]:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=0.5, mass=0.125)
    p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-0.6,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=5000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
for k, fmt in enumerate(["RAW2", "SUM", "RAW_WITH_ID", "MAX", "RAW_SERIES", "DX"]):
    sim.createFieldSaver(MaxTriggerPrms(0.8, 0.3, 3, 2),
        ParticleVectorFieldSaverPrms(fieldName="velocity", fileName="trig%d" % k,
            fileFormat=fmt, beginTimeStep=0, endTimeStep=900, timeStepIncr=10))
sim.createFieldSaver(MaxTriggerPrms(1.2, 0.5, 2, 1),
    TaggedParticleVectorFieldSaverPrms(fieldName="velocity", fileName="ttrig",
        fileFormat="RAW_WITH_ID", beginTimeStep=0, endTimeStep=900, timeStepIncr=20, tag=2, mask=2))
sim.run()
