# --- common header (inlined) ---
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
FORMATS = ["SUM", "RAW", "RAW2", "RAW_WITH_ID", "RAW_WITH_POS_ID", "DX"]
VFORMATS = ["SUM", "RAW2", "RAW_WITH_ID", "RAW_WITH_POS_ID", "DX"]  # vector RAW: 2.3.5 writes nothing
keep = []
def save(sim, kind, grp, fields, n, formats=None, every=1, raw_every=None, tag=None):
    formats = formats or (VFORMATS if kind == "v" else FORMATS)
    raw_every = raw_every or max(1, n // 4)
    for f in fields:
        for fmt in formats:
            incr = every if fmt in ("SUM", "MAX") else raw_every
            fn = "%s_%s_%s_%s" % (grp, kind, f, fmt) + (".txt" if fmt in ("SUM", "MAX", "RAW_SERIES") else "")
            if kind == "s":
                prm = InteractionScalarFieldSaverPrms(interactionName=grp, fieldName=f, fileName=fn, fileFormat=fmt, beginTimeStep=0, endTimeStep=n, timeStepIncr=incr)
            elif kind == "c":
                prm = CheckedInteractionScalarFieldSaverPrms(interactionName=grp, fieldName=f, fileName=fn, fileFormat=fmt, beginTimeStep=0, endTimeStep=n, timeStepIncr=incr)
            elif kind == "t":
                prm = TaggedInteractionScalarFieldSaverPrms(interactionName=grp, fieldName=f, fileName=fn, fileFormat=fmt, beginTimeStep=0, endTimeStep=n, timeStepIncr=incr, tag=tag[0], mask=tag[1])
            elif kind == "v":
                prm = InteractionVectorFieldSaverPrms(interactionName=grp, fieldName=f, fileName=fn, fileFormat=fmt, beginTimeStep=0, endTimeStep=n, timeStepIncr=incr)
            else:
                prm = CheckedInteractionVectorFieldSaverPrms(interactionName=grp, fieldName=f, fileName=fn, fileFormat=fmt, beginTimeStep=0, endTimeStep=n, timeStepIncr=incr)
            keep.append(prm)
            sim.createFieldSaver(prm)
# --- end header ---
# RotThermalSphere model in 3D: a RotThermalBond chain (tag 1) bent and twisted, and
# RotThermalFriction and RotThermalElastic groups on every pair (the time step set after the
# groups, so the friction has one), spinning spheres sliding and colliding; every scalar and
# vector field of each group in every format.
N = 300
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-3.0, 0.0, 0.0), 1.0, (-0.5, 0.2, 0.0), (0.0, 0.0, 1.0)),
         (1, (-1.0, 0.05, 0.0), 1.0, (0.3, 0.0, 0.1), (1.0, 0.0, 0.0)),
         (2, (0.95, 0.0, 0.1), 0.9, (-0.4, 0.0, 0.0), (0.0, 2.0, 0.0)),
         (3, (0.0, 4.0, 0.0), 1.0, (0.0, 1.0, 0.2), (0.0, 0.0, 3.0)),
         (4, (0.3, 5.9, 0.1), 1.1, (0.5, -0.8, 0.0), (1.0, 0.0, -2.0)),
         (5, (2.9, 4.2, 0.0), 0.8, (-1.0, 0.0, 0.0), (0.0, 0.0, 0.0))]
for i, x, r, v, w in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w))
    p.setTemperature(10.0 + i); p.setCp(1.5)
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(2, 1, 1)])
sim.createInteractionGroup(RotThermalBondPrms(name="bonds", normalK=1000.0, shearK=400.0, torsionK=100.0, bendingK=100.0,
    normalBrkForce=1000.0, shearBrkForce=1000.0, torsionBrkForce=1000.0, bendingBrkForce=1000.0, diffusivity=0.5, tag=1))
sim.createInteractionGroup(RotThermalFrictionPrms(name="fr", normalK=2000.0, dynamicMu=0.3, staticMu=0.5, shearK=800.0, diffusivity=0.5))
sim.createInteractionGroup(RotThermalElasticPrms(name="el", normalK=1500.0, diffusivity=0.5))
sim.setTimeStepSize(0.001)
save(sim, "s", "bonds", ["count", "potential_energy", "e_pot_normal", "e_pot_shear", "e_pot_twist", "e_pot_bend", "breaking_criterion"], N)
save(sim, "v", "bonds", ["force"], N)
save(sim, "s", "fr", ["count", "sticking", "slipping", "force_deficit", "dissipated_energy", "potential_energy"], N)
save(sim, "v", "fr", ["force", "normal_force"], N)
save(sim, "s", "el", ["count", "potential_energy"], N)
save(sim, "v", "el", ["force"], N)
sim.run()
