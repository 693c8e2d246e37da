"""The ``esys.lsm`` namespace: LsmMpi, particles, Runnable and the interaction parameter records.

LsmMpi keeps ESyS's call protocol (initNeighbourSearch, setTimeStepSize, setSpatialDomain, then
particles, walls and interaction groups) and drives one ``engine.Simulation``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from engine.compat import UnsupportedEsysCall, unsupported
from engine.compat.fieldsavers import (
    FIELD_SAVER_PRMS,
    InteractionScalarFieldSaverPrms,
    ParticleScalarFieldSaverPrms,
    WallVectorFieldSaverPrms,
)
from engine.compat.snapshot import CheckPointPrms, TextSnapshotter
from engine.compat.vec import BoundingBox, Vec3
from engine.domain import Domain
from engine.laws import LAWS, prms_classes
from engine.mesh import add_mesh, read_msh
from engine.particles import PARTICLE_TYPES
from engine.simulation import Simulation


def _vec(v, what: str) -> np.ndarray:
    try:
        a = np.array([float(c) for c in v], dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a Vec3, got {v!r}") from None
    if a.shape != (3,):
        raise ValueError(f"{what} must have 3 components, got {v!r}")
    return a


class _Sphere:
    """Common part of NRotSphere / RotSphere (and the packers' SimpleSphere). As in ESyS, a
    sphere made in Python has tag -1 unless given one."""

    def __init__(self, id=0, posn=Vec3(), radius=1.0, mass=None, tag=-1):
        if not isinstance(id, (int, np.integer)) or isinstance(id, bool) or id < 0:
            raise ValueError(f"{type(self).__name__}: id must be an integer >= 0, got {id!r}")
        if not (isinstance(radius, (int, float, np.floating)) and radius > 0):
            raise ValueError(f"{type(self).__name__}: radius must be > 0, got {radius!r}")
        self._id = int(id)
        self._pos = Vec3(posn)
        self._rad = float(radius)
        self._mass = float(mass) if mass is not None else self._rad ** 3
        if not self._mass > 0:
            raise ValueError(f"{type(self).__name__}: mass must be > 0, got {mass!r}")
        self._tag = int(tag)
        self._vel = Vec3()
        self._angvel = Vec3()
        self._init = Vec3(posn)
        self._force = Vec3()

    # ESyS getters and setters
    def getId(self):
        return self._id

    def getTag(self):
        return self._tag

    def setTag(self, tag):
        self._tag = int(tag)

    def getPosn(self):
        return self._pos

    def setPosn(self, posn):
        self._pos = Vec3(posn)

    def getInitialPosn(self):
        return self._init

    def getRadius(self):
        return self._rad

    getRad = getRadius

    def getMass(self):
        return self._mass

    def setMass(self, m):
        self._mass = float(m)

    def getVelocity(self):
        return self._vel

    getLinearVelocity = getVelocity

    def setLinearVelocity(self, v):
        self._vel = Vec3(v)

    setVelocity = setLinearVelocity

    def getForce(self):
        return self._force

    def translateBy(self, v):
        self._pos = self._pos + Vec3(v)

    def __repr__(self):
        return f"{type(self).__name__}(id={self._id}, posn={self._pos}, radius={self._rad})"


class NRotSphere(_Sphere):
    """ESyS NRotSphere(id, posn, radius, mass): a sphere with 3 translational DOF."""


class RotSphere(_Sphere):
    """ESyS RotSphere(id, posn, radius, mass): a sphere that also rotates."""

    def getAngularVelocity(self):
        return self._angvel

    getAngVel = getAngularVelocity

    def setAngularVelocity(self, w):
        self._angvel = Vec3(w)

    def getOrientation(self):
        return getattr(self, "_quat", (1.0, 0.0, 0.0, 0.0))


class SimpleSphere(_Sphere):
    """A packer's sphere (mass r^3 and tag 0, as ESyS's SimpleSphere conversion gives)."""

    def __init__(self, id=0, posn=Vec3(), radius=1.0, mass=None, tag=0):
        super().__init__(id, posn, radius, mass, tag)


@dataclass(frozen=True)
class RestartCheckPointPrms(CheckPointPrms):
    """ESyS RestartCheckPointPrms(fileNamePrefix, beginTimeStep, endTimeStep, timeStepIncr)."""


class _RestartCheckPointer:
    def __init__(self, prms):
        self.prms = prms

    def on_step(self, sim) -> None:
        if sim.step > 0 and self.prms.is_save_step(sim.step):
            from engine.checkpoint import save_checkpoint
            for s in sim.savers:
                if hasattr(getattr(s, "sink", None), "_fh"):
                    s.sink._fh.flush()
            whole = sim.global_simulation()
            if whole is not None:
                save_checkpoint(whole, f"{self.prms.fileNamePrefix}_t={sim.step}.h5")


class Runnable:
    """ESyS Runnable: subclass it and implement run(); add it with add*TimeStepRunnable."""

    def __init__(self):
        pass

    def run(self):
        pass


class LsmMpi:
    """ESyS LsmMpi(numWorkerProcesses, mpiDimList) on the dembatch engine."""

    def __init__(self, numWorkerProcesses=1, mpiDimList=None):
        if not isinstance(numWorkerProcesses, int) or numWorkerProcesses < 1:
            raise ValueError(f"LsmMpi: numWorkerProcesses must be an integer >= 1, "
                             f"got {numWorkerProcesses!r}")
        if mpiDimList is not None:
            dims = list(mpiDimList)
            if len(dims) != 3 or any(not isinstance(d, int) or d < 0 for d in dims):
                raise ValueError(f"LsmMpi: mpiDimList must be 3 integers >= 0, got {mpiDimList!r}")
        self.numWorkerProcesses = numWorkerProcesses
        self.mpiDimList = list(mpiDimList) if mpiDimList is not None else [0, 0, 0]
        self._particle_type = None
        self._grid = None
        self._verlet = None
        self._num_steps = 0
        self._dt = None
        self._two_d = False
        self._domain = None
        self._sim: Simulation | None = None
        self._pending: list = []
        self._split = False          # split over the MPI ranks (done before the first step)

    # ----------------------------------------------------------- configuration
    def initNeighbourSearch(self, particleType, gridSpacing, verletDist):
        if particleType not in PARTICLE_TYPES:
            raise ValueError(f"initNeighbourSearch: particleType must be one of "
                             f"{', '.join(PARTICLE_TYPES)}, got {particleType!r}")
        if self._sim is not None:
            raise ValueError("initNeighbourSearch must be called before particles are created")
        for name, v in (("gridSpacing", gridSpacing), ("verletDist", verletDist)):
            if not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"initNeighbourSearch: {name} must be > 0, got {v!r}")
        self._particle_type = particleType
        self._grid = float(gridSpacing)
        self._verlet = float(verletDist)

    def setNumTimeSteps(self, numTimeSteps):
        if not isinstance(numTimeSteps, (int, np.integer)) or numTimeSteps < 0:
            raise ValueError(f"setNumTimeSteps: the number of steps must be an integer >= 0, "
                             f"got {numTimeSteps!r}")
        self._num_steps = int(numTimeSteps)

    def getNumTimeSteps(self):
        return self._num_steps

    def setTimeStepSize(self, dt):
        if not isinstance(dt, (int, float)) or not dt > 0:
            raise ValueError(f"setTimeStepSize: dt must be > 0, got {dt!r}")
        self._dt = float(dt)
        if self._sim is not None:
            self._sim.set_dt(self._dt)

    def getTimeStepSize(self):
        return self._dt

    def getTimeStep(self):
        return self._sim.step if self._sim is not None else 0

    def force2dComputations(self, do2d=True):
        if self._sim is not None and (self._sim.pair_groups or self._sim.wall_groups
                                      or self._sim.body_groups or self._sim.damping_groups):
            raise ValueError("force2dComputations must be called before createInteractionGroup")
        self._two_d = bool(do2d)
        if self._domain is not None:
            self._set_domain(self._domain.lo, self._domain.hi, self._domain.periodic_x)

    def setSpatialDomain(self, bBox, circDimList=None):
        circ = [False, False, False] if circDimList is None else [bool(c) for c in circDimList]
        if len(circ) != 3:
            raise ValueError(f"setSpatialDomain: circDimList must have 3 entries, "
                             f"got {circDimList!r}")
        if circ[1] or circ[2]:
            raise unsupported("setSpatialDomain with periodic y or z",
                              "only circDimList=[True, False, False] is periodic in dembatch")
        self._set_domain(tuple(bBox.getMinPt()), tuple(bBox.getMaxPt()), circ[0])

    def _set_domain(self, lo, hi, periodic_x):
        self._domain = Domain(lo, hi, periodic_x=periodic_x, two_d=self._two_d)
        if self._sim is not None:
            if self._sim.particles.n or self._pending:
                raise ValueError("setSpatialDomain must be called before particles are created")
            self._sim = None

    # ----------------------------------------------------------- the engine
    def _engine(self) -> Simulation:
        """The simulation, with every particle created so far added to it."""
        self._ensure_sim()
        if self._pending:
            self._flush()
        return self._sim

    def _ensure_sim(self) -> None:
        if self._sim is None:
            if self._particle_type is None:
                raise ValueError("initNeighbourSearch must be called first")
            if self._domain is None:
                raise ValueError("setSpatialDomain must be called before particles, walls or "
                                 "interactions are created")
            if self._dt is None:
                raise ValueError("setTimeStepSize must be called before particles, walls or "
                                 "interactions are created")
            self._sim = Simulation(self._domain, self._grid, self._verlet, self._dt,
                                   self._particle_type)

    def _stepping(self) -> Simulation:
        """The engine, split over the ranks before the first step when the script was
        launched with ``mpiexec -n N`` (N ranks, whatever numWorkerProcesses says;
        mpiDimList, if given, must fit N)."""
        sim = self._engine()
        if not self._split:
            self._split = True
            from engine.parallel import make_parallel, world
            comm = world()
            if comm is not None:
                from engine.parallel import DecompositionError
                dims = self.mpiDimList if any(self.mpiDimList) else None
                try:
                    self._sim = sim = make_parallel(sim, comm, dims)
                except DecompositionError as exc:
                    hint = ""
                    if dims and int(np.prod(dims)) != comm.Get_size():
                        hint = (f" (dembatch has no master process: ESyS's mpirun -np "
                                f"{int(np.prod(dims)) + 1} is mpiexec -n {int(np.prod(dims))} "
                                f"here)")
                    raise DecompositionError(f"{exc}{hint}") from None
        return sim

    def _particles(self):
        """(particle arrays in id order, inner mask) of the whole simulation, on every rank."""
        return self._engine().gather_particles(
            ("id", "pos", "rad", "mass", "tag", "vel", "pos0", "force", "angvel", "quat"))

    def _flush(self):
        ps = self._pending
        self._pending = []
        if self._sim.n_ranks > 1:
            raise ValueError("particles cannot be created after the run has started on "
                             "several MPI ranks")
        rot = self._sim.rotational
        self._sim.add_particles(
            pos=np.array([p.getPosn().toTuple() for p in ps]),
            rad=np.array([p.getRadius() for p in ps]),
            mass=np.array([p.getMass() for p in ps]),
            ids=np.array([p.getId() for p in ps], dtype=np.int64),
            tags=np.array([p.getTag() for p in ps], dtype=np.int64),
            vel=np.array([p.getVelocity().toTuple() for p in ps]),
            angvel=np.array([p._angvel.toTuple() for p in ps]) if rot else None)

    @property
    def simulation(self) -> Simulation:
        """The engine simulation behind this LsmMpi (dembatch extension)."""
        return self._engine()

    # ----------------------------------------------------------- particles
    def createParticle(self, particle):
        if not isinstance(particle, _Sphere):
            raise ValueError(f"createParticle needs an NRotSphere or RotSphere, got "
                             f"{type(particle).__name__}")
        if isinstance(particle, RotSphere) and self._particle_type == "NRotSphere":
            raise ValueError("createParticle: a RotSphere in a simulation initialised with "
                             "particleType='NRotSphere'")
        self._ensure_sim()
        self._pending.append(particle)

    def createParticles(self, particles):
        for p in particles:
            self.createParticle(p)

    def getNumParticles(self):
        sim = self._engine()
        return int(sim.reduce_sum(int(sim.inner_mask()[:sim.n_owned].sum())))

    def getParticleList(self):
        """Copies of the particles inside the domain, in id order (ESyS: grid-cell order);
        on several ranks, every rank gets the whole list."""
        sim = self._engine()
        p, inner = self._particles()
        sel = np.flatnonzero(inner)
        sel = sel[np.argsort(p["id"][sel], kind="stable")]
        cls = RotSphere if sim.rotational else NRotSphere
        out = []
        for k in sel:
            s = cls(int(p["id"][k]), Vec3(*p["pos"][k]), float(p["rad"][k]),
                    float(p["mass"][k]), int(p["tag"][k]))
            s._vel = Vec3(*p["vel"][k])
            s._init = Vec3(*p["pos0"][k])
            s._force = Vec3(*p["force"][k])
            if sim.rotational:
                s._angvel = Vec3(*p["angvel"][k])
                s._quat = tuple(float(c) for c in p["quat"][k])
            out.append(s)
        return out

    def getParticlePosn(self, id):
        p, _ = self._particles()
        k = np.flatnonzero(p["id"] == id)
        if not k.size:
            raise ValueError(f"getParticlePosn: no particle with id {id}")
        return Vec3(*p["pos"][k[0]])

    def setParticleDensity(self, tag, mask, Density):
        self._engine().set_density(int(tag), int(mask), float(Density))

    def setParticleNonDynamic(self, tag):
        self._engine().set_motion(int(tag), translate=False, rotate=False)

    def setParticleNonTranslational(self, tag):
        self._engine().set_motion(int(tag), translate=False)

    def setParticleNonRotational(self, tag):
        self._engine().set_motion(int(tag), rotate=False)

    # ----------------------------------------------------------- walls & interactions
    def createWall(self, name, posn, normal):
        self._engine().add_wall(name, _vec(posn, f"createWall {name!r} posn"),
                                _vec(normal, f"createWall {name!r} normal"))

    def createInteractionGroup(self, prms):
        rec = LAWS.get(type(prms).__name__)
        if rec is None or rec.prms is not type(prms):
            raise unsupported(f"createInteractionGroup({type(prms).__name__})")
        return self._engine().add_interaction(prms)

    def createConnections(self, connections):
        """Bonds from a ConnectionFinder (or any iterable of (id1, id2, tag) triples)."""
        sim = self._engine()
        if hasattr(connections, "connection_arrays"):
            id1, id2, tag = connections.connection_arrays()
        else:
            rows = [tuple(c) for c in connections]
            if not rows:
                return
            id1, id2, tag = (np.array(col, dtype=np.int64) for col in zip(*rows))
        sim.add_connections(id1, id2, tag)

    def readGeometry(self, fileName):
        """ESyS readGeometry: particles (mass from unit density: 4/3 pi r^3, 2D pi r^2) and
        bonds from a GenGeo/ESyS .geo file; the file's bounding box and periodicity become the
        spatial domain unless setSpatialDomain was called."""
        from engine.geometry import read_geo
        geo = read_geo(fileName)
        if self._domain is None:
            self._two_d = self._two_d or geo["dim"] == "2D"
            self._set_domain(tuple(geo["bbox_min"]), tuple(geo["bbox_max"]),
                             bool(geo["periodic"][0]))
        sim = self._engine()
        r = geo["rad"]
        mass = (np.pi * r * r) if geo["dim"] == "2D" else (4.0 / 3.0) * np.pi * r ** 3
        sim.add_particles(geo["pos"], r, mass=mass, ids=geo["id"], tags=geo["tag"])
        if geo["bond_id1"].shape[0]:
            sim.add_connections(geo["bond_id1"], geo["bond_id2"], geo["bond_tag"])

    def readMesh(self, fileName, meshName):
        """ESyS readMesh: a triangle mesh wall from an ESyS .msh file."""
        add_mesh(self._engine(), read_msh(fileName, meshName))

    def createExclusion(self, interactionName1, interactionName2):
        self._engine().create_exclusion(interactionName1, interactionName2)

    def moveWallBy(self, name, move):
        self._engine().move_wall_by(name, _vec(move, "moveWallBy displacement"))

    def applyForceToWall(self, interactionName, force):
        self._engine().apply_force_to_wall(interactionName, _vec(force, "applyForceToWall force"))

    def getWallPosition(self, name):
        return Vec3(*self._engine().wall(name).origin)

    def getWallForce(self, name):
        return Vec3(*self._engine().wall(name).force)

    # ----------------------------------------------------------- running
    def addPreTimeStepRunnable(self, runnable):
        if not callable(getattr(runnable, "run", None)):
            raise ValueError("addPreTimeStepRunnable needs an object with a run() method")
        self._engine().pre_step.append(runnable)

    def addPostTimeStepRunnable(self, runnable):
        if not callable(getattr(runnable, "run", None)):
            raise ValueError("addPostTimeStepRunnable needs an object with a run() method")
        self._engine().post_step.append(runnable)

    def createCheckPointer(self, prms):
        if not isinstance(prms, CheckPointPrms):
            raise ValueError(f"createCheckPointer needs CheckPointPrms, got {type(prms).__name__}")
        self._engine().savers.append(TextSnapshotter(prms, self.getNumTimeSteps))

    def createRestartCheckPointer(self, prms):
        """ESyS createRestartCheckPointer(RestartCheckPointPrms(...)): HDF5 restart checkpoints
        ``<prefix>_t=<step>.h5`` (dembatch's format: exact, not ESyS's 12-digit text)."""
        if not isinstance(prms, RestartCheckPointPrms):
            raise ValueError(f"createRestartCheckPointer needs RestartCheckPointPrms, got "
                             f"{type(prms).__name__}")
        self._engine().savers.append(_RestartCheckPointer(prms))

    def loadCheckPoint(self, checkPointPrefix, timeStep):
        """ESyS loadCheckPoint(checkPointPrefix, timeStep): continue from the checkpoint that
        createRestartCheckPointer wrote at that step. Particles, walls, meshes, interaction
        groups, bonds and native loaders come back; Python runnables and field savers are
        added again by the script, as in ESyS."""
        from engine.checkpoint import load_checkpoint
        path = f"{checkPointPrefix}_t={int(timeStep)}.h5"
        sim = load_checkpoint(path)
        sim.savers = [s for s in sim.savers if getattr(s, "sink", None) is not None]
        self._sim = sim
        self._pending = []
        self._domain = sim.domain
        self._dt = sim.dt
        self._two_d = sim.domain.two_d

    def createFieldSaver(self, prms):
        if not isinstance(prms, FIELD_SAVER_PRMS):
            raise unsupported(f"createFieldSaver({type(prms).__name__})")
        sim = self._engine()
        sim.savers.append(prms.make_saver(sim))

    def runTimeStep(self):
        self._stepping().step_once()

    def run(self):
        sim = self._stepping()
        while sim.step < self._num_steps:
            sim.step_once()
        for s in sim.savers:
            if hasattr(s, "sink") and hasattr(s.sink, "_fh"):
                s.sink._fh.flush()

    def exit(self):
        if self._sim is not None:
            for s in self._sim.savers:
                if hasattr(s, "close"):
                    s.close()

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        raise unsupported(f"LsmMpi.{name}")


# ESyS names that exist in esys.lsm; those that no registered law provides (and no class here)
# fail with a one-line UnsupportedEsysCall naming them.
_ESYS_PRMS_NAMES = (
    "RotBondPrms", "RotThermBondPrms", "CappedNRotBondPrms",
    "NRotBondedTriMeshPrms", "NRotElasticMesh2DPrms",
    "ParticleVectorFieldSaverPrms", "InteractionVectorFieldSaverPrms",
    "WallScalarFieldSaverPrms", "TriangleScalarFieldSaverPrms",
    "HertzianElasticPrms", "HertzianViscoElasticFrictionPrms",
    "HertzianViscoElasticPrms", "LinearDashpotPrms", "LocalDampingPrms", "ABCDampingPrms",
    "RotLocalDampingPrms", "BuoyancyPrms", "ViscWallPrms", "SoftBondedWallPrms",
    "TaggedElasticWallPrms", "RotThermElasticPrms", "RotThermFrictionPrms", "SphereBodyPrms",
    "ElasticSphereBodyPrms", "MeshTagPrms",
)
UNSUPPORTED_NAMES = tuple(n for n in _ESYS_PRMS_NAMES if n not in LAWS)


def _make_unsupported(name: str):
    def stub(*args, **kwargs):
        raise unsupported(f"esys.lsm.{name}")
    stub.__name__ = name
    stub.__doc__ = f"Not supported by dembatch: calling {name} raises UnsupportedEsysCall."
    return stub


_unsupported = {n: _make_unsupported(n) for n in UNSUPPORTED_NAMES}
globals().update(_unsupported)
globals().update(prms_classes())    # every registered law, by its ESyS name

__all__ = [
    "LsmMpi", "NRotSphere", "RotSphere", "SimpleSphere", "Runnable", "CheckPointPrms",
    "Vec3", "BoundingBox", "UnsupportedEsysCall", "ParticleScalarFieldSaverPrms",
    "InteractionScalarFieldSaverPrms", "WallVectorFieldSaverPrms", "RestartCheckPointPrms",
    *prms_classes(), *UNSUPPORTED_NAMES,
]
