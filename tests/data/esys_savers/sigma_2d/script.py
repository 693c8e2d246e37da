# Particle stress fields (sigma_xx_2d, sigma_xy_2d, sigma_yy_2d, sigma_d), 2D NRotSphere:
# elastic contacts, a bond, a floor wall (non-zero stress) and gravity (none); saved at steps
# 0, 30, 60, 90
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
NW = int(os.environ.get("NW", "1"))   # workers (default 1) split the box in x at 0
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-1.6, 1.2, 0.0), 1.0, 1.0, (1.0, 0.0, 0.0), 1),
         (1, (0.15, 0.9, 0.0), 0.8, 0.7, (-1.0, 0.1, 0.0), 2),
         (2, (0.1, 2.3, 0.0), 0.6, 0.5, (0.0, -1.5, 0.0), 3),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), 2),
         (4, (2.35, -1.1, 0.0), 1.0, 1.5, (0.3, 0.0, 0.0), 1)]
for i, x, r, m, v, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.3,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createConnections([TaggedIdConnection(3, 4, 1)])
sim.createInteractionGroup(NRotBondPrms(name="bond", normalK=5000.0, breakDistance=10.0, tag=1, scaling=False))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=20000.0, scaling=True))
sim.createExclusion("bond", "elastic")
F = ["sigma_xx_2d", "sigma_xy_2d", "sigma_yy_2d", "sigma_d"]
for k, f in enumerate(F):
    for fmt in ("RAW_WITH_POS_ID", "RAW_SERIES", "SUM"):
        sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s_%s" % (k, f, fmt),
            fileFormat=fmt, beginTimeStep=0, endTimeStep=90, timeStepIncr=30))
sim.createFieldSaver(TaggedParticleScalarFieldSaverPrms(fieldName="sigma_d", fileName="t_sigma_d",
    fileFormat="SUM", beginTimeStep=0, endTimeStep=90, timeStepIncr=30, tag=2, mask=2))
sim.run()
