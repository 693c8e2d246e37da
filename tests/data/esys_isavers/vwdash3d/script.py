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
# VWFrictionPrms (ESyS 2.3.5 runs it as a plain Friction group; the time step set after the
# group, so it has one), LinearDashpotPrms (cutoff 1.2) and HertzMindlinViscoPrms, each on every
# pair, in 3D: spheres sliding on a fixed one under gravity and colliding; every scalar, checked
# scalar and vector field of each group in every format.
N = 300
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), 1),
         (1, (0.1, 1.97, 0.05), 1.0, (1.2, 0.0, 0.3), 2),
         (2, (-1.95, 0.4, 0.0), 1.0, (0.02, 0.0, 0.0), 2),
         (3, (3.5, 0.0, 0.0), 0.8, (-0.5, 0.1, 0.0), 2),
         (4, (-2.0, -2.1, 0.3), 0.9, (0.0, 0.6, 0.0), 2)]
for i, x, r, v, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    p.setTag(t)
    sim.createParticle(p)
sim.setParticleNonDynamic(1)
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0.0, -9.81, 0.0)))
sim.createInteractionGroup(VWFrictionPrms(name="vw", normalK=1000.0, staticMu=0.4, shearK=500.0, alpha=0.5))
sim.createInteractionGroup(LinearDashpotPrms(name="dash", damp=0.3, cutoff=1.2))
sim.createInteractionGroup(HertzMindlinViscoPrms(name="hmv", youngsModulus=5000.0, poissonsRatio=0.3, dynamicMu=0.4, restitution=0.6))
sim.setTimeStepSize(0.001)
save(sim, "s", "vw", ["count", "sticking", "slipping", "force_deficit", "dissipated_energy", "potential_energy"], N)
save(sim, "c", "vw", ["f_fric", "fric_stress", "f_normal", "normal_stress", "muF_n", "max_fric_stress", "v_slip"], N,
     formats=["SUM", "RAW", "RAW2", "RAW_WITH_ID", "DX"])
save(sim, "v", "vw", ["force", "normal_force"], N)
save(sim, "s", "dash", ["count"], N)
save(sim, "v", "dash", ["force"], N)
save(sim, "s", "hmv", ["count", "sticking", "slipping", "dissipated_energy", "potential_energy"], N)
save(sim, "c", "hmv", ["f_fric", "fric_stress", "f_normal", "normal_stress", "muF_n", "max_fric_stress", "v_slip"], N,
     formats=["SUM", "RAW", "RAW2", "RAW_WITH_ID", "DX"])
save(sim, "v", "hmv", ["force", "normal_force"], N)
sim.run()
