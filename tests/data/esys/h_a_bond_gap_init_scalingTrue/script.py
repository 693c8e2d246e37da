# --- common header (inlined) ---
import os, sys
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
def f17(v):
    return '%.17g' % v
def v3(v):
    return ' '.join(f17(v[i]) for i in range(3))
def dump(sim, step, rot=False):
    ps = sorted(sim.getParticleList(), key=lambda p: p.getId())
    for p in ps:
        s = '%d %d %s %s' % (step, p.getId(), v3(p.getPosn()), v3(p.getVelocity()))
        if rot:
            s += ' ' + v3(p.getAngularVelocity())
        print(s)
def header(rot=False):
    cols = 'step id px py pz vx vy vz'
    if rot: cols += ' wx wy wz'
    print('# ' + cols)
def isaver(sim, grp, field, fname, fmt, n, scalar=True):
    P = InteractionScalarFieldSaverPrms if scalar else InteractionVectorFieldSaverPrms
# --- end header ---
# equal spheres created with a gap 0.01 (distance 2.01), zero velocity: shows whether equilibrium length is r0+r1 or the initial distance
# NRotBondPrms(name="bond", normalK=1000.0, breakDistance=0.02, tag=1, scaling=True); bond created by createConnections([TaggedIdConnection(0,1,1)])
# p0: NRotSphere r=1.0 m=1.0 pos=(-1.005, 0.0, 0.0) v=(0.0, 0.0, 0.0);  p1: r=1.0 m=1.0 pos=(1.005, 0.0, 0.0) v=(0.0, 0.0, 0.0);  dt=0.001, 2000 steps, no other interactions
# field savers (bond group, every step): count.dat, epot.dat, crit.dat (breaking_criterion), strain.dat  (SUM); ifrc_all.txt (force RAW2: step pos1 r1 pos2 r2 ipos force)
# pforce_all.txt: particle force RAW_WITH_ID (step id pos force)
N = 2000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = NRotSphere(id=0, posn=Vec3(-1.005, 0.0, 0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
p = NRotSphere(id=1, posn=Vec3(1.005, 0.0, 0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(NRotBondPrms(name="bond", normalK=1000.0, breakDistance=0.02, tag=1, scaling=True))
isaver(sim, "bond", "count", "count.dat", "SUM", N)
isaver(sim, "bond", "potential_energy", "epot.dat", "SUM", N)
isaver(sim, "bond", "breaking_criterion", "crit.dat", "SUM", N)
isaver(sim, "bond", "strain", "strain.dat", "SUM", N)
isaver(sim, "bond", "force", "ifrc.dat", "RAW2", N, scalar=False)
header()
dump(sim, 0)
for n in range(1, N+1):
    sim.runTimeStep()
    dump(sim, n)
sim.exit()
