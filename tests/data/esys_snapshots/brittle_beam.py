# ESyS snapshot (createCheckPointer) of a BrittleBeam pair after 10 steps (the set-up of
# tests/data/esys/i_b_bb_r1_r1_tension_nobreak); recorded from ESyS 2.3.5: brittle_beam_t=10_1.txt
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
# BrittleBeam tension, radii r1_r1, cohesion 1e6 (no break)
# BrittleBeamPrms(name="bond", youngsModulus=100000.0, poissonsRatio=0.25, cohesion=1000000.0, tanAngle=1.0, tag=1), bond via createConnections([TaggedIdConnection(0,1,1)])
# p0: RotSphere r=1 m=1 at (-1,0,0) v=(-0.01, 0.0, 0.0) w=(0.0, 0.0, 0.0);  p1: RotSphere r=1.0 m=1.0 at (1.0,0,0) v=(0.01, 0.0, 0.0) w=(0.0, 0.0, 0.0); dt=1e-4, 2000 steps, bond only
# lines: step id px py pz vx vy vz wx wy wz ;  'Q step id q0 q1 q2 q3' orientation if available
# SUM field savers every step: count.dat epot.dat epot_n.dat epot_s.dat epot_t.dat epot_b.dat crit.dat(breaking_criterion)
# RAW2 (merged *_all.txt): ifrc (force), inf (normal_force), itf (tangential_force): step pos1 r1 pos2 r2 ipos vec
N = 2000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(1e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = RotSphere(id=0, posn=Vec3(-1.0,0.0,0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(-0.01, 0.0, 0.0)); p.setAngularVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
p = RotSphere(id=1, posn=Vec3(1.0,0.0,0.0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.01, 0.0, 0.0)); p.setAngularVelocity(Vec3(0.0, 0.0, 0.0)); sim.createParticle(p)
sim.createConnections([TaggedIdConnection(0, 1, 1)])
sim.createInteractionGroup(BrittleBeamPrms(name="bond", youngsModulus=100000.0, poissonsRatio=0.25, cohesion=1000000.0, tanAngle=1.0, tag=1))
for f, fn in [("count","count.dat"),("potential_energy","epot.dat"),("e_pot_normal","epot_n.dat"),("e_pot_shear","epot_s.dat"),("e_pot_twist","epot_t.dat"),("e_pot_bend","epot_b.dat"),("breaking_criterion","crit.dat")]:
    isaver(sim, "bond", f, fn, "SUM", N)
for f, fn in [("force","ifrc.dat"),("normal_force","inf.dat"),("tangential_force","itf.dat")]:
    isaver(sim, "bond", f, fn, "RAW2", N, scalar=False)
def qdump(n):
    for p in sorted(sim.getParticleList(), key=lambda p: p.getId()):
        try:
            q = p.getOrientation()
            print("Q %d %d %s" % (n, p.getId(), str(q)))
        except Exception as e:
            pass
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="snap", beginTimeStep=0, endTimeStep=10, timeStepIncr=10))
for n in range(1, 11):
    sim.runTimeStep()
sim.exit()
