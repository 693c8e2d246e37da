"""The ``esys.lsm`` namespace: LsmMpi, the particle classes, Runnable and the parameter records.

LsmMpi keeps ESyS's call protocol (initNeighbourSearch, setTimeStepSize, setSpatialDomain, then
particles, walls and interaction groups) and drives one ``engine.Simulation``; every method of
ESyS 2.3.5's LsmMpi is here with ESyS's argument names (positional and keyword), or is listed
with its reason in engine/compat/names.py. Behaviour is ESyS's as measured on Debian's
esys-particle 2.3.5 (tests/data/esys_api, tests/test_esys_lsmmpi.py); where ESyS crashes, hangs
or silently does nothing, the method's docstring says what dembatch does instead.

Particles created while a run is going on (by a Runnable, or between runTimeStep calls) take
part at once, as in ESyS, which adds them and makes a neighbour search right away: they are
added after the Runnable returns (or at the next LsmMpi call), with a neighbour rebuild, on any
number of MPI ranks. A pair interaction group created during a run acts from the next neighbour
rebuild on, as in ESyS (measured: it has no pairs before).
"""
from __future__ import annotations

import abc
import os
import re
import sys
import time
from dataclasses import dataclass

import numpy as np

from engine.compat import StubMethod, UnsupportedEsysCall, stub, unsupported, unsupported_name
from engine.compat.fieldsavers import (
    FIELD_SAVER_PRMS,
    INTERACTION_SAVER_PRMS,
    TRIANGLE_SAVER_PRMS,
    TRIGGERED_SAVER_PRMS,
    MaxTriggerPrms,
    ParticleScalarFieldSaverPrms,
    ParticleVectorFieldSaverPrms,
    TaggedParticleScalarFieldSaverPrms,
    TaggedParticleVectorFieldSaverPrms,
    TriangleScalarFieldSaverPrms,
    TriangleVectorFieldSaverPrms,
    WallVectorFieldSaverPrms,
)
from engine.compat.idpairs import (  # noqa: F401 -- esys.lsm names
    BondInteractionGroup,
    InteractionGroup,
    ParticleIdPair,
    ParticleIdPairSet,
    ParticleIdPairVector,
)
from engine.compat.names import in_section
from engine.compat.snapshot import CheckPointPrms, TextSnapshotter
from engine.compat.vec import Vec3
from engine.domain import Domain
from engine.laws import LAWS, prms_classes
from engine.mesh import TriMesh, add_mesh, add_mesh2d, read_mesh2d, read_msh
from engine.pairs import PairGroup
from engine.particles import PARTICLE_TYPES
from engine.simulation import Simulation

#: what ESyS-Particle 2.3.5 as Debian builds it returns from getLsmVersion (its configure
#: script says 2.3.4; measured)
ESYS_VERSION = "2.3.4"
#: the particle types ESyS knows (checkParticleType); dembatch implements the first two
ESYS_PARTICLE_TYPES = ("NRotSphere", "RotSphere", "RotSphereVi", "RotThermalSphere")


# ---------------------------------------------------------------------------- helpers
def _vec(v, what: str) -> np.ndarray:
    try:
        a = np.array([float(c) for c in v], dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a Vec3, got {v!r}") from None
    if a.shape != (3,):
        raise ValueError(f"{what} must have 3 components, got {v!r}")
    return a


def _int(v, what: str) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"{what} must be an integer, got {v!r}")
    return int(v)


def _float(v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number, got {v!r}")
    return float(v)


def _assign_vec3(target, values, what: str) -> None:
    """Write ``values`` into the Vec3 ``target`` in place (ESyS's getInitMinMaxPt fills the
    Vec3 placeholders it is given)."""
    if not isinstance(target, Vec3):
        raise ValueError(f"{what} must be a Vec3 placeholder, got {target!r}")
    object.__setattr__(target, "_v", tuple(float(c) for c in values))


class _QuaternionValue:
    """What RotSphere.getOrientation returns while esys.lsm.util has no Quaternion of its own:
    the four components (w, x, y, z) with ESyS Quaternion's toList, toTuple, indexing and
    printing."""

    __slots__ = ("_q",)

    def __init__(self, q0=1.0, q1=0.0, q2=0.0, q3=0.0):
        self._q = (float(q0), float(q1), float(q2), float(q3))

    def toList(self):
        return list(self._q)

    def toTuple(self):
        return tuple(self._q)

    def __getitem__(self, i):
        return self._q[i]

    def __iter__(self):
        return iter(self._q)

    def __len__(self):
        return 4

    def __eq__(self, other):
        return tuple(self) == tuple(other) if hasattr(other, "__iter__") else NotImplemented

    def __str__(self):
        return " ".join("%g" % c for c in self._q)

    def __repr__(self):
        return "Quaternion(%r, %r, %r, %r)" % self._q


def _quaternion(w, x, y, z):
    """A Quaternion value: esys.lsm.util's when it has one, else ``_QuaternionValue``."""
    from engine.compat import util
    cls = getattr(util, "Quaternion", None)
    return cls(w, x, y, z) if isinstance(cls, type) else _QuaternionValue(w, x, y, z)


def _quat_in(q, what: str) -> tuple:
    try:
        vals = tuple(float(c) for c in (q.toTuple() if hasattr(q, "toTuple") else q))
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a Quaternion, got {q!r}") from None
    if len(vals) != 4:
        raise ValueError(f"{what} must have 4 components (w, x, y, z), got {q!r}")
    return vals


_notes_given: set = set()


def _note(msg: str) -> None:
    """A one-line note on stderr (once per message, from rank 0) for a call that changes
    nothing, where ESyS would change nothing either, without saying so."""
    where = ""
    script = os.environ.get("DEMBATCH_ESYS_SCRIPT")
    if script:
        f = sys._getframe(1)
        while f is not None:
            if os.path.abspath(f.f_code.co_filename) == script:
                where = f"{os.path.basename(script)}:{f.f_lineno}: "
                break
            f = f.f_back
    line = f"note: {where}{msg}"
    if line in _notes_given:
        return
    _notes_given.add(line)
    from engine.parallel.comm import world_rank
    if world_rank() == 0:
        print(line, file=sys.stderr)


# ---------------------------------------------------------------------------- particles
class _Sphere:
    """A packer's sphere (the base of SimpleSphere): id, position, radius, mass (r^3 when not
    given), tag, velocity."""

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

    def getId(self):
        return self._id

    def getTag(self):
        return self._tag

    def setTag(self, tag):
        self._tag = int(tag)

    def getPosn(self):
        return Vec3(self._pos)          # a copy, as ESyS's getters return (Vec3 is mutable)

    def setPosn(self, posn):
        self._pos = Vec3(posn)

    def getInitialPosn(self):
        return Vec3(self._init)

    def getRadius(self):
        return self._rad

    getRad = getRadius

    def getMass(self):
        return self._mass

    def setMass(self, m):
        self._mass = float(m)

    def getVelocity(self):
        return Vec3(self._vel)

    getLinearVelocity = getVelocity

    def setLinearVelocity(self, v):
        self._vel = Vec3(v)

    setVelocity = setLinearVelocity

    def translateBy(self, v):
        self._pos = self._pos + Vec3(v)

    def __repr__(self):
        return f"{type(self).__name__}(id={self._id}, posn={self._pos}, radius={self._rad})"


class SimpleSphere(_Sphere):
    """A packer's sphere (mass r^3 and tag 0, as ESyS's SimpleSphere conversion gives)."""

    def __init__(self, id=0, posn=Vec3(), radius=1.0, mass=None, tag=0):
        super().__init__(id, posn, radius, mass, tag)


class _Particle:
    """What NRotSphere and RotSphere share: the particle's copy of the state. A particle made
    in Python is only a description (createParticle copies it into the model); those that
    getParticleList returns are copies of the model's, so setting their values changes only
    the copy — as in ESyS.

    ESyS's constructors: ``(id, posn, radius, mass)``, a copy ``(particle)`` or ``()`` (id -1,
    tag -1, radius 0, mass 0). dembatch also accepts ``(id, posn, radius)`` with mass r^3.
    The tag of a new particle is -1; createParticle checks id >= 0, radius > 0, mass > 0."""

    _rotational = False

    def __init__(self, id=None, posn=None, radius=None, mass=None):
        cls = type(self)
        if isinstance(id, _Particle) and posn is None and radius is None and mass is None:
            if type(id) is not cls:
                raise ValueError(f"{cls.__name__}({type(id).__name__}): ESyS copies only a "
                                 f"particle of the same type")
            self.__dict__.update(id.__dict__)
            return
        if id is None and posn is None and radius is None and mass is None:
            self._set(-1, -1, (0.0, 0.0, 0.0), 0.0, 0.0)
            return
        missing = [n for n, v in (("id", id), ("posn", posn), ("radius", radius)) if v is None]
        if missing:
            raise ValueError(f"{cls.__name__}(id, posn, radius, mass): missing "
                             f"{', '.join(missing)}")
        pos = tuple(_vec(posn, f"{cls.__name__} posn"))
        rad = _float(radius, f"{cls.__name__} radius")
        self._set(_int(id, f"{cls.__name__} id"), -1, pos, rad,
                  rad ** 3 if mass is None else _float(mass, f"{cls.__name__} mass"))

    def _set(self, pid, tag, pos, rad, mass, vel=(0.0, 0.0, 0.0), pos0=None,
             force=(0.0, 0.0, 0.0)):
        self._id = pid
        self._tag = tag
        self._pos = tuple(pos)
        self._init = tuple(pos) if pos0 is None else tuple(pos0)
        self._rad = rad
        self._mass = mass
        self._vel = tuple(vel)
        self._force = tuple(force)

    # -- ESyS accessors: returned vectors are new Vec3 copies
    def getId(self):
        return self._id

    def getTag(self):
        return self._tag

    def setTag(self, tag):
        self._tag = _int(tag, "setTag: tag")

    def getPosn(self):
        return Vec3(*self._pos)

    getPosition = getPosn
    getCenter = getPosn
    getCentre = getPosn

    def setPosn(self, posn):
        self._pos = tuple(_vec(posn, "setPosn: posn"))

    setPosition = setPosn

    def getInitialPosn(self):
        return Vec3(*self._init)

    getInitialPosition = getInitialPosn

    def getRadius(self):
        return self._rad

    getRad = getRadius

    def getMass(self):
        return self._mass

    def getVelocity(self):
        return Vec3(*self._vel)

    getLinearVelocity = getVelocity

    def setLinearVelocity(self, v):
        self._vel = tuple(_vec(v, "setLinearVelocity: velocity"))

    def getLinearAcceleration(self):
        """The net force of the last force pass divided by the mass (zero for a particle
        made in Python)."""
        m = self._mass
        return Vec3(*(f / m for f in self._force)) if m else Vec3()

    getAcceleration = getLinearAcceleration

    def setLinearAcceleration(self, a):
        """Sets the copy's force to mass * a."""
        self._force = tuple(c * self._mass for c in _vec(a, "setLinearAcceleration"))

    def __repr__(self):
        return (f"<{type(self).__name__} id={self._id} tag={self._tag} posn={Vec3(*self._pos)} "
                f"radius={self._rad}>")


class NRotSphere(_Particle):
    """ESyS NRotSphere(id, posn, radius, mass): a sphere with 3 translational degrees of
    freedom. ESyS 2.3.5 (Debian's binary) crashes with a segmentation fault in getForce,
    getLinearForce, getAcceleration, getLinearAcceleration and in their four setters; dembatch
    gives them their evident meaning (the net force of the last force pass; acceleration =
    force / mass), which RotSphere's getLinearAcceleration has in ESyS too."""

    def getForce(self):
        """The net force on the particle in the last force pass (zero for a new one)."""
        return Vec3(*self._force)

    getLinearForce = getForce

    def setForce(self, force):
        self._force = tuple(_vec(force, "setForce: force"))

    setLinearForce = setForce

    def setVelocity(self, v):
        self._vel = tuple(_vec(v, "setVelocity: velocity"))

    def setAcceleration(self, a):
        self.setLinearAcceleration(a)


class RotSphere(_Particle):
    """ESyS RotSphere(id, posn, radius, mass): a sphere that also rotates (orientation,
    angular velocity; moment of inertia 0.4 m r^2)."""

    _rotational = True

    def _set(self, pid, tag, pos, rad, mass, vel=(0.0, 0.0, 0.0), pos0=None,
             force=(0.0, 0.0, 0.0), angvel=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0),
             torque=(0.0, 0.0, 0.0), inertia=None):
        super()._set(pid, tag, pos, rad, mass, vel, pos0, force)
        self._angvel = tuple(angvel)
        self._quat = tuple(quat)
        self._torque = tuple(torque)
        self._inertia = 0.4 * mass * rad * rad if inertia is None else inertia

    def getAngularVelocity(self):
        return Vec3(*self._angvel)

    def setAngularVelocity(self, w):
        self._angvel = tuple(_vec(w, "setAngularVelocity: angular velocity"))

    def getAngularAcceleration(self):
        """The net torque of the last force pass divided by the moment of inertia."""
        inertia = self._inertia
        return Vec3(*(t / inertia for t in self._torque)) if inertia else Vec3()

    def setAngularAcceleration(self, a):
        """Sets the copy's torque to inertia * a."""
        self._torque = tuple(c * self._inertia for c in _vec(a, "setAngularAcceleration"))

    def getOrientation(self):
        return _quaternion(*self._quat)

    def setOrientation(self, quat):
        """Sets the orientation as given (ESyS does not normalise it)."""
        self._quat = _quat_in(quat, "setOrientation: orientation")


