# Particle stress fields, 3D NRotSphere: a CappedNRotBond (capped in tension), an
# NRotShortBond between overlapping spheres and a moving elastic sphere body; saved at steps 0,
# 30, 60, 90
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
specs = [(0, (-1.6, 1.2, 0.3), 1.0, 1.0, (-2.0, 0.0, 0.0)),
         (1, (0.3, 0.9, -0.2), 0.8, 0.7, (1.0, 0.1, 0.2)),
         (2, (1.2, 1.5, 0.1), 0.6, 0.5, (0.0, -1.5, 0.0)),
         (3, (-0.5, -2.0, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(1, 2, 2)])
sim.createInteractionGroup(CappedNRotBondPrms(name="capped", normalK=5000.0, breakDistance=10.0, maxForce=0.02, tag=1))
sim.createInteractionGroup(NRotShortBondPrms(name="short", normalK=4000.0, breakDistance=10.0, tag=2))
sim.createSphereBody(name="ball", posn=Vec3(0.6, -4.1, 0.2), radius=1.5)
sim.createInteractionGroup(NRotElasticSphereBodyPrms(name="ball_el", sphereName="ball", normalK=200.0))
for k, (f, fmt) in enumerate([("sigma_d", "RAW_WITH_POS_ID"), ("sigma_xx_2d", "RAW_SERIES"),
                              ("sigma_xy_2d", "RAW_SERIES"), ("sigma_yy_2d", "RAW_SERIES")]):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s_%s" % (k, f, fmt),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=90, timeStepIncr=30))
for n in range(100):
    sim.moveSphereBodyBy("ball", Vec3(0.0, 0.002, 0.0))
    sim.runTimeStep()
sim.exit()
