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
# 2D (force2dComputations(True)) oblique-ish collision, NRotSphere + NRotElastic(normalK=1000, scaling=True); dt=0.001, 3000 steps
# p0 r=1 at (-1.5,0.3,0.2) v=(1,0,0.5) (nonzero z on purpose); p1 r=1.5 at (2,-0.3,0) v=(-1,0,0)
# mass: explicit mass then sim.setParticleDensity(tag=1, mask=-1, Density=3.0)
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
p = NRotSphere(id=0, posn=Vec3(-1.5,0.3,0.2), radius=1.0, mass=1.0); p.setTag(1); p.setLinearVelocity(Vec3(1.0,0,0.5)); sim.createParticle(p)
p = NRotSphere(id=1, posn=Vec3(2.0,-0.3,0), radius=1.5, mass=2.0); p.setTag(1); p.setLinearVelocity(Vec3(-1.0,0,0)); sim.createParticle(p)
sim.setParticleDensity(1, -1, 3.0)
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=1000.0, scaling=True))
sim.createCheckPointer(CheckPointPrms(fileNamePrefix="chk", beginTimeStep=0, endTimeStep=3000, timeStepIncr=1000))
header()
dump(sim, 0)
for n in range(1, 3001):
    sim.runTimeStep()
    dump(sim, n)
sim.exit()
