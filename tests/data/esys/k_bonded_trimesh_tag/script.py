# NRotBondedTriMesh built by tag (MeshTagBuildPrms(1, 1): tags 1 and 3, not 2): particles over
# floorMesh.msh's triangles (one over the centre node, one beside the mesh, one too high) are
# bonded to the triangle under them; the mesh is lifted, one node pushed down (the triangles
# deform), then the mesh is pulled down fast, breaking the bonds of the heavier particles
# (breakDistance relative to the radius); NRotElastic between particles.
# Rows "step id x y z vx vy vz".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1200)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-3.0, 0.5, 1.0), 0.5, 1, 0.2), (1, (-1.0, 0.55, 3.5), 0.5, 1, 0.5),
         (2, (1.5, 0.45, 2.0), 0.45, 2, 0.3), (3, (2.0, 0.6, -2.0), 0.6, 1, 1.0),
         (4, (2.5, 0.5, -4.0), 0.5, 3, 0.125), (5, (0.0, 0.5, 0.0), 0.5, 1, 0.3),
         (6, (6.0, 0.5, 0.0), 0.5, 1, 0.125), (7, (1.0, 1.6, 1.0), 0.5, 1, 0.125),
         (8, (3.0, 0.5, 3.0), 0.5, 1, 0.8), (9, (-4.0, 0.4, 0.5), 0.4, 1, 0.064)]
for i, x, r, t, m in specs:
    p = NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setTag(t)
    sim.createParticle(p)
sim.readMesh("floorMesh.msh", "floor")
sim.createInteractionGroup(NRotBondedTriMeshPrms("bonds", "floor", 200.0, 0.3, MeshTagBuildPrms(1, 1)))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
for n in range(1, 1201):
    if n <= 300:
        sim.translateMeshBy("floor", Vec3(0.0, 0.0005, 0.0002))
    elif n <= 600:
        sim.moveSingleMeshNodeBy("floor", 5, Vec3(0.0, -0.001, 0.0005))
    elif n <= 900:
        sim.translateMeshBy("floor", Vec3(0.0005, -0.004, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
