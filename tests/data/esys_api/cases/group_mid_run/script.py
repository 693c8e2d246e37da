# Interaction groups created and removed by a Runnable during run(): a pair group (NRotElastic)
# created at step 5 between two resting, overlapping particles has no pairs until the next
# neighbour search (here forced at step 27 by a fast particle) — in ESyS as here; one removed
# before that never acted. A wall group created during the run acts at once.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(40)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
for i in range(2):
    sim.createParticle(NRotSphere(id=i, posn=Vec3(-0.9+1.8*i, 1.0, 0), radius=1.0, mass=1.0))
sim.createParticle(NRotSphere(id=7, posn=Vec3(6, 1.0, 0), radius=1.0, mass=1.0))
sim.createParticle(NRotSphere(id=8, posn=Vec3(-6, 0.95, 0), radius=1.0, mass=2.0))
sim.createWall(name="floor", posn=Vec3(0,0,0), normal=Vec3(0,1,0))
class Adder(Runnable):
    def __init__(self, sim):
        Runnable.__init__(self); self.sim = sim
    def run(self):
        n = self.sim.getTimeStep()
        if n == 5:
            self.sim.createInteractionGroup(NRotElasticPrms(name="e", normalK=1000.0, scaling=True))
        if n == 8:
            self.sim.createInteractionGroup(NRotElasticWallPrms(name="fw", wallName="floor", normalK=100.0))
        if n == 12:
            self.sim.removeInteractionGroup("e")
        if n == 20:
            self.sim.createInteractionGroup(NRotElasticPrms(name="e2", normalK=1000.0, scaling=True))
        if n == 25:
            self.sim.setParticleVelocity(7, Vec3(300, 0, 0))
        ps = sorted(self.sim.getParticleList(), key=lambda q: q.getId())
        print("@", n, ' '.join('%.17g %.17g' % (p.getVelocity()[0], p.getVelocity()[1]) for p in ps), '%.6g' % ps[2].getPosn()[0], self.sim.getNumParticles())
a = Adder(sim)
sim.addPostTimeStepRunnable(a)
sim.run()
