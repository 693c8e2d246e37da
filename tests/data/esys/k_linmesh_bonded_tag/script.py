# NRotBondedLinMesh (2D) built by tag (MeshTagBuildPrms(1, -1)) on a kinked 2D line mesh
# (kinked.msh, edges of tag 0): discs resting on its edges (one below an edge, one untagged,
# one beyond the mesh's end) are bonded to the first edge they project onto; the mesh is
# translated (which moves its corners, not its edges), one node is moved, then every node is
# pulled down fast (bonds break, relative to the radius); NRotElastic between the discs.
# Rows "step id x y z vx vy vz"; every 100 steps rows "step 1000+edgeId stress(3) 0 0 0" from
# visitRefStressPairs2d.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-2.0, 0.5), 0.5, 0.3, 1), (1, (1.5, 1.1), 0.5, 0.3, 1), (2, (-1.0, -0.5), 0.5, 0.4, 1),
         (3, (6.3, 1.3), 0.5, 0.2, 1), (4, (4.5, 1.5), 0.5, 1.0, 1), (5, (-3.0, 0.4), 0.4, 0.2, 2),
         (6, (2.2, 1.27), 0.5, 0.8, 1)]
for i, x, r, m, t in specs:
    p = NRotSphere(id=i, posn=Vec3(x[0], x[1], 0.0), radius=r, mass=m)
    p.setTag(t)
    sim.createParticle(p)
sim.readMesh2D("kinked.msh", "line", 0)
sim.createInteractionGroup(NRotBondedLinMeshPrms("bonds", "line", 300.0, 0.3, MeshTagBuildPrms(1, -1)))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
class V:
    def visitRefStressPair(self, i, s):
        print(N, 1000 + i, f17(s[0]), f17(s[1]), f17(s[2]), 0, 0, 0)
for n in range(1, 1001):
    if n <= 300:
        sim.translateMeshBy("line", Vec3(0.001, 0.0005, 0.0))
    elif n <= 500:
        sim.moveSingleMeshNodeBy("line", 2, Vec3(0.0, -0.001, 0.0))
    elif n <= 800:
        for node in (0, 1, 2, 3):
            sim.moveSingleMeshNodeBy("line", node, Vec3(0.0, -0.004, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
    if n % 100 == 0:
        N = n
        sim.visitRefStressPairs2d("line", V())
sim.exit()
