# Particle field savers of a 3D RotThermalSphere model (its own field names: "temperature";
# e_kin = 1/2 m v.v + 0.2 m r^2 w_t.w_t, and ang_velocity = w_t, the integrator's full-step
# angular velocity, engine/thermal.py): four spheres of unequal temperature under
# RotThermalFriction (time step set after the group, so the law has it) on a floor; saved every
# 15 steps from 0 to 150. Temperatures stay constant in ESyS 2.3.5. (A scalar RAW_WITH_ID saver
# writes no file in ESyS 2.3.5, which dembatch refuses: DX and RAW_WITH_POS_ID instead.)
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(150)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)))
specs = [(4, (-1.6, 1.2, 0.1), 1.0, 1.0, (1.0, 0.0, 0.0), (0.3, 0, 2.0), 1, 10.0),
         (1, (0.15, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.05), (1.0, 0.5, 0), 2, 20.5),
         (2, (0.1, 2.3, 0.3), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 3.0, -1.0), 3, 30.25),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0), 2, 40.125)]
for i, x, r, m, v, w, t, T in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w)); p.setTag(t)
    p.setTemperature(T); p.setCp(1.5)
    sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,-2.3,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floor_el", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(RotThermalFrictionPrms(name="friction", normalK=20000.0, dynamicMu=0.3, staticMu=0.5, shearK=8000.0, diffusivity=0.5))
sim.setTimeStepSize(0.001)
for k, (f, fmt) in enumerate([("temperature", "SUM"), ("temperature", "DX"),
                              ("temperature", "RAW_SERIES"), ("e_kin", "SUM"),
                              ("e_kin", "RAW_WITH_POS_ID"), ("radius", "MAX"), ("id", "RAW_SERIES")]):
    sim.createFieldSaver(ParticleScalarFieldSaverPrms(fieldName=f, fileName="s%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=150, timeStepIncr=15))
for k, (f, fmt) in enumerate([("ang_velocity", "RAW_WITH_ID"), ("velocity", "SUM"), ("anglevector", "RAW2"),
                              ("force", "SUM"), ("displacement", "RAW2"), ("position", "RAW_SERIES")]):
    sim.createFieldSaver(ParticleVectorFieldSaverPrms(fieldName=f, fileName="v%d_%s" % (k, f),
        fileFormat=fmt, beginTimeStep=0, endTimeStep=150, timeStepIncr=15))
sim.createFieldSaver(TaggedParticleScalarFieldSaverPrms(fieldName="temperature", fileName="ts0",
    fileFormat="RAW_WITH_POS_ID", beginTimeStep=0, endTimeStep=150, timeStepIncr=15, tag=2, mask=6))
sim.run()
