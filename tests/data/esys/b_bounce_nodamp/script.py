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
# bouncing ball: NRotSphere r=1.0 m=1.0 from y=3.0 (vx=0.0) under GravityPrms(0,-9.81,0) onto NRotElasticWall(normalK=10000) floor at y=0; dt=0.001
# damping: # none
# lines: "step id px py pz vx vy vz" and "W step wallForce(3) wallPosn(3)"
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(4000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = NRotSphere(id=0, posn=Vec3(0,3.0,0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(0.0,0,0)); sim.createParticle(p)
sim.createInteractionGroup(GravityPrms(name="earth-gravity", acceleration=Vec3(0,-9.81,0)))
sim.createWall(name="floor", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="elasticWall", wallName="floor", normalK=10000.0))
# none
WALLS = ["floor"]
def wdump(n):
    fs = " ".join(v3(sim.getWallForce(w)) + " " + v3(sim.getWallPosition(w)) for w in WALLS)
    print("W %d %s" % (n, fs))
header()
dump(sim, 0); wdump(0)
for n in range(1, 4000+1):
    sim.runTimeStep()
    dump(sim, n); wdump(n)
sim.exit()
