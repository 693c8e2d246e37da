# Probe of what ESyS 2.3.5 does with the interaction saver formats dembatch refuses (not a test
# case: run with which.txt holding e.g. "s:bonds:count:MAX"). Measured on Debian's build:
#   scalar MAX (plain or checked, bond or pair group)  segfaults (writeAsMAX of an empty vector)
#   scalar RAW_SERIES     prints "writeAsRAW_SERIES not implemented", writes nothing
#   vector MAX, RAW_SERIES, RAW   write nothing
#   CheckedInteractionVectorFieldSaverPrms   "NULL pointer in m_field_slaves!", hangs
#   checked or tagged scalar RAW_WITH_POS_ID   hangs (SendDataWithPosID not implemented)
#   an unknown fieldName  "ERROR - invalid name ...", then segfaults
#   an unknown fileFormat  falls back to DX and writes nothing ("wrong m_write_type")
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
import sys
which = open("which.txt").read().split()
N = 20
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
for i, x in enumerate([(-1.0,0,0),(0.95,0,0),(2.9,0,0)]):
    p = NRotSphere(id=i, posn=Vec3(*x), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.1*i,0,0)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(NRotBondPrms(name="bonds", normalK=1000.0, breakDistance=0.5, tag=1, scaling=True))
sim.createInteractionGroup(NRotFrictionPrms(name="fr", normalK=1000.0, dynamicMu=0.4, shearK=500.0, scaling=True))
k = []
for w in which:
    kind, grp, field, fmt = w.split(":")
    if kind == "s":
        prm = InteractionScalarFieldSaverPrms(interactionName=grp, fieldName=field, fileName="out_"+fmt, fileFormat=fmt, beginTimeStep=0, endTimeStep=N, timeStepIncr=5)
    elif kind == "cv":
        prm = CheckedInteractionVectorFieldSaverPrms(interactionName=grp, fieldName=field, fileName="out_"+fmt, fileFormat=fmt, beginTimeStep=0, endTimeStep=N, timeStepIncr=5)
    elif kind == "v":
        prm = InteractionVectorFieldSaverPrms(interactionName=grp, fieldName=field, fileName="out_"+fmt, fileFormat=fmt, beginTimeStep=0, endTimeStep=N, timeStepIncr=5)
    k.append(prm); sim.createFieldSaver(prm)
sim.run()