class ParticleTypeError(RuntimeError, ValueError):
    """A particle of a type the model cannot convert (ESyS raises RuntimeError)."""


class RotThermalSphere(RotSphere):
    """ESyS RotThermalSphere(id, posn, radius, mass) ("EXPERIMENTAL" there): a rotational
    sphere with a temperature, an equilibrium temperature and radius, a heat capacity (Cp)
    and expansion coefficients; moment of inertia 0.5 m r^2, integrated as engine/thermal.py
    says. ESyS 2.3.5 never changes the temperatures during a run (engine/thermal.py)."""

    def _set(self, pid, tag, pos, rad, mass, vel=(0.0, 0.0, 0.0), pos0=None,
             force=(0.0, 0.0, 0.0), angvel=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0),
             torque=(0.0, 0.0, 0.0), inertia=None, temperature=0.0, temperature_ini=0.0,
             heat_capacity=0.0, rad_ini=None, expansion=(0.0, 0.0, 0.0)):
        super()._set(pid, tag, pos, rad, mass, vel, pos0, force, angvel, quat, torque,
                     0.5 * mass * rad * rad if inertia is None else inertia)
        self._temperature = temperature
        self._temperature_ini = temperature_ini
        self._cp = heat_capacity
        self._rad_ini = rad if rad_ini is None else rad_ini
        self._expansion = tuple(expansion)

    def thermal_state(self) -> dict:
        """The particle's thermal fields as engine/particles.py names them."""
        return {"temperature": self._temperature, "temperature_ini": self._temperature_ini,
                "heat_capacity": self._cp, "rad_ini": self._rad_ini,
                "expansion": self._expansion}

    def getTemperature(self):
        return self._temperature

    def setTemperature(self, t):
        """Sets the temperature and the equilibrium temperature (as ESyS does)."""
        self._temperature = self._temperature_ini = _float(t, "setTemperature: temperature")

    def getEquilibTemperature(self):
        return self._temperature_ini

    def setEquilibTemperature(self, t):
        self._temperature_ini = _float(t, "setEquilibTemperature: temperature")

    def getEquilibRadius(self):
        return self._rad_ini

    def setEquilibRadius(self, r):
        self._rad_ini = _float(r, "setEquilibRadius: radius")

    def getCp(self):
        return self._cp

    def setCp(self, cp):
        self._cp = _float(cp, "setCp: Cp")

    def _coeff(self, k):
        return self._expansion[k]

    def _set_coeff(self, k, v, who):
        e = list(self._expansion)
        e[k] = _float(v, f"{who}: coefficient")
        self._expansion = tuple(e)

    def getExpansionCoeff0(self):
        return self._coeff(0)

    def getExpansionCoeff1(self):
        return self._coeff(1)

    def getExpansionCoeff2(self):
        return self._coeff(2)

    def setExpansionCoeff0(self, v):
        self._set_coeff(0, v, "setExpansionCoeff0")

    def setExpansionCoeff1(self, v):
        self._set_coeff(1, v, "setExpansionCoeff1")

    def setExpansionCoeff2(self, v):
        self._set_coeff(2, v, "setExpansionCoeff2")


def _particle_copy(cls, p: dict, k: int):
    """The particle ``k`` of the gathered arrays ``p`` as an ESyS particle object."""
    obj = cls.__new__(cls)
    args = (int(p["id"][k]), int(p["tag"][k]), tuple(p["pos"][k].tolist()), float(p["rad"][k]),
            float(p["mass"][k]), tuple(p["vel"][k].tolist()), tuple(p["pos0"][k].tolist()),
            tuple(p["force"][k].tolist()))
    if cls is RotThermalSphere:
        obj._set(*args, angvel=tuple(p["angvel"][k].tolist()), quat=tuple(p["quat"][k].tolist()),
                 torque=tuple(p["torque"][k].tolist()), inertia=float(p["inertia"][k]),
                 temperature=float(p["temperature"][k]),
                 temperature_ini=float(p["temperature_ini"][k]),
                 heat_capacity=float(p["heat_capacity"][k]), rad_ini=float(p["rad_ini"][k]),
                 expansion=tuple(p["expansion"][k].tolist()))
    elif cls is RotSphere:
        obj._set(*args, angvel=tuple(p["angvel"][k].tolist()), quat=tuple(p["quat"][k].tolist()),
                 torque=tuple(p["torque"][k].tolist()), inertia=float(p["inertia"][k]))
    else:
        obj._set(*args)
    return obj


