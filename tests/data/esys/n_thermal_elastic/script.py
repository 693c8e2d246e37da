# RotThermalSphere (Verlet-type rotational integrator) with RotThermalElasticPrms: four spheres
# of unequal radius, mass, spin and temperature colliding under gravity, one set non-dynamic
# (ESyS's thermal sphere ignores it). Rows: step id x y z vx vy vz wx wy wz T. Variant: elastic
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
def f17(v): return '%.17g' % v
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=3.0, verletDist=0.3)
sim.setNumTimeSteps(3000)
sim.setTimeStepSize(0.0005)
sim.setSpatialDomain(BoundingBox(Vec3(-20,-20,-20), Vec3(20,20,20)))
specs = [(0, (-1.6, 1.2, 0.1), 1.0, 1.0, (1.0, 0.0, 0.0), (0, 0, 2.0), 10.0, 1.5, 0.0),
         (1, (1.5, 0.9, -0.2), 0.8, 0.7, (-1.0, 0.1, 0.05), (1.0, 0, 0), 20.0, 2.0, 1e-3),
         (2, (0.1, 3.0, 0.3), 0.6, 0.5, (0.0, -1.5, 0.0), (0, 3.0, 0), 30.0, 0.0, 0.0),
         (3, (0.0, -1.2, 0.0), 1.2, 2.0, (0.0, 0.0, 0.0), (0, 0, 0), 40.0, 3.0, 0.01)]
for i, x, r, m, v, w, T, cp, a in specs:
    p = RotThermalSphere(id=i, posn=Vec3(*x), radius=r, mass=m)
    p.setLinearVelocity(Vec3(*v)); p.setAngularVelocity(Vec3(*w))
    p.setTemperature(T); p.setCp(cp); p.setExpansionCoeff1(a)
    sim.createParticle(p)
sim.setParticleNonDynamic(0)
sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0,-9.81,0)))
sim.createInteractionGroup(RotThermalElasticPrms(name="el", normalK=20000.0, diffusivity=0.5))
for n in range(1, 3001):
    sim.runTimeStep()
    if n % 10 == 0:
        for p in sorted(sim.getParticleList(), key=lambda q: q.getId()):
            x = p.getPosn(); v = p.getLinearVelocity(); w = p.getAngularVelocity()
            print(n, p.getId(), ' '.join(f17(c) for c in (x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], p.getTemperature())))
sim.exit()
