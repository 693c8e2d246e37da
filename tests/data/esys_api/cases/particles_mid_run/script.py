# Particles created by a Runnable during run(): every 4th step a ball is dropped from above the
# middle of a box split in x (NW workers, mpiDimList [NW, 1, 1]: the balls land on both sides of
# the rank boundary), bouncing on a floor and on each other (NRotElastic). Printed each step:
# the particle count; every 10th step every particle. ESyS takes the new particles from the
# next step, as here, on 1 and 2 workers.
import os
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
NW = int(os.environ.get("NW", "1"))
def f(v): return '%.17g' % v
def v3(v): return ' '.join(f(v[i]) for i in range(3))
sim = LsmMpi(numWorkerProcesses=NW, mpiDimList=[NW, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(120)
sim.setTimeStepSize(0.002)
sim.setSpatialDomain(BoundingBox(Vec3(-10, -1, -5), Vec3(10, 20, 5)))
sim.createParticle(NRotSphere(id=0, posn=Vec3(0.3, 0.5, 0), radius=0.5, mass=1.0))
sim.createWall(name="floor", posn=Vec3(0, 0, 0), normal=Vec3(0, 1, 0))
sim.createInteractionGroup(NRotElasticWallPrms(name="fw", wallName="floor", normalK=1000.0))
sim.createInteractionGroup(NRotElasticPrms(name="e", normalK=1000.0, scaling=True))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
class Dropper(Runnable):
    def __init__(self, sim):
        Runnable.__init__(self)
        self.sim = sim
        self.next_id = 1
    def run(self):
        n = self.sim.getTimeStep()
        if n % 4 == 0 and self.next_id < 25:
            k = self.next_id
            x = -3.0 + 0.27 * k if k % 2 else 3.0 - 0.23 * k
            p = NRotSphere(id=k, posn=Vec3(x, 2.0 + 0.05 * k, 0.1 * (k % 3)), radius=0.4,
                           mass=0.8)
            p.setLinearVelocity(Vec3(0.5 if k % 2 else -0.5, -1.0, 0))
            self.sim.createParticle(p)
            self.next_id += 1
        print("@ n", n, self.sim.getNumParticles())
        if n % 10 == 0:
            for q in sorted(self.sim.getParticleList(), key=lambda q: q.getId()):
                print("@ p", n, q.getId(), v3(q.getPosn()), v3(q.getVelocity()))
dropper = Dropper(sim)      # ESyS keeps no reference: without this name it crashes
sim.addPostTimeStepRunnable(dropper)
sim.run()
