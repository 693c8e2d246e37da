# Particle field savers, 3D RotSphere with spin and friction, one sphere leaving the domain
# through +x during the run (it is reported until the neighbour rebuild that drops it);
# saved every 15 steps from 0 to 150
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(150)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)))
specs = [(4, (-1.6, 1.2, 0.1), 1.0, 1.0, (1.0, 0.0, 0.0), (0.3, 0, 2.0), 1),
         (1, (0.15, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.05), (1.0, 0.5, 0), 2),
         (2, (0.1, 2.3, 0.3), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 3.0, -1.0), 3),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0), 2),
         (0, (3.9, 0.0, 0.0), 0.4, 0.3, (12.0, 0.0, 0.0), (0, 0, 5.0), 4)]
for i, x, r, m, v, w, t in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.3,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, scaling=True))
for k, (f, fmt) in enumerate([("e_kin", "SUM"), ("e_kin", "RAW_WITH_POS_ID"), ("e_kin_rot", "SUM"),
                              ("id", "RAW_SERIES"), ("v_abs", "MAX"), ("e_kin_linear", "DX")]):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=150, timeStepIncr=15))
for k, (f, fmt) in enumerate([("ang_velocity", "RAW_WITH_ID"), ("displacement", "RAW2"),
                              ("force", "SUM"), ("ang_velocity", "MAX"), ("position", "RAW_SERIES")]):
    sim.createFieldSaver(ParticleVectorFieldSaverPrms(fieldName=f, fileName="v%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=150, timeStepIncr=15))
sim.createFieldSaver(TaggedParticleVectorFieldSaverPrms(fieldName="ang_velocity", fileName="tv0",
    fileFormat="RAW_WITH_ID", beginTimeStep=0, endTimeStep=150, timeStepIncr=15, tag=2, mask=6))
sim.createFieldSaver(WallVectorFieldSaverPrms(wallName="floor", fieldName="Force",
    fileName="w_Force", fileFormat="RAW_SERIES", beginTimeStep=0, endTimeStep=150, timeStepIncr=15))
sim.run()