def _particle_state(q) -> tuple:
    """(id, pos, rad, mass, tag, vel, angvel, quat, pos0) of anything createParticle takes:
    NRotSphere, RotSphere, SimpleSphere, or an object with their getters."""
    if isinstance(q, _Particle):
        rot = isinstance(q, RotSphere)
        return (q._id, q._pos, q._rad, q._mass, q._tag, q._vel,
                q._angvel if rot else (0.0, 0.0, 0.0), q._quat if rot else (1.0, 0.0, 0.0, 0.0),
                q._init)
    if isinstance(q, _Sphere):
        return (q._id, tuple(q._pos), q._rad, q._mass, q._tag, tuple(q._vel), tuple(q._angvel),
                (1.0, 0.0, 0.0, 0.0), tuple(q._init))
    try:
        pid, pos, rad = q.getId(), tuple(q.getPosn()), q.getRadius()
    except AttributeError:
        raise ValueError(f"createParticle needs an NRotSphere, RotSphere or SimpleSphere, got "
                         f"{type(q).__name__}") from None
    mass = q.getMass() if hasattr(q, "getMass") else rad ** 3
    tag = q.getTag() if hasattr(q, "getTag") else 0
    vel = tuple(q.getVelocity()) if hasattr(q, "getVelocity") else (0.0, 0.0, 0.0)
    pos0 = tuple(q.getInitialPosn()) if hasattr(q, "getInitialPosn") else pos
    return pid, pos, rad, mass, tag, vel, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), pos0


# ---------------------------------------------------------------------------- parameters
class InteractionPrms(metaclass=abc.ABCMeta):  # noqa: B024 (an ABC for register())
    """ESyS's base class of the interaction parameter records (every registered law's record
    counts as one: ``isinstance(NRotElasticPrms(...), InteractionPrms)``)."""


class DampingPrms(InteractionPrms):
    """ESyS DampingPrms(type, name, viscosity, maxIterations=100), used with createDamping
    (ESyS's deprecated form) or createInteractionGroup: type "Damping" is LinDampingPrms,
    "RotDamping" RotDampingPrms, "LocalDamping" / "RotLocalDamping" a LocalDampingPrms /
    RotLocalDampingPrms of viscosity 0 (see record())."""

    KINDS = {"Damping": "LinDampingPrms", "RotDamping": "RotDampingPrms",
             "LocalDamping": "LocalDampingPrms", "RotLocalDamping": "RotLocalDampingPrms",
             "ABCDamping": "ABCDampingPrms"}

    def __init__(self, type, name, viscosity, maxIterations=100):
        if type not in self.KINDS:
            raise ValueError(f"DampingPrms: type must be one of {', '.join(self.KINDS)}, "
                             f"got {type!r}")
        self.type = type
        self.name = name
        self.viscosity = viscosity
        self.maxIterations = maxIterations

    def getName(self):
        return self.name

    def record(self):
        """The engine's parameter record for this damping. For "LocalDamping" and
        "RotLocalDamping", ESyS 2.3.5's master sends a DampingPrms's fields in the order of a
        viscous damping's and its workers read the viscosity where the first component of the
        reference velocity (0) is: the group damps nothing (checked against the binary). The
        record here has viscosity 0 likewise, with a note."""
        cls = LAWS.get(self.KINDS[self.type])
        if cls is None:
            raise unsupported_name(f"esys.lsm.{self.KINDS[self.type]}")
        if self.type == "ABCDamping":
            raise ValueError("DampingPrms(type='ABCDamping') has no plane nor c1 (ESyS's workers "
                             "would read them past its fields): use ABCDampingPrms(type, name, "
                             "viscosity, maxIterations, Vref, pos, normal, c1)")
        if self.type in ("LocalDamping", "RotLocalDamping"):
            _note(f"DampingPrms(type={self.type!r}): ESyS 2.3.5's workers read its viscosity "
                  f"as 0, so the group damps nothing there, nor here; use "
                  f"{self.KINDS[self.type]}(name, viscosity)")
            return cls.prms(name=self.name, viscosity=0.0)
        return cls.prms(name=self.name, viscosity=self.viscosity,
                        maxIterations=self.maxIterations)


class FieldSaverPrms(metaclass=abc.ABCMeta):  # noqa: B024 (an ABC for register())
    """ESyS FieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep, endTimeStep,
    timeStepIncr): the base of the field saver records (createFieldSaver needs one of the
    concrete ones)."""

    _fields = ("fieldName", "fileName", "fileFormat", "beginTimeStep", "endTimeStep",
               "timeStepIncr")

    def __init__(self, *args, **kwargs):
        names = type(self)._fields
        if len(args) > len(names):
            raise ValueError(f"{type(self).__name__} takes {len(names)} arguments "
                             f"({', '.join(names)}), got {len(args)}")
        values = dict(zip(names, args))
        for k, v in kwargs.items():
            if k not in names or k in values:
                raise ValueError(f"{type(self).__name__}: unexpected or repeated argument "
                                 f"{k!r} (arguments: {', '.join(names)})")
            values[k] = v
        missing = [n for n in names if n not in values]
        if missing:
            raise ValueError(f"{type(self).__name__}: missing {', '.join(missing)}")
        self.__dict__.update(values)


class ParticleFieldSaverPrms(FieldSaverPrms):
    """ESyS ParticleFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep, endTimeStep,
    timeStepIncr): base of the particle field savers."""


class InteractionFieldSaverPrms(FieldSaverPrms):
    """ESyS InteractionFieldSaverPrms(interactionName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr): base of the interaction field savers."""

    _fields = ("interactionName",) + FieldSaverPrms._fields


class WallFieldSaverPrms(FieldSaverPrms):
    """ESyS WallFieldSaverPrms(wallName, fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr): base of the wall field savers."""

    _fields = ("wallName",) + FieldSaverPrms._fields


for _cls in (ParticleScalarFieldSaverPrms, ParticleVectorFieldSaverPrms,
             TaggedParticleScalarFieldSaverPrms, TaggedParticleVectorFieldSaverPrms):
    ParticleFieldSaverPrms.register(_cls)
FieldSaverPrms.register(TriangleScalarFieldSaverPrms)
FieldSaverPrms.register(TriangleVectorFieldSaverPrms)
for _cls in INTERACTION_SAVER_PRMS:
    InteractionFieldSaverPrms.register(_cls)
WallFieldSaverPrms.register(WallVectorFieldSaverPrms)


def _register_prms() -> None:
    """Every registered law's record is an InteractionPrms (LinDamping and RotDamping also a
    DampingPrms, as in ESyS) and has ESyS's getName()."""
    for name, cls in prms_classes().items():
        if not issubclass(cls, InteractionPrms):
            InteractionPrms.register(cls)
        if name in ("LinDampingPrms", "RotDampingPrms") and not issubclass(cls, DampingPrms):
            DampingPrms.register(cls)
        if not hasattr(cls, "getName"):
            cls.getName = lambda self: self.name


_register_prms()


@dataclass(frozen=True)
class RestartCheckPointPrms(CheckPointPrms):
    """ESyS RestartCheckPointPrms(fileNamePrefix, beginTimeStep, endTimeStep, timeStepIncr,
    Precision=12). dembatch's restart checkpoints are exact HDF5 files, so Precision (the
    digits of ESyS's text checkpoints) changes nothing."""

    Precision: int = 12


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


class _RunnableCall:
    """A script's Runnable as the engine runs it: its run(), then the particles it created
    join the model (ESyS adds them and searches neighbours at once)."""

    def __init__(self, runnable, lsm):
        self.runnable = runnable
        self.lsm = lsm

    def run(self):
        self.runnable.run()
        self.lsm._flush_if_pending()

    def __repr__(self):
        return repr(self.runnable)


# ---------------------------------------------------------------------------- module functions
def checkMpiDimensions(numProcesses, mpiDimList):
    """ESyS checkMpiDimensions(numProcesses, mpiDimList): ValueError unless numProcesses > 0,
    mpiDimList has 3 entries >= 0 and numProcesses is a multiple of the product of the non-zero
    ones."""
    n = _int(numProcesses, "checkMpiDimensions: numProcesses")
    dims = [_int(d, "checkMpiDimensions: mpiDimList entry") for d in mpiDimList]
    if n <= 0:
        raise ValueError(f"Number of processes must be greater than 0, got numProcesses={n}")
    if len(dims) != 3:
        raise ValueError(f"mpiDimList must have 3 elements, got mpiDimList="
                         f"{','.join(map(str, dims))}")
    if any(d < 0 for d in dims):
        raise ValueError(f"MPI dimension list contains negative element, values must be >= 0, "
                         f"got MPI dimension list={','.join(map(str, dims))}")
    prod = int(np.prod([d for d in dims if d > 0])) if any(dims) else 1
    if n % prod:
        raise ValueError(f"Inconsistency beween numProcesses and MPI dimension list, "
                         f"numProcesses must be a multiple of the product of non-zero MPI "
                         f"dimension list elements, got (numProcesses % product)=({n} % {prod}) "
                         f"= {n % prod}")


def checkParticleType(particleType):
    """ESyS checkParticleType(particleType): ValueError for an unknown particle type."""
    if particleType not in ESYS_PARTICLE_TYPES:
        raise ValueError(f"Invalid particle type, needs to be one of 'NRotSphere', 'RotSphere', "
                         f"'RotSphereVi' or 'RotThermalSphere', got particleType="
                         f"'{particleType}'")


def _verbosity_note(level: int) -> None:
    if level > 0:
        _note(f"verbosity {level}: dembatch writes no ESyS debug log, so this shows nothing "
              f"more")


def setVerbosity(verbose):
    """ESyS setVerbosity(bool): ESyS's debug console on (level 7) or off. dembatch has no such
    log: off is what it does anyway, on says so on stderr."""
    _verbosity_note(7 if verbose else 0)


