# Triangle field savers: spheres dropped onto floorMesh.msh (four triangles) under gravity;
# per-triangle force and pressure (RAW) every 100 steps. Triangles 0 and 1 have a right angle
# at their first vertex, where 2.3.5's area (a dot product) is 0: pressure inf / nan
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
sim.setNumTimeSteps(1500)
sim.setTimeStepSize(0.0001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
for i, x in enumerate([(2.5, 0.52, 2.5), (-2.0, 0.45, 1.0), (1.0, 0.48, -3.0), (-3.0, 0.7, 3.5)]):
    sim.createParticle(NRotSphere(id=i, posn=Vec3(*x), radius=0.5, mass=1.0))
sim.readMesh(fileName="floorMesh.msh", meshName="floor")
sim.createInteractionGroup(NRotElasticTriMeshPrms(name="floor_el", meshName="floor", normalK=1.0e4))
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.addVectorTriangleSaveField(TriangleVectorFieldSaverPrms(meshName="floor", fieldName="force",
    fileName="tri_force", fileFormat="RAW", beginTimeStep=0, endTimeStep=1500, timeStepIncr=100))
sim.addScalarTriangleSaveField(TriangleScalarFieldSaverPrms(meshName="floor", fieldName="pressure",
    fileName="tri_pressure", fileFormat="RAW", beginTimeStep=0, endTimeStep=1500, timeStepIncr=100))
sim.createFieldSaver(ParticleVectorFieldSaverPrms(fieldName="force", fileName="pforce",
    fileFormat="RAW_WITH_ID", beginTimeStep=0, endTimeStep=1500, timeStepIncr=300))
sim.run()
