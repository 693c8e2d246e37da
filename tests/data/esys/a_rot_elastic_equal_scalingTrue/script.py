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
# head-on collision, RotSphere + RotElastic(normalK=1000, scaling=True); r=1, m=1 both
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = RotSphere(id=0, posn=Vec3(-1.5,0,0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(1.0,0,0)); sim.createParticle(p)
p = RotSphere(id=1, posn=Vec3(1.5,0,0), radius=1.0, mass=1.0); p.setLinearVelocity(Vec3(-1.0,0,0)); sim.createParticle(p)
sim.createInteractionGroup(RotElasticPrms(name="elastic", normalK=1000.0, scaling=True))
header(rot=True)
dump(sim, 0, rot=True)
for n in range(1, 3001):
    sim.runTimeStep()
    dump(sim, n, rot=True)
sim.exit()
