# createInteractionGroupTagged: pair groups filtered by (tag1, mask1, tag2, mask2) and an elastic
# wall filtered by (tag, mask). Four overlapping pairs with tags (1,2), (2,1), (3,3), (1,4) fall
# onto a floor that only tag-2 particles feel; tangential velocities make the friction laws work.
# Lines: "step id px py pz vx vy vz wx wy wz" and "W step floorForce(3)".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v):
    return '%.17g' % v
def v3(v):
    return ' '.join(f17(v[i]) for i in range(3))
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(100)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20, -5, -5), Vec3(20, 10, 5)))
tags = [(1, 2), (2, 1), (3, 3), (1, 4)]
for k, (ta, tb) in enumerate(tags):
    x = -12.0 + 8.0 * k
    for j, (dx, t) in enumerate(((-0.95, ta), (0.95, tb))):
        p = RotSphere(id=2 * k + j, posn=Vec3(x + dx, 0.98 + 0.27 * j, 0.1 * j), radius=1.0,
                      mass=1.0)
        p.setTag(t)
        p.setLinearVelocity(Vec3(0.0, 0.0, 0.5 - j))
        p.setAngularVelocity(Vec3(0.0, 0.3 * (j + 1), 0.0))
        sim.createParticle(p)
sim.createWall(name="floor", posn=Vec3(0, 0, 0), normal=Vec3(0, 1, 0))
sim.createInteractionGroupTagged(NRotElasticWallPrms(name="w", wallName="floor", normalK=1000.0),
                                 2, -1)
sim.createInteractionGroupTagged(NRotElasticPrms(name="e12", normalK=1000.0, scaling=True),
                                 1, -1, 2, -1)
sim.createInteractionGroupTagged(RotFrictionPrms(name="f21", normalK=1000.0, dynamicMu=0.4,
                                                 staticMu=0.6, shearK=500.0, scaling=True),
                                 2, -1, 1, -1)
sim.createInteractionGroupTagged(NRotFrictionPrms(name="f33", normalK=800.0, dynamicMu=0.3,
                                                  shearK=400.0, scaling=True),
                                 tag1=3, mask1=-1, tag2=3, mask2=-1)
sim.createInteractionGroupTagged(prms=FrictionPrms(name="fm", youngsModulus=2000.0,
                                                   poissonsRatio=0.25, dynamicMu=0.4,
                                                   staticMu=0.5),
                                 tag1=0, mask1=0, tag2=4, mask2=4)
sim.createInteractionGroupTagged(RotElasticPrms(name="re", normalK=300.0, scaling=True),
                                 1, 1, 3, 1)
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
for n in range(0, 101):
    if n:
        sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            print(n, p.getId(), v3(p.getPosn()), v3(p.getVelocity()), v3(p.getAngularVelocity()))
        print("W %d %s" % (n, v3(sim.getWallForce("floor"))))
sim.exit()
