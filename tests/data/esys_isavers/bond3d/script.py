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
# NRotBond chain of 4 spheres in 3D pulled apart (the end bond breaks), two compressed bonds, and
# an NRotElastic group (excluding bonded pairs) with two free spheres colliding; every scalar and
# vector interaction field of both groups in SUM, RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID, DX
# (vectors: no RAW, for which 2.3.5 writes nothing).
N = 400
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-3.0, 0.0, 0.0), 1.0, (-3.0, 0.2, 0.0)),
         (1, (-1.0, 0.05, 0.0), 1.0, (0.3, 0.0, 0.1)),
         (2, (0.95, 0.0, 0.1), 0.9, (-0.4, 0.0, 0.0)),
         (3, (2.8, 0.0, 0.0), 0.95, (0.5, -0.1, 0.2)),
         (4, (0.0, 4.0, 0.0), 1.0, (0.0, 1.0, 0.2)),
         (5, (0.3, 6.1, 0.1), 1.1, (0.0, -0.5, 0.0))]
for i, x, r, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=r ** 3)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1), TaggedIdConnection(1, 2, 1), TaggedIdConnection(2, 3, 1)])
sim.createInteractionGroup(NRotBondPrms(name="bonds", normalK=1000.0, breakDistance=0.04, tag=1, scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="el", normalK=2000.0, scaling=True))
sim.createExclusion("bonds", "el")
save(sim, "s", "bonds", ["count", "potential_energy", "strain", "breaking_criterion"], N)
save(sim, "v", "bonds", ["force"], N)
save(sim, "s", "el", ["count", "potential_energy"], N)
save(sim, "v", "el", ["force"], N)
sim.run()
