# NRotElasticLinMesh (2D): discs on a kinked 2D line mesh (kinked.msh, edges of tag 0; the
# tag-1 edge is not read): on an edge, near the inner kink, below an edge (behind its normal),
# beyond the mesh's end node (corner contact); gravity, NRotElastic between the discs. The mesh
# is translated (translateMeshBy), then one node is moved (moveSingleMeshNodeBy).
# Rows "step id x y z vx vy vz".
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(1000)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
sim.force2dComputations(True)
specs = [(0, (-2.0, 0.45), 0.5, 0.3, (0.5, -0.2)), (1, (0.1, 0.6), 0.5, 0.3, (0.0, 0.0)),
         (2, (-1.0, -0.4), 0.5, 0.4, (0.0, 0.0)), (3, (6.3, 1.3), 0.5, 0.2, (0.0, 0.0)),
         (4, (4.0, 1.45), 0.5, 1.0, (-1.0, 0.0)), (5, (-3.2, 1.5), 0.4, 0.2, (0.0, -1.0))]
for i, x, r, m, v in specs:
    p = NRotSphere(id=i, posn=Vec3(x[0], x[1], 0.0), radius=r, mass=m)
    p.setLinearVelocity(Vec3(v[0], v[1], 0.0))
    sim.createParticle(p)
sim.readMesh2D("kinked.msh", "line", 0)
sim.createInteractionGroup(NRotElasticLinMeshPrms(name="mesh", meshName="line", normalK=800.0))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=500.0, scaling=True))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
for n in range(1, 1001):
    if n <= 300:
        sim.translateMeshBy("line", Vec3(0.001, 0.0005, 0.0))
    elif n <= 500:
        sim.moveSingleMeshNodeBy("line", 2, Vec3(0.0, -0.001, 0.0))
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2])))
sim.exit()
