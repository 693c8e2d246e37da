# --- common header (inlined) ---
import os, sys
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import TaggedIdConnection
def f17(v):
    return '%.17g' % v
def v3(v):
    return ' '.join(f17(v[i]) for i in range(3))
def dump(sim, step, rot=False):
    ps = sorted(sim.getParticleList(), key=lambda p: p.getId())
    for p in ps:
        s = '%d %d %s %s' % (step, p.getId(), v3(p.getPosn()), v3(p.getVelocity()))
        if rot:
            s += ' ' + v3(p.getAngularVelocity())
        print(s)
def header(rot=False):
    cols = 'step id px py pz vx vy vz'
    if rot: cols += ' wx wy wz'
    print('# ' + cols)
def isaver(sim, grp, field, fname, fmt, n, scalar=True):
    P = InteractionScalarFieldSaverPrms if scalar else InteractionVectorFieldSaverPrms
# --- end header ---
# drop onto floorMesh.msh, outside boundary edge 0-1 (x=-5) by 0.3: touches only the edge line
# NRotSphere id 0, r=0.5, m=1 at (-5.3,0.6,2.5), v=0, GravityPrms(0,-9.81,0); target: mesh (floorMesh.msh via readMesh + NRotElasticTriMeshPrms normalK=1e4, or NRotElasticWall at y=0 normalK=1e4)
# dt=1e-4, 4000 steps, no damping. lines: step id px py pz vx vy vz
# pforce_all.txt: particle force RAW_WITH_ID every step (step id pos force)
N = 4000
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(N)
sim.setTimeStepSize(1e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
p = NRotSphere(id=0, posn=Vec3(-5.3,0.6,2.5), radius=0.5, mass=1.0); sim.createParticle(p)
sim.createInteractionGroup(GravityPrms(name="earth-gravity", acceleration=Vec3(0,-9.81,0)))
sim.readMesh(fileName="floorMesh.msh", meshName="floor_mesh")
sim.createInteractionGroup(NRotElasticTriMeshPrms(name="meshI", meshName="floor_mesh", normalK=10000.0))
header(rot=False)
dump(sim, 0, rot=False)
for n in range(1, N+1):
    sim.runTimeStep()
    dump(sim, n, rot=False)
sim.exit()