def setVerbosityLevel(verbose):
    """ESyS setVerbosityLevel(int 0-7); see setVerbosity."""
    _verbosity_note(_int(verbose, "setVerbosityLevel: verbose"))


# ---------------------------------------------------------------------------- timing
class _PhaseTimer:
    """ESyS setTimingFileName / setSlaveTimingFileName: one CSV line per time step with the
    seconds spent in each phase of dembatch's step (engine/simulation.py step_once), under a
    header line of the phase names, as ESyS writes its timers ('%f' values, ', ' between).
    The phases are dembatch's, not ESyS's: LoadingMechanism (pre-step runnables),
    NeighbourSearch, UpdateInteractions (bond breaks), ForceCalculation, Integration (with the
    halo exchange on ranks), SavingData, PostStepRunnables, RunOneStep (the whole step) and
    TotalRunTime (since the first timed step)."""

    PHASES = ("LoadingMechanism", "NeighbourSearch", "UpdateInteractions", "ForceCalculation",
              "Integration", "SavingData", "PostStepRunnables")

    def __init__(self):
        self.files = []           # open file objects
        self._t0 = None
        self._start = None
        self._last = None
        self._row = {}

    def add(self, path: str) -> None:
        fh = open(path, "w")
        fh.write(",".join(sorted(self.PHASES + ("RunOneStep", "TotalRunTime"))) + "\n")
        self.files.append(fh)

    def begin(self) -> None:
        now = time.perf_counter()
        if self._t0 is None:
            self._t0 = now
        self._start = self._last = now
        self._row = {}

    def mark(self, phase: str) -> None:
        now = time.perf_counter()
        self._row[phase] = self._row.get(phase, 0.0) + now - self._last
        self._last = now

    def end(self, sim) -> None:
        now = time.perf_counter()
        row = dict(self._row, RunOneStep=now - self._start, TotalRunTime=now - self._t0)
        line = ", ".join("%f" % row.get(k, 0.0) for k in sorted(row)) + "\n"
        for fh in self.files:
            fh.write(line)

    def close(self) -> None:
        for fh in self.files:
            if not fh.closed:
                fh.close()


