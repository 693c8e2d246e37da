# gravity_cube.py (tutorial Appendix A.1.8) converted to Python 3, POVsnaps removed.
# Instead: prints '%.17g' positions of particles id 0 and 215 every 100 steps ("P step id px py pz vx vy vz"),
# and all particles at step 0 ("A 0 id px py pz r").
from __future__ import division
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import CubicBlock, ConnectionFinder
NSTEPS = int(os.environ.get("NSTEPS", "10000"))
def v3(v): return ' '.join('%.17g' % v[i] for i in range(3))
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(NSTEPS)
sim.setTimeStepSize(0.001)
domain = BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20))
sim.setSpatialDomain(domain)
cube = CubicBlock(dimCount=[6,6,6], radius=0.5)
cube.rotate(axis=Vec3(0,0,3.141592654/6.0),axisPt=Vec3(0,0,0))
sim.createParticles(cube)
sim.createConnections(ConnectionFinder(maxDist = 0.005, bondTag = 1, pList = cube))
bondGrp = sim.createInteractionGroup(NRotBondPrms(name = "sphereBonds", normalK = 10000.0, breakDistance = 50.0, tag = 1, scaling = True))
sim.createInteractionGroup(GravityPrms(name="earth-gravity", acceleration=Vec3(0,-9.81,0)))
sim.createWall(name="floor", posn=Vec3(0,-10,0), normal=Vec3(0,1,0))
sim.createInteractionGroup(NRotElasticWallPrms(name = "elasticWall", wallName = "floor", normalK = 10000.0))
sim.createInteractionGroup(LinDampingPrms(name="linDamping", viscosity=0.1, maxIterations=100))
ps = sorted(sim.getParticleList(), key=lambda p: p.getId())
print("particles", len(ps), "ids", ps[0].getId(), ps[-1].getId(), flush=True)
for p in ps:
    print("A 0 %d %s %s %s" % (p.getId(), v3(p.getPosn()), '%.17g' % p.getRad(), '%.17g' % p.getMass()))
def show(n):
    for p in sorted(sim.getParticleList(), key=lambda p: p.getId()):
        if p.getId() in (0, 215):
            print("%d %d %s %s" % (n, p.getId(), v3(p.getPosn()), v3(p.getVelocity())))
show(0)
for n in range(1, NSTEPS+1):
    sim.runTimeStep()
    if n % 100 == 0:
        show(n)
sim.exit()
