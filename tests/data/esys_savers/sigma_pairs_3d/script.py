# Particle stress fields, 3D RotSphere: HertzMindlin, RotElastic and FrictionPrms groups over
# the same contacts (their stresses add); saved at steps 0, 30, 60, 90
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
NW = int(os.environ.get("NW", "1"))   # workers (default 1) split the box in x at 0
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.6, 1.2, 0.3), 1.0, 1.0, (3.0, 0.0, 0.0), (0, 0, 2.0)),
         (1, (0.15, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.2), (1.0, 0, -1.0)),
         (2, (0.1, 2.3, 0.1), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 0, 3.0)),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 2.0, 0.0), (0, 0, 0)),
         (4, (2.1, -1.0, 0.4), 1.0, 1.5, (-0.5, 0.0, 0.0), (0, 1.0, 0))]
for i, x, r, m, v, w in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w))
    sim.createParticle(p)
sim.createInteractionGroup(HertzMindlinPrms(name="hm", youngsModulus=10000.0, poissonsRatio=0.3, dynamicMu=0.4))
sim.createInteractionGroup(RotElasticPrms(name="re", normalK=3000.0, scaling=True))
sim.createInteractionGroup(FrictionPrms(name="fr", youngsModulus=5000.0, poissonsRatio=0.25, dynamicMu=0.3, staticMu=0.5))
for k, (f, fmt) in enumerate([("sigma_d", "RAW_WITH_POS_ID"), ("sigma_xx_2d", "RAW_SERIES"),
                              ("sigma_xy_2d", "RAW_SERIES"), ("sigma_yy_2d", "SUM")]):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s_%s" % (k, f, fmt),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=90, timeStepIncr=30))
sim.run()