# ---------------------------------------------------------------------------- LsmMpi
class LsmMpi:
    """ESyS LsmMpi(numWorkerProcesses, mpiDimList) on the dembatch engine.

    Under ``mpiexec -n N dembatch esys script.py`` the model is split over the N ranks before
    the first time step (whatever numWorkerProcesses says; a non-zero mpiDimList must fit N).
    dembatch extension: ``simulation``, the engine's Simulation."""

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
        self._timer = None
        self._console = {"filename": None, "buffered": 0}

    # ----------------------------------------------------------- configuration
    def initNeighbourSearch(self, particleType, gridSpacing, verletDist):
        """ESyS initNeighbourSearch(particleType, gridSpacing, verletDist)."""
        checkParticleType(particleType)
        if particleType not in PARTICLE_TYPES:
            raise unsupported_name(f"esys.lsm.{particleType}")
        if self._sim is not None:
            raise ValueError("initNeighbourSearch must be called before particles are created")
        for name, v in (("gridSpacing", gridSpacing), ("verletDist", verletDist)):
            if not isinstance(v, (int, float)) or not v > 0:
                raise ValueError(f"initNeighbourSearch: {name} must be > 0, got {v!r}")
        self._particle_type = particleType
        self._grid = float(gridSpacing)
        self._verlet = float(verletDist)

    def initNeighborSearch(self, particleType, gridSpacing, verletDist):
        """ESyS's alias of initNeighbourSearch."""
        self.initNeighbourSearch(particleType, gridSpacing, verletDist)

    def initVerletModel(self, particleType, gridSpacing, verletDist):
        """ESyS's older name of initNeighbourSearch."""
        self.initNeighbourSearch(particleType, gridSpacing, verletDist)

    def getParticleType(self):
        return self._particle_type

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

    def getNumWorkerProcesses(self):
        """The numWorkerProcesses the script gave LsmMpi (as ESyS returns it); the ranks
        dembatch runs on are those of mpiexec."""
        return self.numWorkerProcesses

    def getLsmVersion(self):
        """The version string ESyS-Particle 2.3.5 as Debian ships it returns: "2.3.4"."""
        return ESYS_VERSION

    def force2dComputations(self, do2d=True):
        if self._sim is not None and (self._sim.pair_groups or self._sim.wall_groups
                                      or self._sim.body_groups or self._sim.damping_groups):
            raise ValueError("force2dComputations must be called before createInteractionGroup")
        self._two_d = bool(do2d)
        if self._domain is not None:
            self._set_domain(self._domain.lo, self._domain.hi, self._domain.periodic_x)

    def setSpatialDomain(self, bBox=None, circDimList=None, *, minPt=None, maxPt=None):
        """ESyS setSpatialDomain(bBox), (bBox, circDimList) or (minPt, maxPt)."""
        if minPt is not None or maxPt is not None or (bBox is not None and not hasattr(
                bBox, "getMinPt")):
            if minPt is None:
                minPt, maxPt = bBox, circDimList if maxPt is None else maxPt
            if maxPt is None:
                raise ValueError("setSpatialDomain(minPt, maxPt) needs both corners")
            lo, hi, circ = _vec(minPt, "setSpatialDomain minPt"), _vec(
                maxPt, "setSpatialDomain maxPt"), [False, False, False]
        else:
            if bBox is None:
                raise ValueError("setSpatialDomain needs a BoundingBox (or minPt, maxPt)")
            circ = [False, False, False] if circDimList is None else [bool(c) for c in
                                                                        circDimList]
            if len(circ) != 3:
                raise ValueError(f"setSpatialDomain: circDimList must have 3 entries, "
                                 f"got {circDimList!r}")
            lo, hi = bBox.getMinPt(), bBox.getMaxPt()
        if circ[1] or circ[2]:
            raise unsupported("setSpatialDomain with periodic y or z",
                              "only circDimList=[True, False, False] is periodic in dembatch")
        self._set_domain(tuple(lo), tuple(hi), circ[0])

    def _set_domain(self, lo, hi, periodic_x):
        self._domain = Domain(lo, hi, periodic_x=periodic_x, two_d=self._two_d)
        if self._sim is not None:
            if self._sim.particles.n or self._pending:
                raise ValueError("setSpatialDomain must be called before particles are created")
            self._sim = None

    # timing, verbosity, console
    def _timing(self) -> _PhaseTimer:
        if self._timer is None:
            self._timer = _PhaseTimer()
        if self._sim is not None:
            self._sim.timer = self._timer
        return self._timer

    def setTimingFileName(self, fileName):
        """ESyS setTimingFileName(fileName): per-step timings go to fileName (written by rank
        0); see _PhaseTimer for the columns."""
        from engine.parallel.comm import world_rank
        timer = self._timing()
        if world_rank() == 0:
            timer.add(str(fileName))

    def setSlaveTimingFileName(self, fileName):
        """ESyS setSlaveTimingFileName(fileName): every rank r writes its own per-step timings
        to <fileName><r>.csv (ESyS: one file per process, the master's as 0)."""
        from engine.parallel.comm import world_rank
        self._timing().add(f"{fileName}{world_rank()}.csv")

    def setVerbosity(self, verbose):
        """ESyS setVerbosity(verbose): see esys.lsm.setVerbosity."""
        setVerbosity(verbose)

    def setVerbosityLevel(self, verbose):
        """ESyS setVerbosityLevel(verbose): see esys.lsm.setVerbosity."""
        setVerbosityLevel(verbose)

    def setConsoleFilename(self, filename):
        """ESyS setConsoleFilename(filename): where ESyS's debug console would write
        (<filename>.<rank>). At verbosity 0 ESyS writes no such file, and dembatch, which has
        no debug console, writes none at any verbosity (setVerbosity says so)."""
        if not isinstance(filename, str) or not filename:
            raise ValueError(f"setConsoleFilename: filename must be a non-empty string, "
                             f"got {filename!r}")
        self._console["filename"] = filename

    def setConsoleBuffered(self, bsize):
        """ESyS setConsoleBuffered(bsize): the debug console's buffer size (nothing to buffer
        here)."""
        bsize = _int(bsize, "setConsoleBuffered: bsize")
        if bsize < 0:
            raise ValueError(f"setConsoleBuffered: bsize must be >= 0, got {bsize}")
        self._console["buffered"] = bsize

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
            # ESyS takes particles, walls and groups before setTimeStepSize: the engine gets a
            # stand-in step until then (nothing before the run uses it; _stepping checks)
            self._sim = Simulation(self._domain, self._grid, self._verlet,
                                   1.0 if self._dt is None else self._dt, self._particle_type)
            self._sim.timer = self._timer

    def _stepping(self) -> Simulation:
        """The engine, split over the ranks before the first step when the script was
        launched with ``mpiexec -n N`` (N ranks, whatever numWorkerProcesses says;
        mpiDimList, if given, must fit N)."""
        sim = self._engine()
        if self._dt is None:
            raise ValueError("setTimeStepSize must be called before the first time step")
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

    _FIELDS = ("id", "pos", "rad", "mass", "tag", "vel", "pos0", "force")
    _ROT_FIELDS = ("angvel", "quat", "torque", "inertia")
    _THERMAL_FIELDS = ("temperature", "temperature_ini", "heat_capacity", "rad_ini",
                       "expansion")

    def _particles(self, fields=None):
        """(particle arrays in id order, inner mask) of the whole simulation, on every rank."""
        sim = self._engine()
        if fields is None:
            fields = self._FIELDS + (self._ROT_FIELDS if sim.rotational else ())
            if sim.particle_type == "RotThermalSphere":
                fields += self._THERMAL_FIELDS
        return sim.gather_particles(fields)

    def _flush_if_pending(self) -> None:
        if self._pending:
            self._flush()

    def _flush(self):
        """Add the particles created since the last call (ESyS: at once, with a neighbour
        search when the run has started)."""
        ps = self._pending
        self._pending = []
        states = [_particle_state(q) for q in ps]
        ids, pos, rad, mass, tags, vel, angvel, quat, pos0 = (list(c) for c in zip(*states))
        for pid, r, m in zip(ids, rad, mass):
            if isinstance(pid, bool) or not isinstance(pid, (int, np.integer)) or pid < 0:
                raise ValueError(f"createParticle: particle id must be an integer >= 0, "
                                 f"got {pid!r}")
            if not r > 0:
                raise ValueError(f"createParticle: particle {pid}: radius must be > 0, got {r!r}")
            if not m > 0:
                raise ValueError(f"createParticle: particle {pid}: mass must be > 0, got {m!r}")
        sim = self._sim
        rot = sim.rotational
        thermal = None
        if sim.particle_type == "RotThermalSphere":
            # ESyS's thermal fields of a particle made as another type: T = Cp = 0,
            # equilibrium radius = radius
            states = [q.thermal_state() if isinstance(q, RotThermalSphere) else
                      {"rad_ini": r} for q, r in zip(ps, rad)]
            thermal = {f: np.array([st.get(f, (0.0, 0.0, 0.0) if f == "expansion" else 0.0)
                                    for st in states], np.float64)
                       for f in self._THERMAL_FIELDS}
        sim.add_particles(pos=np.array(pos, np.float64), rad=np.array(rad, np.float64),
                          mass=np.array(mass, np.float64), ids=np.array(ids, np.int64),
                          tags=np.array(tags, np.int64), vel=np.array(vel, np.float64),
                          angvel=np.array(angvel, np.float64) if rot else None,
                          quat=np.array(quat, np.float64) if rot else None,
                          pos0=np.array(pos0, np.float64), thermal=thermal)
        sim.refresh()

    @property
    def simulation(self) -> Simulation:
        """The engine simulation behind this LsmMpi (dembatch extension)."""
        return self._engine()

    # ----------------------------------------------------------- particles
    def createParticle(self, particle):
        """ESyS createParticle(particle): an NRotSphere, RotSphere or SimpleSphere (in an
        NRotSphere model a RotSphere loses its rotation; in a RotSphere model an NRotSphere
        starts without rotation, as ESyS converts them). During a run the particle takes part
        from the next force pass on (module docstring). A RotThermalSphere model takes
        RotThermalSphere, NRotSphere and SimpleSphere, and the other models no
        RotThermalSphere: ESyS cannot convert them (RuntimeError "Could not extract C++ type";
        measured for a RotSphere into a RotThermalSphere model, tests/data/esys_api/cases/
        thermal_particle) — a ParticleTypeError here (a RuntimeError and a ValueError)."""
        if not isinstance(particle, (_Particle, _Sphere)) and not hasattr(particle, "getPosn"):
            raise ValueError(f"createParticle needs an NRotSphere, RotSphere or SimpleSphere, "
                             f"got {type(particle).__name__}")
        self._ensure_sim()
        thermal_model = self._particle_type == "RotThermalSphere"
        if isinstance(particle, RotSphere) and thermal_model != isinstance(particle,
                                                                          RotThermalSphere):
            raise ParticleTypeError(f"createParticle: a {self._particle_type} model cannot take a "
                                    f"{type(particle).__name__} (ESyS: Could not extract C++ "
                                    f"type from python object)")
        self._pending.append(particle)

    def createParticles(self, iterable):
        """ESyS createParticles(iterable) of particles (see createParticle)."""
        for p in iterable:
            self.createParticle(p)

    def getNumParticles(self):
        sim = self._engine()
        return int(sim.reduce_sum(int(sim.inner_mask()[:sim.n_owned].sum())))

    def getParticleList(self, idList=None):
        """Copies of the particles inside the domain with the ids of ``idList`` (every one when
        it is empty or not given; unknown ids are left out), in id order (ESyS: grid-cell
        order); on several ranks, every rank gets the whole list."""
        sim = self._engine()
        p, inner = self._particles()
        sel = np.flatnonzero(inner)
        if idList is not None and len(idList):
            sel = sel[np.isin(p["id"][sel], np.asarray(list(idList), np.int64))]
        sel = sel[np.argsort(p["id"][sel], kind="stable")]
        cls = (RotThermalSphere if sim.particle_type == "RotThermalSphere" else
               RotSphere if sim.rotational else NRotSphere)
        return [_particle_copy(cls, p, int(k)) for k in sel]

    def visitParticlesWithId(self, idList, particleVisitor):
        """ESyS visitParticlesWithId(idList, particleVisitor): particleVisitor.visitNRotSphere(p)
        (visitRotSphere(p) in a RotSphere model) for a copy of each particle with an id in
        idList (all of them when it is empty), in id order."""
        sim = self._engine()
        method = ("visitRotThermalSphere" if sim.particle_type == "RotThermalSphere" else
                  "visitRotSphere" if sim.rotational else "visitNRotSphere")
        for q in self.getParticleList(list(idList)):
            getattr(particleVisitor, method)(q)

    def getParticlePosn(self, id):
        p, _ = self._particles(("id", "pos"))
        k = np.flatnonzero(p["id"] == id)
        if not k.size:
            raise ValueError(f"getParticlePosn: no particle with id {id}")
        return Vec3(*p["pos"][k[0]])

    def findClosestParticle(self, pt):
        """ESyS findClosestParticle(pt): the id of the particle whose centre is nearest to pt
        (-1 when there is none); of equally near ones, the smallest id."""
        x = _vec(pt, "findClosestParticle pt")
        p, inner = self._particles(("id", "pos"))
        sel = np.flatnonzero(inner)
        if not sel.size:
            return -1
        d2 = ((p["pos"][sel] - x) ** 2).sum(axis=1)
        return int(p["id"][sel[int(np.argmin(d2))]])

    def tagParticleNearestTo(self, tag, mask, Position):
        """ESyS tagParticleNearestTo(tag, mask, Position): the particle nearest Position among
        those that ESyS's neighbour table holds in the grid cell (of gridSpacing) containing
        Position — binned where they were at the last neighbour search, or where they were
        created since — gets the tag (old & ~mask) | (tag & mask). When that cell holds no
        particle nothing changes (as in ESyS; dembatch says so on stderr)."""
        tag = _int(tag, "tagParticleNearestTo: tag")
        mask = _int(mask, "tagParticleNearestTo: mask")
        x = _vec(Position, "tagParticleNearestTo Position")
        sim = self._engine()
        p, _ = sim.gather_particles(("id", "pos", "pos_rebuild", "tag"))
        gs = sim.neighbours.grid_spacing
        lo = sim.inner_bounds()[0]
        axes = [0, 1] if sim.domain.two_d else [0, 1, 2]
        cell = np.floor((x[axes] - lo[axes]) / gs)
        same = np.all(np.floor((p["pos_rebuild"][:, axes] - lo[axes]) / gs) == cell, axis=1)
        sel = np.flatnonzero(same)
        if not sel.size:
            _note(f"tagParticleNearestTo({tag}, {mask}, {Vec3(*x)}): no particle in the grid "
                  f"cell of that position, so no tag changed (ESyS does nothing either)")
            return
        d2 = ((p["pos"][sel] - x) ** 2).sum(axis=1)
        k = sel[int(np.argmin(d2))]
        new = (int(p["tag"][k]) & ~mask) | (tag & mask)
        parts = sim.particles
        parts.tag[parts.id == p["id"][k]] = new

    def _slots_of_id(self, pid, who: str):
        """Slots (owned and ghost copies) of particle ``pid``; an unknown id is noted."""
        sim = self._engine()
        pid = _int(pid, f"{who}: id")
        slots = np.flatnonzero(sim.particles.id == pid)
        if not sim.reduce_sum(int(slots[slots < sim.n_owned].shape[0])):
            _note(f"{who}: no particle has id {pid}, so nothing changed (ESyS ignores it "
                  f"too)")
        return slots

    def setParticleVelocity(self, id, Velocity):
        v = _vec(Velocity, "setParticleVelocity Velocity")
        self._sim_particles_set("vel", self._slots_of_id(id, "setParticleVelocity"), v)

    def setParticleAngularVelocity(self, id, angularVelocity):
        w = _vec(angularVelocity, "setParticleAngularVelocity angularVelocity")
        if not self._engine().rotational:
            raise ValueError("setParticleAngularVelocity needs particleType='RotSphere' (or "
                             "'RotThermalSphere')")
        self._sim_particles_set("angvel", self._slots_of_id(id, "setParticleAngularVelocity"), w)

    def setTaggedParticleVelocity(self, tag, Velocity):
        """Every particle whose tag equals ``tag`` gets the velocity."""
        v = _vec(Velocity, "setTaggedParticleVelocity Velocity")
        p = self._engine().particles
        p.vel[p.tag == _int(tag, "setTaggedParticleVelocity: tag")] = v

    def moveTaggedParticlesBy(self, tag, displacement):
        """Every particle whose tag equals ``tag`` moves by the displacement (its initial
        position stays)."""
        d = _vec(displacement, "moveTaggedParticlesBy displacement")
        p = self._engine().particles
        p.pos[p.tag == _int(tag, "moveTaggedParticlesBy: tag")] += d

    def moveParticleTo(self, id, posn):
        """The particle's position becomes posn (its initial position stays)."""
        x = _vec(posn, "moveParticleTo posn")
        self._sim_particles_set("pos", self._slots_of_id(id, "moveParticleTo"), x)

    def _sim_particles_set(self, field, slots, value) -> None:
        getattr(self._sim.particles, field)[slots] = value

    def setParticleDensity(self, tag, mask, Density):
        self._engine().set_density(int(tag), int(mask), float(Density))

    def setParticleNonDynamic(self, tag):
        self._engine().set_motion(int(tag), translate=False, rotate=False)

    def setParticleNonTranslational(self, tag):
        self._engine().set_motion(int(tag), translate=False)

    def setParticleNonRotational(self, tag):
        self._engine().set_motion(int(tag), rotate=False)

    def _fill_extent(self, lo, hi, a, b, who: str) -> None:
        _assign_vec3(a, lo, f"{who}: the first placeholder")
        _assign_vec3(b, hi, f"{who}: the second placeholder")

    def getInitMinMaxPt(self, initMinPt, initMaxPt):
        """ESyS getInitMinMaxPt(initMinPt, initMaxPt): fills the two Vec3 placeholders with the
        smallest and largest x - r, x + r of every particle created so far (NaN along a
        periodic axis, along z in 2D, and before any particle); returns None."""
        sim = self._engine()
        self._fill_extent(sim.init_min_pt, sim.init_max_pt, initMinPt, initMaxPt,
                          "getInitMinMaxPt")

    def getCurMinMaxPt(self, curMinPt, curMaxPt):
        """ESyS getCurMinMaxPt(curMinPt, curMaxPt): as getInitMinMaxPt, for the particles'
        current positions."""
        sim = self._engine()
        p, inner = self._particles(("id", "pos", "rad"))
        lo, hi = np.full(3, np.nan), np.full(3, np.nan)
        if inner.any():
            pos, rad = p["pos"][inner], p["rad"][inner]
            for k in sim.extent_axes():
                lo[k] = (pos[:, k] - rad).min()
                hi[k] = (pos[:, k] + rad).max()
        self._fill_extent(lo, hi, curMinPt, curMaxPt, "getCurMinMaxPt")

    # ----------------------------------------------------------- walls
    def createWall(self, name, posn, normal):
        """ESyS createWall(name, posn, normal); the normal is kept as given (ESyS does not
        normalise it: the wall laws then scale with its length)."""
        n = _vec(normal, f"createWall {name!r} normal")
        w = self._engine().add_wall(name, _vec(posn, f"createWall {name!r} posn"), n)
        w.normal = n

    def setWallNormal(self, wallName, norm):
        """ESyS setWallNormal(wallName, norm): the wall's normal becomes norm, as given."""
        n = _vec(norm, "setWallNormal norm")
        if not n.any():
            raise ValueError("setWallNormal: norm must not be the zero vector")
        self._engine().wall(wallName).normal = n

    def moveWallBy(self, wallName, d):
        self._engine().move_wall_by(wallName, _vec(d, "moveWallBy d"))

    def applyForceToWall(self, interactionName, force):
        self._engine().apply_force_to_wall(interactionName, _vec(force, "applyForceToWall force"))

    def setVelocityOfWall(self, name, velocity):
        """ESyS setVelocityOfWall(name, velocity): sets the velocity a viscous-drag wall group
        ``name`` uses (not its position). No wall law of ESyS 2.3.5's Python API nor of
        dembatch has viscous drag (ESyS 2.3.5 hangs in this call for the others), so this is
        an error naming the group."""
        v = _vec(velocity, "setVelocityOfWall velocity")
        g = self._engine().wall_group(name)
        if not hasattr(g, "set_wall_velocity"):
            raise ValueError(f"setVelocityOfWall: wall interaction group {name!r} "
                             f"({type(g.prms).__name__}) has no viscous drag, so a wall velocity "
                             f"would change nothing (ESyS 2.3.5 hangs here)")
        g.set_wall_velocity(v)

    def getWallPosition(self, name):
        return Vec3(*self._engine().wall(name).origin)

    def getWallForce(self, name):
        return Vec3(*self._engine().wall(name).force)

    # ----------------------------------------------------------- sphere bodies
    def createSphereBody(self, name, posn, radius):
        """ESyS createSphereBody(name, posn, radius): a fixed spherical body that
        NRotElasticSphereBodyPrms groups make particles bounce off; returns None."""
        self._engine().add_sphere_body(name, _vec(posn, f"createSphereBody {name!r} posn"),
                                       radius)

    def moveSphereBodyBy(self, sphereName, d):
        """ESyS moveSphereBodyBy(sphereName, d): moves the body's centre by d at once."""
        self._engine().sphere_body(sphereName).move_by(_vec(d, "moveSphereBodyBy d"))

    def getSphereBodyPosition(self, name):
        """ESyS getSphereBodyPosition(name): the body's centre (Vec3)."""
        return Vec3(*self._engine().sphere_body(name).centre)

    def getSphereBodyForce(self, name):
        """ESyS getSphereBodyForce(name): the total force the body exerted on the particles in
        the last force pass (Vec3; the walls' sign)."""
        return Vec3(*self._engine().sphere_body(name).force)

    # ----------------------------------------------------------- interactions
    def createInteractionGroup(self, prms):
        """ESyS createInteractionGroup(prms): returns None, as ESyS does."""
        if type(prms) is DampingPrms:
            prms = prms.record()
        rec = LAWS.get(type(prms).__name__)
        if rec is None or rec.prms is not type(prms):
            name = type(prms).__name__
            if f"esys.lsm.{name}" in in_section_lsm:
                raise unsupported_name(f"esys.lsm.{name}")
            raise unsupported(f"createInteractionGroup({name})")
        if getattr(prms, "rigid", False):
            _note(f"{type(prms).__name__}(rigid=True): ESyS 2.3.5 never passes rigid to its "
                  f"workers, so it has no effect there, nor here")
        if type(prms).__name__ == "VWFrictionPrms" and not prms.velocity_weakening:
            _note(f"VWFrictionPrms {prms.name!r}: ESyS 2.3.5 makes it a plain Friction group "
                  f"(alpha unused) whose shear force stays zero until setTimeStepSize is called "
                  f"after it; so does dembatch (velocity_weakening=True gives the law)")
        self._engine().add_interaction(prms)

    def createGravity(self, prms):
        """ESyS createGravity(GravityPrms(...)) (as createInteractionGroup)."""
        if type(prms).__name__ != "GravityPrms":
            raise ValueError(f"createGravity needs GravityPrms, got {type(prms).__name__}")
        self.createInteractionGroup(prms)

    def createBuoyancy(self, prms):
        """ESyS createBuoyancy(BuoyancyPrms(...)) (as createInteractionGroup)."""
        if type(prms).__name__ != "BuoyancyPrms":
            raise ValueError(f"createBuoyancy needs BuoyancyPrms, got {type(prms).__name__}")
        self.createInteractionGroup(prms)

    def createDamping(self, prms):
        """ESyS createDamping(prms), deprecated there: DampingPrms(type, ...) or
        LinDampingPrms / RotDampingPrms (as createInteractionGroup)."""
        if not isinstance(prms, DampingPrms):
            raise ValueError(f"createDamping needs DampingPrms, LinDampingPrms or "
                             f"RotDampingPrms, got {type(prms).__name__}")
        self.createInteractionGroup(prms)

    _TAGGED_PAIR = ("NRotElasticPrms", "RotElasticPrms", "NRotFrictionPrms", "FrictionPrms",
                    "RotFrictionPrms", "LinearDashpotPrms")
    _TAGS_IGNORED = ("NRotFrictionPrms", "RotElasticPrms")   # by ESyS 2.3.5 itself

    def createInteractionGroupTagged(self, prms, *args, **kwargs):
        """ESyS createInteractionGroupTagged(prms, tag1, mask1, tag2, mask2) for the pair laws
        NRotElastic, Friction, RotFriction and LinearDashpot: the group takes only the pairs
        whose tags fit (engine/pairs.py says how ESyS matches them); for NRotFriction and
        RotElastic ESyS 2.3.5 ignores the tags (its workers never read them) and so does
        dembatch, with a note;
        createInteractionGroupTagged(NRotElasticWallPrms, tag, mask): the wall acts only on
        particles with (tag & mask) == (their tag & mask). Returns None."""
        name = type(prms).__name__
        if name == "NRotElasticWallPrms":
            tag, mask = _bind("createInteractionGroupTagged(NRotElasticWallPrms, tag, mask)",
                              ("tag", "mask"), args, kwargs)
            sim = self._engine()
            g = sim.add_interaction(prms)
            g.set_tag_filter(_int(tag, "tag"), _int(mask, "mask"))
            g.on_rebuild(sim, None)
            return None
        if name not in self._TAGGED_PAIR:
            if f"esys.lsm.{name}" in in_section_lsm:
                raise unsupported_name(f"esys.lsm.{name}")
            raise ValueError(f"createInteractionGroupTagged takes {', '.join(self._TAGGED_PAIR)} "
                             f"or NRotElasticWallPrms, got {name}")
        t1, m1, t2, m2 = _bind(f"createInteractionGroupTagged({name}, tag1, mask1, tag2, mask2)",
                               ("tag1", "mask1", "tag2", "mask2"), args, kwargs)
        if name in self._TAGS_IGNORED:
            # ESyS 2.3.5's workers build these two untagged (TSubLattice::doAddPIG reads no
            # tags for "Friction" and "RotElastic"): the group acts on every pair, as here
            _int(t1, "tag1"), _int(m1, "mask1"), _int(t2, "tag2"), _int(m2, "mask2")
            _note(f"createInteractionGroupTagged({name}): ESyS 2.3.5 ignores the tags for this "
                  f"law and makes group {prms.name!r} act on all pairs; so does dembatch")
            self.createInteractionGroup(prms)
            return None
        self.createInteractionGroup(prms)
        g = self._sim.group(prms.name)
        g.set_tag_filter(_int(t1, "tag1"), _int(m1, "mask1"), _int(t2, "tag2"),
                         _int(m2, "mask2"))
        return None

    def removeInteractionGroup(self, name):
        """ESyS removeInteractionGroup(name): removes an unbonded pair group or a planar wall
        group (ESyS removes no other kind, sphere body groups neither: it logs an error and
        carries on; dembatch raises, naming the group, as for an unknown name)."""
        sim = self._engine()
        g = sim.group(name)
        sphere = hasattr(getattr(g, "prms", None), "sphereName")
        if not (isinstance(g, PairGroup) or (g in sim.wall_groups and not sphere)):
            raise ValueError(f"removeInteractionGroup: {name!r} ({type(g).__name__}) is not an "
                             f"unbonded pair group or a wall group, the only kinds ESyS "
                             f"removes (it ignores this call)")
        sim.remove_group(name)

    def createConnections(self, iterable):
        """Bonds from a ConnectionFinder (or any iterable of (id1, id2, tag) triples)."""
        sim = self._engine()
        if hasattr(iterable, "connection_arrays"):
            id1, id2, tag = iterable.connection_arrays()
        else:
            rows = [tuple(c) for c in iterable]
            if not rows:
                return
            id1, id2, tag = (np.array(col, dtype=np.int64) for col in zip(*rows))
        sim.add_connections(id1, id2, tag)

    def createExclusion(self, interactionName1, interactionName2):
        sim = self._engine()
        sim.create_exclusion(interactionName1, interactionName2)
        # ESyS's addExIG calls updateInteractions, which (re)builds the unbonded groups' lists
        # only if the particles changed since the last such update: before the run the first
        # createExclusion (after the last particle was added) fills every unbonded group made
        # so far, and they have interactions at the step-0 saves, while groups made later do
        # not (measured, tests/data/esys_isavers/rot3d; engine/savers.py)
        if not sim.started and getattr(self, "_esys_listed_at", None) != sim.particles.n:
            self._esys_listed_at = sim.particles.n
            for g in sim.pair_groups:
                g.esys_listed_before_start = True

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
        sim.refresh()

    # ----------------------------------------------------------- meshes
    def readMesh(self, fileName, meshName, tag=None):
        """ESyS readMesh(fileName, meshName[, tag]): a triangle mesh wall from an ESyS .msh
        file (with tag: only the triangles of that tag)."""
        add_mesh(self._engine(), read_msh(fileName, meshName,
                                          None if tag is None else _int(tag, "readMesh: tag")))

    def createTriMesh(self, meshName, nodeSequence, faceSequence):
        """ESyS createTriMesh(meshName, nodeSequence, faceSequence): nodes (nodeId, Vec3[,
        tag]), faces (faceId, (nodeId0, nodeId1, nodeId2)[, tag]); tags default to 0."""
        nodes = list(nodeSequence)
        faces = list(faceSequence)
        ids = [_int(n[0], "createTriMesh: node id") for n in nodes]
        index = {nid: k for k, nid in enumerate(ids)}
        if len(index) != len(ids):
            raise ValueError(f"createTriMesh {meshName!r}: node ids must be unique")
        tris = []
        for f in faces:
            corners = []
            for c in f[1]:
                c = _int(c, "createTriMesh: face node id")
                if c not in index:
                    raise ValueError(f"createTriMesh {meshName!r}: face {f[0]} refers to node id "
                                     f"{c}, which is not among the nodes")
                corners.append(index[c])
            if len(corners) != 3:
                raise ValueError(f"createTriMesh {meshName!r}: face {f[0]} needs 3 node ids")
            tris.append(corners)
        mesh = TriMesh(meshName, [_vec(n[1], "createTriMesh node position") for n in nodes]
                       or np.zeros((0, 3)), tris, node_ids=ids,
                       node_tags=[_int(n[2], "node tag") if len(n) > 2 else 0 for n in nodes],
                       tri_ids=[_int(f[0], "createTriMesh: face id") for f in faces],
                       tri_tags=[_int(f[2], "face tag") if len(f) > 2 else 0 for f in faces])
        add_mesh(self._engine(), mesh)

    def readMesh2D(self, fileName, meshName, tag):
        """ESyS readMesh2D(fileName, meshName, tag): a 2D line mesh (its edges of that tag).
        NRotElasticLinMeshPrms, NRotElasticMesh2DPrms and NRotBondedLinMeshPrms act on it;
        translateMeshBy, moveSingleMeshNodeBy, visitNodeRefs2d, visitRefStressPairs2d and
        checkpoints know it."""
        add_mesh2d(self._engine(), read_mesh2d(fileName, meshName, _int(tag, "readMesh2D: tag")))

    def _mesh(self, meshName, who: str):
        sim = self._engine()
        m = sim.meshes.get(meshName) or sim.meshes2d.get(meshName)
        if m is None:
            names = ", ".join(list(sim.meshes) + list(sim.meshes2d)) or "none"
            raise ValueError(f"{who}: no mesh named {meshName!r} (meshes: {names})")
        return m

    def translateMeshBy(self, meshName, translation):
        self._mesh(meshName, "translateMeshBy").move_by(
            _vec(translation, "translateMeshBy translation"))

    def moveSingleMeshNodeBy(self, meshName, nodeId, delta):
        """ESyS moveSingleMeshNodeBy(meshName, nodeId, delta): one node moves; the normals of
        its triangles follow."""
        self._mesh(meshName, "moveSingleMeshNodeBy").move_node(
            _int(nodeId, "moveSingleMeshNodeBy: nodeId"), _vec(delta, "moveSingleMeshNodeBy"))

    def visitNodeRefs2d(self, meshName, nodeRefVisitor):
        """ESyS visitNodeRefs2d(meshName, nodeRefVisitor): nodeRefVisitor.visitNodeRef(id) for
        each node id of the mesh (a 2D mesh's nodes used by its edges, a triangle mesh's
        nodes), in ascending order."""
        for nid in np.unique(self._mesh(meshName, "visitNodeRefs2d").node_ids):
            nodeRefVisitor.visitNodeRef(int(nid))

    def visitRefStressPairs2d(self, meshName, refStressVisitor):
        """ESyS visitRefStressPairs2d(meshName, refStressVisitor):
        refStressVisitor.visitRefStressPair(edgeId, Vec3) for each edge id of the 2D mesh, in
        ascending order, with the force on the edge over its length (ESyS Edge2D::
        getForceDensity; only NRotBondedLinMesh puts forces on edges, engine/laws/
        bonded_linmesh.py), from the last force pass, summed over the ranks (measured on ESyS
        2.3.5, tests/data/esys/k_linmesh_bonded_*; its binary now and then reports (0, 0, 0)
        for every edge of a run, and always does with a flat z extent -- its count of a mesh
        reaction depends on its workers' inner cells -- dembatch does not)."""
        if not callable(getattr(refStressVisitor, "visitRefStressPair", None)):
            raise ValueError("visitRefStressPairs2d needs an object with a "
                             "visitRefStressPair(id, stress) method")
        sim = self._engine()
        m = sim.meshes2d.get(meshName)
        if m is None:
            raise ValueError(f"visitRefStressPairs2d: no 2D mesh named {meshName!r} (2D "
                             f"meshes: {', '.join(sim.meshes2d) or 'none'})")
        force = np.asarray(sim.reduce_sum(m.edge_force.ravel()), np.float64).reshape(-1, 3)
        v = m.edge_p1 - m.edge_p0
        length = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
        stress: dict[int, np.ndarray] = {}
        for e, eid in enumerate(m.edge_ids.tolist()):
            s = force[e] / length[e]
            stress[eid] = stress[eid] + s if eid in stress else s
        for eid in sorted(stress):
            refStressVisitor.visitRefStressPair(int(eid), Vec3(*stress[eid]))

    # ----------------------------------------------------------- running
    def _runnable(self, runnable, who: str):
        if not callable(getattr(runnable, "run", None)):
            raise ValueError(f"{who} needs an object with a run() method")
        return _RunnableCall(runnable, self)

    def addPreTimeStepRunnable(self, runnable):
        self._engine().pre_step.append(self._runnable(runnable, "addPreTimeStepRunnable"))

    def addPostTimeStepRunnable(self, runnable):
        self._engine().post_step.append(self._runnable(runnable, "addPostTimeStepRunnable"))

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

    def createCheckPointerWriteThroughMaster(self, prms):
        """ESyS createCheckPointerWriteThroughMaster(RestartCheckPointPrms(...)): restart
        checkpoints gathered by the master. dembatch has no master and always gathers, so this
        writes the same files as createRestartCheckPointer. (ESyS 2.3.5 writes only the header
        files here, with a zero bounding box, naming data files it never writes.)"""
        if not isinstance(prms, RestartCheckPointPrms):
            raise ValueError(f"createCheckPointerWriteThroughMaster needs RestartCheckPointPrms, "
                             f"got {type(prms).__name__}")
        self._engine().savers.append(_RestartCheckPointer(prms))

    def loadCheckPoint(self, filename=None, timeStep=None, *, checkPointPrefix=None):
        """ESyS loadCheckPoint(filename): continue from the checkpoint that
        createRestartCheckPointer wrote: ``<prefix>_t=<step>.h5``, or ESyS's name of the same
        checkpoint's header ``<prefix>_t=<step>_0.txt``. dembatch also takes
        ``loadCheckPoint(checkPointPrefix, timeStep)``. Particles, walls, meshes, interaction
        groups, bonds and native loaders come back; Python runnables and field savers are
        added again by the script, as in ESyS."""
        from engine.checkpoint import load_checkpoint
        if checkPointPrefix is not None or timeStep is not None:
            prefix = checkPointPrefix if checkPointPrefix is not None else filename
            path = f"{prefix}_t={_int(timeStep, 'loadCheckPoint: timeStep')}.h5"
        elif isinstance(filename, str) and filename:
            m = re.fullmatch(r"(.*_t=\d+)_0\.txt", filename)
            path = f"{m.group(1)}.h5" if m else filename
        else:
            raise ValueError(f"loadCheckPoint needs a checkpoint file name, got {filename!r}")
        sim = load_checkpoint(path)
        sim.savers = [s for s in sim.savers if getattr(s, "sink", None) is not None]
        sim.timer = self._timer
        self._sim = sim
        self._pending = []
        self._split = False
        self._domain = sim.domain
        self._dt = sim.dt
        self._two_d = sim.domain.two_d
        self._particle_type = sim.particle_type

    def createFieldSaver(self, *args, prms=None):
        """ESyS createFieldSaver(prms), and createFieldSaver(MaxTriggerPrms(...), prms) for a
        (Tagged)ParticleVectorFieldSaverPrms (a triggered saver, engine/compat/fieldsavers.py)."""
        trigger = None
        if args and prms is None:
            if len(args) == 2:
                trigger, prms = args
            elif len(args) != 1:
                raise ValueError(f"createFieldSaver takes prms, got {len(args)} arguments")
            else:
                prms = args[0]
        elif len(args) == 1 and prms is not None:
            trigger = args[0]
        elif args or prms is None:
            raise ValueError("createFieldSaver takes one argument, prms")
        if trigger is not None:
            if not isinstance(trigger, MaxTriggerPrms):
                raise ValueError(f"createFieldSaver(trigger, prms) needs a MaxTriggerPrms, got "
                                 f"{type(trigger).__name__}")
            if not isinstance(prms, TRIGGERED_SAVER_PRMS):
                raise ValueError(f"createFieldSaver(MaxTriggerPrms, prms) needs "
                                 f"ParticleVectorFieldSaverPrms or "
                                 f"TaggedParticleVectorFieldSaverPrms, got {type(prms).__name__}")
            sim = self._engine()
            sim.savers.append(prms.make_saver(sim, trigger))
            return
        if isinstance(prms, TRIANGLE_SAVER_PRMS):
            how = "addVectorTriangleSaveField" if "Vector" in type(prms).__name__ else \
                "addScalarTriangleSaveField"
            raise ValueError(f"createFieldSaver does not take {type(prms).__name__} (as in "
                             f"ESyS): use LsmMpi.{how}(prms)")
        if isinstance(prms, FieldSaverPrms) and not isinstance(prms, FIELD_SAVER_PRMS):
            raise ValueError(f"createFieldSaver needs a concrete field saver "
                             f"({', '.join(c.__name__ for c in FIELD_SAVER_PRMS)}), got "
                             f"{type(prms).__name__}")
        if not isinstance(prms, FIELD_SAVER_PRMS):
            name = type(prms).__name__
            if f"esys.lsm.{name}" in in_section_lsm:
                raise unsupported_name(f"esys.lsm.{name}")
            raise unsupported(f"createFieldSaver({name})")
        sim = self._engine()
        sim.savers.append(prms.make_saver(sim))

    def _triangle_saver(self, prms, cls, who: str) -> None:
        if not isinstance(prms, cls):
            raise ValueError(f"{who} needs {cls.__name__}, got {type(prms).__name__}")
        sim = self._engine()
        sim.savers.append(prms.make_saver(sim))

    def addScalarTriangleSaveField(self, prms):
        """ESyS addScalarTriangleSaveField(TriangleScalarFieldSaverPrms(...)): "pressure"."""
        self._triangle_saver(prms, TriangleScalarFieldSaverPrms, "addScalarTriangleSaveField")

    def addVectorTriangleSaveField(self, prms):
        """ESyS addVectorTriangleSaveField(TriangleVectorFieldSaverPrms(...)): "force"."""
        self._triangle_saver(prms, TriangleVectorFieldSaverPrms, "addVectorTriangleSaveField")

    def runTimeStep(self):
        self._stepping().step_once()

    def run(self):
        """ESyS run(): the time steps up to getNumTimeSteps(). (ESyS also shuts its workers
        down here, so that calling exit() afterwards hangs; dembatch's exit() just closes the
        files.)"""
        sim = self._stepping()
        while sim.step < self._num_steps:
            sim.step_once()
            sim = self._sim
        self._flush_files()

    def _flush_files(self) -> None:
        for s in self._sim.savers:
            if hasattr(s, "sink") and hasattr(s.sink, "_fh"):
                s.sink._fh.flush()
        if self._timer is not None:
            for fh in self._timer.files:
                fh.flush()

    def exit(self):
        if self._sim is not None:
            for s in self._sim.savers:
                if hasattr(s, "close"):
                    s.close()
        if self._timer is not None:
            self._timer.close()


