# load GenGeo block.geo (443 particles, 1015 bonds tag 1) with sim.readGeometry, NRotBond tag 1 + gravity + NRotElasticWall floor at y=-0.5 (not touching), 100 steps dt=1e-3
# prints: "N numParticles", "A step id px py pz r m" for all particles at steps 0 and 100, "P step id pos vel" every step for ids 0 and 6885
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def v3(v): return ' '.join('%.17g' % v[i] for i in range(3))
N = 100
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=1.5, verletDist=0.2)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(1e-3)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.readGeometry("block.geo")
sim.createInteractionGroup(NRotBondPrms(name="bonds", normalK=1000.0, breakDistance=0.05, tag=1, scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=1000.0, scaling=True))
sim.createExclusion(interactionName1="bonds", interactionName2="elastic")
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
def alldump(n):
    for p in sorted(sim.getParticleList(), key=lambda p: p.getId()):
        print("%d %d %s %s %s %d" % (n, p.getId(), v3(p.getPosn()), '%.17g' % p.getRad(), '%.17g' % p.getMass(), p.getTag()))
def pdump(n):
    for p in sorted(sim.getParticleList(), key=lambda p: p.getId()):
        if p.getId() in (0, 6885):
            print("P %d %d %s %s" % (n, p.getId(), v3(p.getPosn()), v3(p.getVelocity())))
print("N", sim.getNumParticles(), len(sim.getParticleList()), flush=True)
alldump(0); pdump(0)
for n in range(1, N+1):
    sim.runTimeStep()
    pdump(n)
alldump(N)
sim.exit()
