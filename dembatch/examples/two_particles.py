# Two spheres of different size and mass meet head-on and rebound (ESyS-Particle script style).
# Prints the step and both positions every 500 steps.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox

sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.2)
sim.setNumTimeSteps(6000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))

left = NRotSphere(id=0, posn=Vec3(-4, 0, 0), radius=0.8, mass=1.5)
left.setLinearVelocity(Vec3(2.0, 0.1, 0.0))
sim.createParticle(left)
right = NRotSphere(id=1, posn=Vec3(4, 0, 0), radius=1.2, mass=3.0)
right.setLinearVelocity(Vec3(-1.0, 0.0, 0.0))
sim.createParticle(right)

sim.createInteractionGroup(NRotElasticPrms(name="repulsion", normalK=5000.0, scaling=True))

for n in range(sim.getNumTimeSteps()):
    sim.runTimeStep()
    if n % 500 == 0:
        a, b = sim.getParticleList()
        print(n, a.getPosn(), b.getPosn())
sim.exit()
