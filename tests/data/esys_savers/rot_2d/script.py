# Particle field savers, 2D RotSphere with spin and friction: the rotational fields, each
# vector format, tagged subsets; saved at steps 10, 35, 60, 85
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-1.6, 1.2, 0.0), 1.0, 1.0, (1.0, 0.0, 0.0), (0, 0, 2.0), 1),
         (1, (0.15, 0.9, 0.0), 0.8, 0.7, (-1.0, 0.1, 0.0), (0, 0, -1.0), 2),
         (2, (0.1, 2.3, 0.0), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 0, 3.0), 3),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0), 2)]
for i, x, r, m, v, w, t in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.3,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, scaling=True))
S = [("e_kin", "SUM"), ("e_kin_linear", "SUM"), ("e_kin_rot", "SUM"), ("e_kin_rot", "MAX"),
     ("e_kin", "RAW_SERIES"), ("e_kin_linear", "RAW_WITH_POS_ID"), ("v_abs", "DX"), ("radius", "POV")]
for k, (f, fmt) in enumerate(S):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=10, endTimeStep=90, timeStepIncr=25))
V = [("ang_velocity", "RAW_WITH_ID"), ("ang_velocity", "SUM"), ("ang_velocity", "MAX"),
     ("velocity", "RAW2"), ("force", "DX"), ("ang_velocity", "RAW_SERIES"), ("displacement", "RAW_WITH_ID"),
     ("force", "RAW_SERIES")]
for k, (f, fmt) in enumerate(V):
    sim.createFieldSaver(ParticleVectorFieldSaverPrms(fieldName=f, fileName="v%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=10, endTimeStep=90, timeStepIncr=25))
sim.createFieldSaver(TaggedParticleScalarFieldSaverPrms(fieldName="e_kin_rot", fileName="ts0_e_kin_rot",
    fileFormat="RAW_WITH_POS_ID", beginTimeStep=10, endTimeStep=90, timeStepIncr=25, tag=2, mask=2))
sim.createFieldSaver(TaggedParticleScalarFieldSaverPrms(fieldName="e_kin", fileName="ts1_e_kin",
    fileFormat="SUM", beginTimeStep=10, endTimeStep=90, timeStepIncr=25, tag=2, mask=3))
sim.createFieldSaver(TaggedParticleVectorFieldSaverPrms(fieldName="ang_velocity", fileName="tv0_ang_velocity",
    fileFormat="RAW_SERIES", beginTimeStep=10, endTimeStep=90, timeStepIncr=25, tag=1, mask=1))
sim.createFieldSaver(TaggedParticleVectorFieldSaverPrms(fieldName="ang_velocity", fileName="tv1_ang_velocity",
    fileFormat="MAX", beginTimeStep=10, endTimeStep=90, timeStepIncr=25, tag=2, mask=2))
sim.run()
