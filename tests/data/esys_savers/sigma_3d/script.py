# Particle stress fields, 3D RotSphere: frictional contacts, a RotBond, a floor wall, gravity
# and linear damping (no stress); saved at steps 0, 30, 60, 90
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
NW = int(os.environ.get("NW", "1"))   # workers (default 1) split the box in x at 0
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.6, 1.2, 0.3), 1.0, 1.0, (1.0, 0.0, 0.0), (0, 0, 2.0), 1),
         (1, (0.15, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.2), (1.0, 0, -1.0), 2),
         (2, (0.1, 2.3, 0.1), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 0, 3.0), 3),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0), 2),
         (4, (2.3, -1.0, 0.4), 1.0, 1.5, (0.3, 0.0, 0.0), (0, 1.0, 0), 1)]
for i, x, r, m, v, w, t in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTag(t)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.3,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createConnections([TaggedIdConnection(3, 4, 1)])
sim.createInteractionGroup(RotBondPrms(name="bond", normalK=5000.0, shearK=2000.0, torsionK=100.0,
    bendingK=100.0, normalBrkForce=1e9, shearBrkForce=1e9, torsionBrkForce=1e9, bendingBrkForce=1e9,
    tag=1, scaling=False))
sim.createInteractionGroup(RotFrictionPrms(name="friction", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, scaling=True))
sim.createExclusion("bond", "friction")
sim.createInteractionGroup(LinDampingPrms(name="damp", viscosity=0.5, maxIterations=100))
F = ["sigma_xx_2d", "sigma_xy_2d", "sigma_yy_2d", "sigma_d"]
for k, f in enumerate(F):
    for fmt in ("RAW_WITH_POS_ID", "RAW_SERIES", "SUM", "MAX"):
        sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s_%s" % (k, f, fmt),
            fileFormat=fmt, beginTimeStep=0, endTimeStep=90, timeStepIncr=30))
sim.run()
