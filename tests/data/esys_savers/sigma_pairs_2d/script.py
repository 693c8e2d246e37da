# Particle stress fields, 2D NRotSphere: NRotFriction, HertzianElastic, VWFriction and
# HertzianViscoElasticFriction groups over the same contacts (their stresses add); saved at
# steps 0, 30, 60, 90
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
NW = int(os.environ.get("NW", "1"))   # workers (default 1) split the box in x at 0
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-1.6, 1.2, 0.0), 1.0, 1.0, (3.0, 0.0, 0.0), (0, 0, 2.0)),
         (1, (0.15, 0.9, 0.0), 0.8, 0.7, (-1.0, 0.1, 0.0), (1.0, 0, -1.0)),
         (2, (0.1, 2.3, 0.0), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 0, 3.0)),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 2.0, 0.0), (0, 0, 0)),
         (4, (2.1, -1.0, 0.0), 1.0, 1.5, (-0.5, 0.0, 0.0), (0, 1.0, 0))]
for i, x, r, m, v, w in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createInteractionGroup(NRotFrictionPrms(name="nf", normalK=3000.0, dynamicMu=0.4, shearK=1000.0, scaling=True))
sim.createInteractionGroup(HertzianElasticPrms(name="he", E=10000.0, nu=0.3))
sim.createInteractionGroup(VWFrictionPrms(name="vw", normalK=1000.0, staticMu=0.4, shearK=500.0, alpha=0.5))
sim.createInteractionGroup(HertzianViscoElasticFrictionPrms(name="hv", A=0.01, E=5000.0, nu=0.3, dynamicMu=0.4, shearK=2000.0))
for k, (f, fmt) in enumerate([("sigma_d", "RAW_WITH_POS_ID"), ("sigma_xx_2d", "RAW_SERIES"),
                              ("sigma_xy_2d", "RAW_SERIES"), ("sigma_yy_2d", "SUM")]):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s_%s" % (k, f, fmt),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=90, timeStepIncr=30))
sim.run()
