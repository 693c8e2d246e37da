# Five bonded groups, one per ESyS bond type (BrittleBeam, RotBond, NRotShortBond, CappedNRotBond,
# NRotBond), written by a CheckPointer at t=10: ESyS 2.3.5 wrote bond_types_t=10_1.txt
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(1e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
k = 0
for t in range(5):
    for j in range(2):
        p = RotSphere(id=k, posn=Vec3(1.5 * j - 0.212345678912345 * j * (t == 2), 3.0 * t, 0.0), radius=1.0 if j == 0 else 0.5, mass=1.0); sim.createParticle(p); k += 1
sim.createConnections([TaggedIdConnection(2 * t, 2 * t + 1, t + 1) for t in range(5)])
sim.createInteractionGroup(BrittleBeamPrms(name="zbb", youngsModulus=1e5, poissonsRatio=0.25, cohesion=1e6, tanAngle=1.0, tag=1))
sim.createInteractionGroup(RotBondPrms(name="rb", normalK=1e5, shearK=4e4, torsionK=4e4, bendingK=1e5, normalBrkForce=1e6, shearBrkForce=1e6, torsionBrkForce=1e6, bendingBrkForce=1e6, tag=2, scaling=True))
sim.createInteractionGroup(NRotShortBondPrms(name="short", normalK=1000.0, breakDistance=0.5, tag=3))
sim.createInteractionGroup(CappedNRotBondPrms(name="capped", normalK=1000.0, breakDistance=0.5, maxForce=0.01, tag=4))
sim.createInteractionGroup(NRotBondPrms(name="anrot", normalK=1000.0, breakDistance=0.5, tag=5, scaling=True))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snap", beginTimeStep=0, endTimeStep=10, timeStepIncr=10))
sim.run()
