# LsmMpi on RotSpheres: setParticleAngularVelocity, visitParticlesWithId (visitRotSphere), a wall
# created with a normal of length 2 (ESyS keeps it unnormalised), setWallNormal, createGravity,
# createDamping(DampingPrms(...)), createInteractionGroup(DampingPrms(...)), and
# removeInteractionGroup of a pair group and of the wall's group during the run.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f(v): return '%.17g' % v
def v3(v): return ' '.join(f(v[i]) for i in range(3))
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initVerletModel(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(40)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(Vec3(-10,-10,-10), Vec3(10,10,10))
for i in range(4):
    p = RotSphere(id=i, posn=Vec3(-3+1.95*i, 0.6 + 0.05*i, 0.02*i), radius=1.0, mass=1.0+0.5*i)
    p.setTag(i+1)
    sim.createParticle(p)
sim.setParticleAngularVelocity(1, Vec3(0, 0, 2.0))
sim.setParticleAngularVelocity(id=2, angularVelocity=Vec3(1, 0, 0))
sim.setParticleVelocity(0, Vec3(1.0, 0, 0))
sim.setParticleVelocity(3, Vec3(-1.0, 0.5, 0))
sim.createWall(name="floor", posn=Vec3(0,0,0), normal=Vec3(0,2,0))
sim.createInteractionGroup(NRotElasticWallPrms(name="fw", wallName="floor", normalK=100.0))
sim.createInteractionGroup(RotFrictionPrms(name="rf", normalK=1000.0, dynamicMu=0.4, staticMu=0.6, shearK=300.0, scaling=True))
sim.createGravity(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createDamping(DampingPrms(type="RotDamping", name="rd", viscosity=0.5, maxIterations=50))
sim.createInteractionGroup(DampingPrms("Damping", "ld", 0.2))
class V:
    def __init__(self): self.seen = []
    def visitRotSphere(self, p): self.seen.append((p.getId(), str(p.getAngularVelocity()), type(p).__name__))
v = V(); sim.visitParticlesWithId([2, 1], v); print("@ visit", sorted(v.seen))
print("@ type", sim.getParticleType())
for n in range(1, 41):
    if n == 15:
        sim.removeInteractionGroup("rf")
        sim.setWallNormal("floor", Vec3(0, 1, 0))
    if n == 25:
        sim.setWallNormal(wallName="floor", norm=Vec3(0, 0.5, 0.1))
    if n == 33:
        sim.removeInteractionGroup(name="fw")
    sim.runTimeStep()
    if n in (1, 7, 14, 15, 16, 24, 25, 26, 32, 33, 34, 40):
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            print("@ s", n, p.getId(), p.getTag(), v3(p.getPosn()), v3(p.getVelocity()), v3(p.getAngularVelocity()))
        print("@ w", n, v3(sim.getWallForce("floor")), v3(sim.getWallPosition("floor")))
print("@ ts", sim.getTimeStep(), sim.getNumTimeSteps(), sim.getTimeStepSize())
sim.exit()
