# The accessors and setters of NRotSphere and RotSphere: on particles made in Python (default,
# full and copy constructors), and on the copies getParticleList returns from a RotSphere model
# after a few steps under gravity (force, accelerations, orientation). NRotSphere's force and
# acceleration methods are left out: ESyS 2.3.5 crashes (segmentation fault) in them. The
# orientations set are ones the model produced (no Quaternion constructor needed).
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def show(tag, p, names):
    for n in names:
        v = getattr(p, n)()
        if hasattr(v, "toList"):
            v = " ".join("%.17g" % c for c in v.toList())
        print("@", tag, n, v)
COMMON = ["getCenter", "getCentre", "getId", "getInitialPosition", "getInitialPosn",
          "getLinearVelocity", "getMass", "getPosition", "getPosn", "getRad", "getRadius",
          "getTag", "getVelocity"]
ROT = COMMON + ["getAcceleration", "getLinearAcceleration", "getAngularAcceleration",
                "getAngularVelocity", "getOrientation"]
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(0.01)
sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))
q = RotSphere(id=1, posn=Vec3(1, 2, 3), radius=0.5, mass=2.0)
q.setPosn(Vec3(1, 2.5, 3))                 # moved after construction: its initial position stays
q.setAngularVelocity(Vec3(0.0, 0.0, 0.5))
q.setTag(3)
sim.createParticle(q)
sim.createParticle(NRotSphere(id=2, posn=Vec3(5, 0, 0), radius=1.0, mass=3.0))
sim.createParticle(RotSphere(id=5, posn=Vec3(-5, 0, 0), radius=1.5, mass=1.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -10, 0)))
sim.createWall(name="floor", posn=Vec3(0, -0.5, 0), normal=Vec3(0, 1, 0))
sim.createInteractionGroup(NRotElasticWallPrms(name="fw", wallName="floor", normalK=50.0))
for n in range(3):
    sim.runTimeStep()
ORIENT = sorted(sim.getParticleList(), key=lambda x: x.getId())[0].getOrientation()
q2 = RotSphere(id=6, posn=Vec3(-10, 5, 0), radius=0.5, mass=1.0)
q2.setOrientation(ORIENT)
sim.createParticle(q2)
sim.runTimeStep()
for c in sorted(sim.getParticleList(), key=lambda x: x.getId()):
    show("list%d" % c.getId(), c, ROT)
    c.setLinearVelocity(Vec3(1, 1, 1)); c.setTag(99)
print("@ unchanged", [(x.getId(), str(x.getVelocity()), x.getTag()) for x in sorted(sim.getParticleList(), key=lambda x: x.getId())])
p = NRotSphere(id=3, posn=Vec3(1, 2, 3), radius=0.5, mass=2.0)
show("N", p, COMMON)
show("Ndefault", NRotSphere(), COMMON)
p.setVelocity(Vec3(1, 0, 0)); show("N.setVelocity", p, ["getVelocity", "getLinearVelocity"])
p.setLinearVelocity(Vec3(2, 0, 0)); show("N.setLinearVelocity", p, ["getVelocity"])
p.setPosition(Vec3(7, 7, 7)); show("N.setPosition", p, ["getPosn", "getPosition", "getCenter", "getInitialPosn"])
p.setPosn(Vec3(8, 8, 8)); show("N.setPosn", p, ["getPosn", "getInitialPosition"])
p.setTag(12); show("N.setTag", p, ["getTag"])
show("Ncopy", NRotSphere(p), COMMON)
r = RotSphere(id=4, posn=Vec3(1, 2, 3), radius=0.5, mass=2.0)
show("R", r, ROT)
show("Rdefault", RotSphere(), ROT)
r.setAngularVelocity(Vec3(0, 0, 1)); show("R.setAngularVelocity", r, ["getAngularVelocity"])
r.setAngularAcceleration(Vec3(0, 1, 0)); show("R.setAngularAcceleration", r, ["getAngularAcceleration", "getAngularVelocity"])
r.setLinearAcceleration(Vec3(1, 1, 0)); show("R.setLinearAcceleration", r, ["getLinearAcceleration", "getAcceleration"])
r.setLinearVelocity(Vec3(0, 3, 0)); show("R.setLinearVelocity", r, ["getVelocity"])
r.setOrientation(ORIENT); show("R.setOrientation", r, ["getOrientation"])
r.setPosition(Vec3(9, 9, 9)); show("R.setPosition", r, ["getPosn", "getInitialPosn"])
r.setPosn(Vec3(1, 1, 1)); r.setTag(5); show("R.setPosn", r, ["getPosn", "getTag"])
show("Rcopy", RotSphere(r), ROT)
print("@ str", type(r.getPosn()).__name__, type(r.getId()).__name__, type(r.getMass()).__name__)
sim.exit()
