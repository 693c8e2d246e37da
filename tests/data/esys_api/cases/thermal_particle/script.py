# RotThermalSphere's accessors and setters: on particles made in Python (default, full and copy
# constructors; setTemperature sets the equilibrium temperature too), and on the copies
# getParticleList returns from a RotThermalSphere model after a few steps under gravity with a
# RotThermalFriction contact (the temperatures never change in ESyS 2.3.5); an NRotSphere created
# into the thermal model (ESyS refuses a RotSphere); visitParticlesWithId's visitRotThermalSphere.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def show(tag, p, names):
    for n in names:
        v = getattr(p, n)()
        if hasattr(v, "toList"):
            v = " ".join("%.17g" % c for c in v.toList())
        elif isinstance(v, float):
            v = "%.17g" % v
        print("@", tag, n, v)
NAMES = ["getCenter", "getCentre", "getId", "getInitialPosition", "getInitialPosn",
         "getLinearVelocity", "getMass", "getPosition", "getPosn", "getRad", "getRadius",
         "getTag", "getLinearAcceleration", "getAngularAcceleration", "getAngularVelocity",
         "getOrientation", "getTemperature", "getEquilibTemperature", "getEquilibRadius",
         "getCp", "getExpansionCoeff0", "getExpansionCoeff1", "getExpansionCoeff2"]
p = RotThermalSphere()
show("default", p, ["getId", "getTag", "getRad", "getMass", "getTemperature",
                    "getEquilibTemperature", "getEquilibRadius", "getCp"])
q = RotThermalSphere(id=1, posn=Vec3(0, 0, 0), radius=1.0, mass=2.0)
show("new", q, NAMES)
q.setEquilibTemperature(5.0)
q.setTemperature(25.0)
show("set1", q, ["getTemperature", "getEquilibTemperature"])
q.setEquilibTemperature(20.0)
q.setEquilibRadius(0.9)
q.setCp(3.0)
q.setExpansionCoeff0(1e-5); q.setExpansionCoeff1(1e-4); q.setExpansionCoeff2(1e-3)
q.setAngularVelocity(Vec3(0.0, 0.0, 0.5))
q.setLinearVelocity(Vec3(0.5, 0.0, 0.0))
q.setTag(3)
show("set2", q, NAMES)
c = RotThermalSphere(q)
show("copy", c, NAMES)
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(0.01)
sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))
sim.createParticle(q)
r = RotThermalSphere(id=2, posn=Vec3(1.9, 0.2, 0), radius=1.0, mass=1.0)
r.setTemperature(40.0); r.setCp(1.0); r.setAngularVelocity(Vec3(1.0, 0.0, 0.0))
sim.createParticle(r)
try:
    sim.createParticle(RotSphere(id=5, posn=Vec3(-5, 0, 0), radius=1.5, mass=1.0))
except RuntimeError:
    print("@ RotSphere refused")
sim.createParticle(NRotSphere(id=6, posn=Vec3(5, 5, 0), radius=0.5, mass=1.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
sim.createInteractionGroup(RotThermalFrictionPrms(name="f", normalK=1000.0, dynamicMu=0.3, staticMu=0.5, shearK=500.0, diffusivity=0.1))
sim.setTimeStepSize(0.01)
for n in range(10):
    sim.runTimeStep()
for p in sorted(sim.getParticleList(), key=lambda p: p.getId()):
    show("list%d" % p.getId(), p, NAMES)
    print("@ type", p.getId(), type(p).__name__)
class V:
    def visitRotThermalSphere(self, p):
        print("@ visit", p.getId(), "%.17g" % p.getTemperature())
sim.visitParticlesWithId([1, 2, 5, 6], V())
print("@ ptype", sim.getParticleType())
sim.exit()
