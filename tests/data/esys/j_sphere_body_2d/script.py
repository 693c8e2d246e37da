# Sphere body (createSphereBody + NRotElasticSphereBodyPrms): NRotSpheres of unequal radius fall
# under gravity onto a fixed spherical body of radius 1.5 and bounce off it, in 2D (force2dComputations: the stiffness is normalK, not pi r normalK); from step
# 1500 the body moves by moveSphereBodyBy each step (up and sideways), hitting them again.
# Lines: "step id px py pz vx vy vz" and "step -1 bodyPos(3) bodyForce(3)/100".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (0.3, 2.3, 0.0), 0.5, 1.0, (0.0, -0.5, 0.0)),
         (1, (-1.2, 1.9, 0.0), 0.7, 2.0, (0.5, 0.0, 0.0)),
         (2, (0.9, 2.6, 0.0), 0.4, 0.5, (0.0, 0.0, 0.0)),
         (3, (4.0, 0.0, 0.0), 0.5, 1.0, (0.0, 0.0, 0.0))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v))
    sim.createParticle(p)
sim.createSphereBody(name="ball", posn=Vec3(0.0, 0.0, 0.0), radius=1.5)
sim.createInteractionGroup(NRotElasticSphereBodyPrms(name="ball_el", sphereName="ball", normalK=600.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
for n in range(1, 3001):
    if n > 1500:
        sim.moveSphereBodyBy("ball", Vec3(0.0001, 0.0004, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
        b = sim.getSphereBodyPosition("ball"); f = sim.getSphereBodyForce("ball")
        print(n, -1, ' '.join(f17(c) for c in (b[0], b[1], b[2], f[0] / 100.0, f[1] / 100.0, f[2] / 100.0)))
sim.exit()