def _bind(call: str, names: tuple, args: tuple, kwargs: dict) -> list:
    """Positional and keyword arguments of ``call`` bound to ``names`` (all required)."""
    if len(args) > len(names):
        raise ValueError(f"{call} takes {len(names)} arguments after prms, got {len(args)}")
    values = dict(zip(names, args))
    for k, v in kwargs.items():
        if k not in names or k in values:
            raise ValueError(f"{call}: unexpected or repeated argument {k!r}")
        values[k] = v
    missing = [n for n in names if n not in values]
    if missing:
        raise ValueError(f"{call}: missing {', '.join(missing)}")
    return [values[n] for n in names]


# ---------------------------------------------------------------------------- unsupported names
#: the table's entries for this module, as qualified names
in_section_lsm = {f"esys.lsm.{n}" for n in in_section("esys.lsm")}

for _qual in in_section("esys.lsm.LsmMpi"):
    setattr(LsmMpi, _qual, StubMethod(f"esys.lsm.LsmMpi.{_qual}"))

_unsupported = {n: stub(f"esys.lsm.{n}") for n in in_section("esys.lsm")
                if n not in prms_classes()}
globals().update(_unsupported)
globals().update(prms_classes())    # every registered law, by its ESyS name
from engine.laws.bonded_trimesh import MeshGapBuildPrms, MeshTagBuildPrms  # noqa: E402

