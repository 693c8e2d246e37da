# ESyS-Particle reference run: mpirun -np 3 --oversubscribe esysparticle script.py (2 workers along x, which
# ESyS needs for periodicity); dembatch runs it on one process.
# 2D periodic-x frictional cell: bonded bottom wall moved by a runnable, servo on a bonded top
# wall, LinDamping, particles crossing the periodic boundary. Prints id, pos, vel every 10 steps.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
import math
def f17(v): return '%.17g' % v
class Mover(Runnable):
    def __init__(self, sim):
        Runnable.__init__(self); self.sim = sim; self.n = 0
    def run(self):
        f = min(1.0, self.n / 200.0)
        self.sim.moveWallBy("bottom_wall", Vec3(f * 0.2 * 0.001, 0, 0))
        if self.n > 0:
            self.sim.applyForceToWall("twall_bonds", Vec3(0, -min(1.0, self.n / 300.0) * 50.0, 0))
        self.n += 1
sim = LsmMpi(numWorkerProcesses=2, mpiDimList=[2,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.001)
sim.force2dComputations(True)
sim.setSpatialDomain(bBox=BoundingBox(Vec3(0,0,0), Vec3(10,6,0)), circDimList=[True, False, False])
pid = 0
for row in range(5):
    for col in range(10):
        r = 0.45 + 0.04 * ((row * 7 + col * 3) % 3)
        x = 0.5 + col * 1.0 + (0.25 if row % 2 else 0.0)
        y = 0.5 + row * 0.95
        p = NRotSphere(id=pid, posn=Vec3(x, y, 0), radius=r, mass=1.0)
        p.setLinearVelocity(Vec3(0.3 * math.sin(pid * 1.7), 0.2 * math.cos(pid * 2.3), 0))
        p.setTag(2 if row == 0 else (3 if row == 4 else 1))
        sim.createParticle(p)
        pid += 1
sim.setParticleDensity(tag=1, mask=-1, Density=1.0)
sim.setParticleDensity(tag=2, mask=-1, Density=1.0)
sim.setParticleDensity(tag=3, mask=-1, Density=1.0)
sim.createWall(name="bottom_wall", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
sim.createWall(name="top_wall", posn=Vec3(0,4.75,0), normal=Vec3(0,-1,0))
sim.createInteractionGroup(NRotFrictionPrms(name="pp_friction", normalK=1000.0, dynamicMu=0.6, shearK=100.0, scaling=True))
sim.createInteractionGroup(NRotBondedWallPrms(name="bwall_bonds", wallName="bottom_wall", normalK=1000.0, particleTag=2))
sim.createInteractionGroup(NRotBondedWallPrms(name="twall_bonds", wallName="top_wall", normalK=1000.0, particleTag=3))
sim.createInteractionGroup(LinDampingPrms(name="damping", viscosity=0.5, maxIterations=100))
mover = Mover(sim)
sim.addPreTimeStepRunnable(mover)
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            print(n, p.getId(), ' '.join(f17(c) for c in (p.getPosn()[0], p.getPosn()[1], p.getPosn()[2], p.getVelocity()[0], p.getVelocity()[1], p.getVelocity()[2])))
        w = sim.getWallPosition("top_wall"); fw = sim.getWallForce("top_wall")
        print(n, 1000, f17(w[0]), f17(w[1]), f17(w[2]), f17(fw[0]), f17(fw[1]), f17(fw[2]))
sim.exit()
