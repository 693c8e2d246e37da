# Particle and wall field savers, 3D NRotSphere: every scalar and vector field in each ASCII
# format 2.3.5 writes for it, tagged subsets, a wall; saved at steps 0, 20, 40, 60.
# NW workers (environment, default 1) split the box in x: the particles lie on both sides
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
NW = int(os.environ.get("NW", "1"))
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
specs = [(0, (-1.0, 0.5, 0.0), 0.5, (0.5, 1.0, 0.2), 1),
         (3, (0.05, 1.2, 0.1), 0.6, (-1.0, 0.0, 0.0), 2),
         (1, (1.2, 0.4, -0.1), 0.5, (0.0, 2.0, 0.0), 3),
         (7, (2.3, 1.0, 0.0), 0.7, (-0.5, -1.0, 0.3), 2),
         (2, (3.5, -0.1, 0.2), 0.5, (1.0, 0.0, -0.4), 6),
         (5, (4.6, 0.9, -0.2), 0.6, (-1.5, 0.5, 0.0), 0)]
for i, x, r, v, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-0.6,0), normal=Vec3(0,1,0))
sim.createWall(name="side", posn=Vec3(-1.8,0,0), normal=Vec3(1,0,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=5000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="side_el", wallName="side", normalK=3000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=5000.0, scaling=True))
S = [("id", "RAW_WITH_POS_ID"), ("tag", "RAW_SERIES"), ("radius", "DX"), ("v_abs", "MAX"),
     ("v_abs", "SUM"), ("e_kin", "SUM"), ("e_kin", "RAW_WITH_POS_ID"), ("e_kin", "MAX"),
     ("v_abs", "RAW_SERIES"), ("v_abs", "POV"), ("tag", "SUM")]
for k, (f, fmt) in enumerate(S):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=60, timeStepIncr=20))
V = [("displacement", "RAW2"), ("position", "RAW_WITH_ID"), ("force", "SUM"), ("velocity", "MAX"),
     ("velocity", "DX"), ("velocity", "RAW_SERIES"), ("force", "RAW_WITH_ID"), ("force", "MAX"),
     ("displacement", "SUM"), ("position", "RAW2")]
for k, (f, fmt) in enumerate(V):
    sim.createFieldSaver(ParticleVectorFieldSaverPrms(fieldName=f, fileName="v%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=60, timeStepIncr=20))
TS = [("v_abs", "RAW_SERIES", 2, 3), ("e_kin", "SUM", 2, 2), ("id", "RAW_WITH_POS_ID", 2, 2),
      ("v_abs", "MAX", 1, 1)]
for k, (f, fmt, t, m) in enumerate(TS):
    sim.createFieldSaver(TaggedParticleScalarFieldSaverPrms(fieldName=f, fileName="ts%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=60, timeStepIncr=20, tag=t, mask=m))
TV = [("force", "RAW_WITH_ID", 2, 3), ("velocity", "SUM", 2, 2), ("position", "RAW2", 6, 4),
      ("velocity", "RAW_SERIES", 3, 1)]
for k, (f, fmt, t, m) in enumerate(TV):
    sim.createFieldSaver(TaggedParticleVectorFieldSaverPrms(fieldName=f, fileName="tv%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=60, timeStepIncr=20, tag=t, mask=m))
for f in ("Position", "Force"):
    sim.createFieldSaver(WallVectorFieldSaverPrms(wallName=["floor", "side"], fieldName=f,
        fileName="w_" + f, fileFormat="RAW_SERIES", beginTimeStep=5, endTimeStep=95, timeStepIncr=15))
sim.run()
