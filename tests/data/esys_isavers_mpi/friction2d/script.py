# The case of tests/data/esys_isavers/friction2d on two workers (mpiDimList [2,1,1]): ESyS 2.3.5 under
# mpirun -np 3, dembatch under mpiexec -n 2 (tests/test_interaction_savers.py)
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
# NRotFriction in 2D: discs pressed together by gravity sliding on a fixed row (slipping), one pair
# that sticks then slips, one pair that separates; every scalar, checked scalar, tagged scalar
# and vector field of the group in SUM, RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID (checked fields:
# not RAW_WITH_POS_ID, where ESyS 2.3.5 hangs; tagged RAW2 / RAW_WITH_* ignore the tag in ESyS).
N = 300
sim = LsmMpi(numWorkerProcesses=2, mpiDimList=[2,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-2.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), 1),
         (1, (-2.0, 1.95, 0.0), 1.0, (1.5, 0.0, 0.0), 2),
         (2, (1.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), 1),
         (3, (1.1, 1.96, 0.0), 1.0, (0.05, 0.0, 0.0), 2),
         (4, (4.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), 1),
         (5, (5.9, 0.3, 0.0), 1.0, (1.0, 0.6, 0.0), 2)]
for i, x, r, v, t in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=1.0)
    p.setLinearVelocity(Vec3(*v))
    p.setTag(t)
    sim.createParticle(p)
sim.setParticleNonDynamic(1)
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0.0, -9.81, 0.0)))
sim.createInteractionGroup(NRotFrictionPrms(name="fr", normalK=1000.0, dynamicMu=0.4, shearK=500.0, scaling=True))
save(sim, "s", "fr", ["count", "sticking", "slipping", "force_deficit", "dissipated_energy", "potential_energy"], N)
save(sim, "c", "fr", ["f_fric", "fric_stress", "f_normal", "normal_stress", "muF_n", "max_fric_stress", "v_slip"], N,
     formats=["SUM", "RAW", "RAW2", "RAW_WITH_ID", "DX"])
save(sim, "t", "fr", ["count", "potential_energy", "slipping"], N, tag=(2, 3))
save(sim, "v", "fr", ["force", "normal_force"], N)
sim.run()
