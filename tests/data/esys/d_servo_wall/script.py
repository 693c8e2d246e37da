# --- common header (inlined) ---
import os, sys
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v):
    return '%.17g' % v
def v3(v):
    return ' '.join(f17(v[i]) for i in range(3))
def dump(sim, step, rot=False, force=False):
    ps = sorted(sim.getParticleList(), key=lambda p: p.getId())
    for p in ps:
        s = '%d %d %s %s' % (step, p.getId(), v3(p.getPosn()), v3(p.getVelocity()))
        if rot:
            s += ' ' + v3(p.getAngularVelocity())
        if force:
            s += ' ' + v3(p.getForce())
        print(s)
def header(rot=False, force=False):
    cols = 'step id px py pz vx vy vz'
    if rot: cols += ' wx wy wz'
    if force: cols += ' fx fy fz'
    print('# ' + cols)
# --- end header ---
# servo wall: NRotSphere r=1 m=1 at (0,1,0) between floor wall (y=0, normal +y, NRotElasticWall k=10000, "floorI")
# and top wall (y=2.0, normal -y, NRotElasticWall k=10000, "topI"); no gravity. dt=0.001, 2000 steps.
# Before each step (n>=1): sim.applyForceToWall("topI", Vec3(0,-F,0)) with F ramped 0->50 over 500 steps, then constant 50.
# lines: "step id px py pz vx vy vz" and "W step floorForce(3) floorPos(3) topForce(3) topPos(3)" (after the step)
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(2000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = NRotSphere(id=0, posn=Vec3(0,1.0,0), radius=1.0, mass=1.0); sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createWall(name="top", posn=Vec3(0,2.0,0), normal=Vec3(0,-1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="floorI", wallName="floor", normalK=10000.0))
sim.createInteractionGroup(NRotElasticWallPrms(name="topI", wallName="top", normalK=10000.0))
WALLS = ["floor", "top"]
def wdump(n):
    fs = " ".join(v3(sim.getWallForce(w)) + " " + v3(sim.getWallPosition(w)) for w in WALLS)
    print("W %d %s" % (n, fs))
header()
dump(sim, 0); wdump(0)
for n in range(1, 2001):
    F = 50.0 * min(1.0, n / 500.0)
    sim.applyForceToWall("topI", Vec3(0, -F, 0))
    sim.runTimeStep()
    dump(sim, n); wdump(n)
sim.exit()
