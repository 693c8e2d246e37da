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
# RotSphere in 3D: a BrittleBeam pair bent and sheared (spin and tangential velocity) until it
# breaks, one stretched; RotFriction (excluding bonded pairs) with spheres that slide and stick on
# a fixed one; every scalar and vector field of the two groups in SUM, RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID, DX
# (vectors: no RAW, for which 2.3.5 writes nothing).
N = 400
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-2.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 4),
         (1, (0.0, 0.0, 0.0), 1.0, (0.0, 0.3, 0.1), (0.5, 0.0, 2.0), 1),
         (2, (1.8, 0.1, 0.0), 0.8, (0.4, 0.0, -0.2), (0.0, 1.0, 0.0), 1),
         (3, (0.0, 5.0, 0.0), 1.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 4),
         (4, (0.2, 6.95, 0.1), 1.0, (1.2, -0.3, 0.0), (0.0, 0.0, 3.0), 2),
         (5, (-1.9, 5.1, 0.0), 0.9, (0.05, 0.0, 0.02), (0.0, 0.0, 0.0), 2),
         (6, (5.0, 0.0, 0.0), 0.7, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 3),
         (7, (6.38, 0.2, 0.0), 0.7, (-0.8, 0.0, 0.0), (0.0, 0.0, 0.0), 3)]
for i, x, r, v, w, t in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    p.setAngularVelocity(Vec3(*w))
    p.setTag(t)
    sim.createParticle(p)
sim.setParticleNonDynamic(4)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(1, 2, 1)])
sim.createInteractionGroup(BrittleBeamPrms(name="bb", youngsModulus=10000.0, poissonsRatio=0.25, cohesion=5.0, tanAngle=1.0, tag=1))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0.0, -9.81, 0.0)))
sim.createInteractionGroup(RotFrictionPrms(name="rf", normalK=1000.0, dynamicMu=0.3, staticMu=0.5, shearK=400.0, scaling=True))
sim.createExclusion("bb", "rf")
save(sim, "s", "bb", ["count", "potential_energy", "e_pot_normal", "e_pot_shear", "e_pot_twist", "e_pot_bend", "breaking_criterion"], N)
save(sim, "v", "bb", ["force", "normal_force", "tangential_force"], N)
save(sim, "s", "rf", ["count", "sticking", "slipping", "force_deficit", "dissipated_energy", "potential_energy", "slip_distance"], N)
save(sim, "v", "rf", ["force", "normal_force", "tangential_force", "frictional_force"], N)
sim.run()
