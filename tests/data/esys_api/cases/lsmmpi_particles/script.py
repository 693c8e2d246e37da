# LsmMpi's particle methods on six NRotSpheres: extents, counts, type, version, nearest
# particle, positions, getParticleList(idList), visitParticlesWithId, the velocity / position /
# tag setters (by id and by tag, unknown ids included), then ten steps under gravity and
# NRotElastic so that the changes show in the motion.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f(v): return '%.17g' % v
def v3(v): return ' '.join(f(v[i]) for i in range(3))
def plist(sim, ids=None):
    ps = sim.getParticleList() if ids is None else sim.getParticleList(ids)
    return sorted(ps, key=lambda p: p.getId())
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
a = Vec3(); b = Vec3()
print("@ init0", sim.getInitMinMaxPt(a, b), a, b)
for i in range(6):
    p = NRotSphere(id=i, posn=Vec3(-5+2.1*i, 1.0 + 0.1*i, 0), radius=1.0, mass=1.0+i)
    p.setTag(i % 3)
    sim.createParticle(p)
print("@ init", sim.getInitMinMaxPt(a, b), a, b)
print("@ cur", sim.getCurMinMaxPt(curMinPt=a, curMaxPt=b), a, b)
print("@ n", sim.getNumParticles(), sim.getParticleType(), sim.getNumWorkerProcesses(), sim.getLsmVersion())
print("@ closest", sim.findClosestParticle(Vec3(0,0,0)), sim.findClosestParticle(pt=Vec3(3,3,0)))
print("@ posn", sim.getParticlePosn(2), sim.getParticlePosn(id=5))
print("@ list", [p.getId() for p in plist(sim)])
print("@ listid", [p.getId() for p in plist(sim, [4, 1, 2])])
print("@ listid2", [p.getId() for p in plist(sim, [5, 77])])
print("@ listempty", [p.getId() for p in plist(sim, [])])
print("@ listkw", [p.getId() for p in sorted(sim.getParticleList(idList=[3]), key=lambda p: p.getId())])
class V:
    def __init__(self): self.seen = []
    def visitNRotSphere(self, p): self.seen.append((p.getId(), str(p.getPosn()), type(p).__name__))
v = V(); sim.visitParticlesWithId([3, 0, 9], v); print("@ visit", sorted(v.seen))
v = V(); sim.visitParticlesWithId(idList=[], particleVisitor=v); print("@ visitempty", sorted(v.seen))
sim.setParticleVelocity(1, Vec3(1, 2, 3))
sim.setParticleVelocity(id=2, Velocity=Vec3(-1, 0, 0))
sim.setTaggedParticleVelocity(2, Vec3(0, 0, 0.5))
sim.setTaggedParticleVelocity(tag=0, Velocity=Vec3(0.25, 0, 0))
sim.moveTaggedParticlesBy(1, Vec3(0, 0.5, 0))
sim.moveTaggedParticlesBy(tag=7, displacement=Vec3(0, 0.5, 0))
sim.moveParticleTo(3, Vec3(0.5, 2.0, 1.0))
sim.moveParticleTo(id=4, posn=Vec3(4.0, -1.0, 0.0))
# the particle moved last is still in the neighbour-table cell it was created in: not found
sim.tagParticleNearestTo(8, 12, Vec3(4.1, -1.0, 0.0))
sim.tagParticleNearestTo(tag=3, mask=-1, Position=Vec3(-5, 1, 0))
sim.tagParticleNearestTo(tag=12, mask=4, Position=Vec3(-0.5, 1.1, 0))
sim.setParticleVelocity(77, Vec3(9, 9, 9))
for p in plist(sim):
    print("@ p", p.getId(), p.getTag(), v3(p.getPosn()), v3(p.getVelocity()), v3(p.getInitialPosn()), f(p.getMass()))
print("@ cur2", sim.getCurMinMaxPt(a, b), a, b)
print("@ init2", sim.getInitMinMaxPt(initMinPt=a, initMaxPt=b), a, b)
sim.createInteractionGroup(NRotElasticPrms(name="e", normalK=1000.0, scaling=True))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
for n in range(1, 11):
    sim.runTimeStep()
    if n in (1, 5, 10):
        for p in plist(sim):
            print("@ s", n, p.getId(), p.getTag(), v3(p.getPosn()), v3(p.getVelocity()))
print("@ closest2", sim.findClosestParticle(Vec3(0.5,2.0,1.0)))
print("@ ts", sim.getTimeStep(), sim.getNumTimeSteps(), sim.getTimeStepSize(), sim.getNumParticles())
sim.exit()
