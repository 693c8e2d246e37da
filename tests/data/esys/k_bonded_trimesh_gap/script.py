# NRotBondedTriMesh built by gap (MeshGapBuildPrms(0.1): |distance to the triangle - r| < 0.1)
# over floorMesh.msh, with NRotElasticTriMesh on the same mesh: one particle over the shared
# edge of two triangles (bonded to the first), two with too large a gap, one overlapping the
# mesh; the mesh is sheared sideways, lowered, pushed up fast, then pulled down fast (bonds
# break); NRotElastic between particles. Rows "step id x y z vx vy vz".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-3.0, 0.5, 1.0), 0.5, 0.2), (1, (-1.0, 0.58, 3.5), 0.5, 0.5),
         (2, (1.5, 0.62, 2.0), 0.5, 0.3), (3, (2.0, 0.45, -2.0), 0.5, 1.0),
         (4, (3.0, 0.52, 3.0), 0.4, 0.125), (5, (-2.5, 0.5, 2.5), 0.5, 0.3),
         (6, (4.0, 0.55, -1.0), 0.5, 0.4)]
for i, x, r, m in specs:
    sim.createParticle(NRotSphere(id=i, posn=Vec3(*x), radius=r, mass=m))
sim.readMesh("floorMesh.msh", "floor")
sim.createInteractionGroup(NRotBondedTriMeshPrms(name="bonds", meshName="floor", normalK=300.0,
                                                 breakDistance=0.4, buildPrms=MeshGapBuildPrms(0.1)))
sim.createInteractionGroup(NRotElasticTriMeshPrms(name="contact", meshName="floor", normalK=1000.0))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
for n in range(1, 1001):
    if n <= 300:
        sim.translateMeshBy("floor", Vec3(0.0004, 0.0, 0.0003))
    elif n <= 500:
        sim.translateMeshBy("floor", Vec3(0.0, -0.001, 0.0))
    elif n <= 800:
        sim.translateMeshBy("floor", Vec3(0.0, 0.003, 0.0))
    else:
        sim.translateMeshBy("floor", Vec3(0.0, -0.005, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
