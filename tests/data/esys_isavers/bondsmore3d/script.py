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
# NRotShortBond chain (rest length the initial distance: overlapping and separated pairs) and a
# CappedNRotBond chain (capped deformation) in 3D, pulled and pushed (one short bond breaks);
# every scalar and vector field of both groups in every format.
N = 300
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-3.0, 0.0, 0.0), 1.0, (-3.0, 0.2, 0.0)),
         (1, (-1.2, 0.05, 0.0), 1.0, (0.3, 0.0, 0.1)),
         (2, (0.95, 0.0, 0.1), 0.9, (-0.4, 0.0, 0.0)),
         (3, (2.9, 0.0, 0.0), 0.95, (0.5, -0.1, 0.2)),
         (4, (0.0, 5.0, 0.0), 1.0, (0.0, -2.0, 0.2)),
         (5, (0.3, 7.0, 0.1), 1.1, (0.0, 1.5, 0.0)),
         (6, (0.2, 9.1, -0.1), 0.9, (0.4, 3.0, 0.0))]
for i, x, r, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(2, 1, 1), TaggedIdConnection(2, 3, 1),
                       TaggedIdConnection(4, 5, 2), TaggedIdConnection(6, 5, 2)])
sim.createInteractionGroup(NRotShortBondPrms(name="bonds", normalK=800.0, breakDistance=0.08, tag=1))
sim.createInteractionGroup(CappedNRotBondPrms(name="bb", normalK=900.0, breakDistance=0.5, maxForce=0.02, tag=2))
for g in ("bonds", "bb"):
    save(sim, "s", g, ["count", "potential_energy", "strain"], N)
    save(sim, "v", g, ["force"], N)
sim.run()