globals().update({c.__name__: c for c in INTERACTION_SAVER_PRMS})

UNSUPPORTED_NAMES = tuple(_unsupported)

__all__ = [
    "LsmMpi", "NRotSphere", "RotSphere", "RotThermalSphere", "Runnable", "CheckPointPrms",
    "UnsupportedEsysCall", "ParticleScalarFieldSaverPrms", "ParticleVectorFieldSaverPrms",
    "TaggedParticleScalarFieldSaverPrms", "TaggedParticleVectorFieldSaverPrms",
    "TriangleScalarFieldSaverPrms", "TriangleVectorFieldSaverPrms", "MaxTriggerPrms",
    *(c.__name__ for c in INTERACTION_SAVER_PRMS), "WallVectorFieldSaverPrms",
    "RestartCheckPointPrms",
    "InteractionPrms", "DampingPrms", "FieldSaverPrms", "ParticleFieldSaverPrms",
    "InteractionFieldSaverPrms", "WallFieldSaverPrms", "checkMpiDimensions", "checkParticleType",
    "setVerbosity", "setVerbosityLevel", "MeshTagBuildPrms", "MeshGapBuildPrms",
    *prms_classes(), *UNSUPPORTED_NAMES,
]
__all__ += ["InteractionGroup", "BondInteractionGroup", "ParticleIdPair", "ParticleIdPairSet",
            "ParticleIdPairVector"]
