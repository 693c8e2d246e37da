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
# RotElastic in 2D: RotSphere discs with spin falling onto a fixed one and colliding (the force
# is central); count, potential_energy and force in every format. (Two unbonded groups that
# exclude one bonded group would meet a 2.3.5 quirk: a pair released by a broken bond joined only
# one of them in the first recording, so this case has no bonds.)
N = 300
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), 5),
         (1, (0.3, 1.95, 0.0), 1.0, (0.5, -0.5, 0.0), 1),
         (2, (-2.1, 0.2, 0.0), 1.2, (1.0, 0.0, 0.0), 1),
         (3, (2.5, 0.5, 0.0), 0.8, (-0.4, 0.3, 0.0), 1)]
for i, x, r, v, t in specs:
    p = RotSphere(id=i, posn=Vec3(*x), radius=r, mass=r * r)
    p.setLinearVelocity(Vec3(*v))
    p.setAngularVelocity(Vec3(0.0, 0.0, 1.0 + i))
    p.setTag(t)
    sim.createParticle(p)
sim.setParticleNonDynamic(5)
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0.0, -9.81, 0.0)))
sim.createInteractionGroup(RotElasticPrms(name="re", normalK=800.0, scaling=True))
save(sim, "s", "re", ["count", "potential_energy"], N)
save(sim, "v", "re", ["force"], N)
sim.run()
