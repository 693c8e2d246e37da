# Triangle meshes made and moved from a script: createTriMesh (nodes and faces as sequences),
# readMesh(fileName, meshName, tag) keeping one tag's triangles, translateMeshBy and
# moveSingleMeshNodeBy during the run (the face normals follow the moved node), and
# visitNodeRefs2d on a triangle mesh. Two balls fall onto the meshes under gravity: "plate" faces
# up; the tag-2 triangle of "lower" faces down, so (in ESyS 2.3.5 as here) it pushes the ball
# above it down through itself.
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f(v): return '%.17g' % v
def v3(v): return ' '.join(f(v[i]) for i in range(3))
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(300)
sim.setTimeStepSize(0.002)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-5,-10), Vec3(10,10,10)))
sim.createParticle(NRotSphere(id=0, posn=Vec3(-1.0, 0.8, -1.0), radius=0.5, mass=1.0))
sim.createParticle(NRotSphere(id=1, posn=Vec3(2.0, -1.2, 2.5), radius=0.5, mass=1.0))
nodes = [(0, Vec3(-3, 0, -3)), (1, Vec3(3, 0, -3), 4), (2, Vec3(3, 0, 3)), (5, Vec3(-3, 0, 3), 7)]
faces = [(100, (0, 1, 2)), (101, (0, 2, 5), 3)]
sim.createTriMesh(meshName="plate", nodeSequence=nodes, faceSequence=faces)
sim.readMesh("tagged.msh", "lower", 2)
sim.createInteractionGroup(NRotElasticTriMeshPrms(name="pm", meshName="plate", normalK=1000.0))
sim.createInteractionGroup(NRotElasticTriMeshPrms(name="lm", meshName="lower", normalK=1000.0))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
class NodeIds:
    def __init__(self): self.ids = []
    def visitNodeRef(self, i): self.ids.append(i)
v = NodeIds(); sim.visitNodeRefs2d("plate", v); print("@ nodes", v.ids)
v = NodeIds(); sim.visitNodeRefs2d(meshName="lower", nodeRefVisitor=v); print("@ nodes", v.ids)
for n in range(1, 301):
    if n == 100:
        sim.translateMeshBy("plate", Vec3(0.0, 0.05, 0.0))
    if n == 150:
        sim.moveSingleMeshNodeBy(meshName="plate", nodeId=5, delta=Vec3(0.0, 0.3, 0.0))
    if n == 200:
        sim.translateMeshBy(meshName="lower", translation=Vec3(0.0, 0.1, 0.0))
    sim.runTimeStep()
    if n % 25 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            print("@ s", n, p.getId(), v3(p.getPosn()), v3(p.getVelocity()))
sim.exit()
