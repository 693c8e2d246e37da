"""ESyS field savers (createFieldSaver, addScalarTriangleSaveField, addVectorTriangleSaveField)
writing ESyS-Particle 2.3.5's ASCII files byte for byte (seed Appendix C; the text of each format
is in engine/compat/formats.py, the values in engine/fields.py and engine/savers.py).

Savers and the formats 2.3.5 writes for them (anything else is a one-line ValueError naming the
saver, the key and the valid choices, where ESyS would print "NOT IMPLEMENTED", write nothing,
or, for an unknown name, fall back to DX):

  ParticleScalarFieldSaverPrms, TaggedParticleScalarFieldSaverPrms (+ tag, mask)
      SUM, MAX, RAW_SERIES, RAW_WITH_POS_ID, DX, POV
  ParticleVectorFieldSaverPrms, TaggedParticleVectorFieldSaverPrms (+ tag, mask)
      SUM, MAX, RAW_SERIES, RAW2, RAW_WITH_ID, DX       (POV writes nothing in 2.3.5)
      also with a trigger: createFieldSaver(MaxTriggerPrms(...), prms)
  WallVectorFieldSaverPrms (Position, Force)       RAW_SERIES   (2.3.5 has no wall scalar saver)
  TriangleScalarFieldSaverPrms (pressure), TriangleVectorFieldSaverPrms (force)    RAW
  InteractionScalarFieldSaverPrms       SUM, RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID, DX
      (2.3.5 crashes on MAX and writes nothing for RAW_SERIES)
  InteractionVectorFieldSaverPrms       SUM, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID, DX
      (2.3.5 writes nothing for RAW, MAX, RAW_SERIES)
  CheckedInteractionScalarFieldSaverPrms     SUM, RAW, RAW2, RAW_WITH_ID, DX
  TaggedInteractionScalarFieldSaverPrms (+ tag, mask)   the same as the untagged one; only
      SUM, RAW and DX select by tag (2.3.5)
  CheckedInteractionVectorFieldSaverPrms     none (2.3.5 hangs): a one-line ValueError
      Interaction field names are those the group's law declares (engine/laws/fields.py);
      ESyS's tables per law are in each law's docstring.

Field names follow the particle type (engine/fields.py: e_kin_linear, e_kin_rot and
ang_velocity are RotSphere's only; ESyS would crash on a NULL field function there).
Only the root writes. Formats with one file per saved step write ``<fileName>.<n>.dat`` (``.dx``,
``.pov``), n = 0, 1, ... per saver; SUM, MAX and RAW_SERIES append one line per saved step to
``fileName``. (ESyS opens those files for appending, so a second run in the same directory
continues the old file; dembatch starts it afresh.)

MaxTriggerPrms(on_value, off_value, buffer_size, tail_size) (Fields/MaxTrigger.cpp,
TriggeredVectorParticleFieldMaster.cpp): every saved step goes into a ring buffer of
buffer_size frames; when some particle's |v| exceeds on_value the saver switches to the file name
``<fileName>.<k>`` (k = 1, 2, ... per trigger), prints "trigger <name> on at  <n>" (n counts
saved steps from 1) and writes the ring buffer's frames in 2.3.5's order: the triggering frame
FIRST, then the older ones oldest first (frames never filled are empty: empty RAW files, "0 0 0"
sums); it then writes every saved step; when no |v| exceeds off_value it prints
"trigger off at <name><n>" and writes tail_size more steps (a step above on_value in the tail
returns to normal writing) before waiting for the next trigger. The per-step file counter n of
``<name>.<n>.dat`` runs on over all triggers.
"""
from __future__ import annotations

import atexit
import os
import weakref
from dataclasses import dataclass
from dataclasses import fields as dc_fields

import numpy as np

from engine import fields
from engine.compat import formats
from engine.savers import PARTICLE_SCALARS, Saver, Schedule, check_field
from engine.stress import STRESS_FIELDS

_open_sinks: "weakref.WeakSet[TextSink]" = weakref.WeakSet()


def _root() -> bool:
    from engine.parallel.comm import world_rank
    return world_rank() == 0


class TextSink:
    """Appends ``fmt(value)`` (one line; a newline is added unless it ends with one) per saved
    step to an ASCII file, created (empty) with the saver; on ranks other than the root the
    file is os.devnull."""

    def __init__(self, path: str, fmt):
        self.path = path
        self.fmt = fmt
        self._fh = open(path if _root() else os.devnull, "w")
        _open_sinks.add(self)

    def write(self, step: int, value) -> None:
        text = self.fmt(value)
        self._fh.write(text if text.endswith("\n") else text + "\n")

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()


class StepFiles:
    """One file per saved step: ``formats.numbered_name(base, n, fmt)``, text ``render(value)``."""

    def __init__(self, base: str, fmt: str, render):
        self.base = base
        self.fmt = fmt
        self.render = render
        self.count = 0

    def write(self, step: int, value) -> None:
        name = formats.numbered_name(self.base, self.count, self.fmt)
        self.count += 1
        with open(name if _root() else os.devnull, "w") as fh:
            fh.write(self.render(value))


@atexit.register
def _close_all() -> None:
    for s in list(_open_sinks):
        s.close()


def _g(v) -> str:
    return formats.num(v)


def _e10(v) -> str:
    return formats.sci10(v)


def _wall_row(values) -> str:
    return formats.raw_series(np.asarray(values).reshape(-1, 3), formats.sci10)[:-1]


class FieldSaver(Saver):
    """A Saver whose quantity is ``quantity(sim)`` (e.g. a whole engine.fields.ParticleField for
    the per-particle formats); ``spec`` names it for checkpoints and series."""

    def __init__(self, name, spec, schedule, sink, quantity):
        super().__init__(name, spec, schedule, sink)
        self.quantity = quantity


# ---------------------------------------------------------------------------- parameter records
def _check_int(who: str, name: str, v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"{who}: {name} must be an integer, got {v!r}")
    return int(v)


class _Getters:
    """ESyS's getters of a field saver record."""

    def getFieldName(self):
        return self.fieldName

    def getFileName(self):
        return self.fileName

    def getFileFormat(self):
        return self.fileFormat

    def getBeginTimeStep(self):
        return self.beginTimeStep

    def getEndTimeStep(self):
        return self.endTimeStep

    def getTimeStepIncr(self):
        return self.timeStepIncr


@dataclass(frozen=True)
class _SaverPrms(_Getters):
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    def __post_init__(self):
        who = type(self).__name__
        for f in dc_fields(self):
            v = getattr(self, f.name)
            if f.type == "str" and not isinstance(v, str):
                raise ValueError(f"{who}: {f.name} must be a string, got {v!r}")
            if f.type == "int":
                _check_int(who, f.name, v)

    def schedule(self) -> Schedule:
        return Schedule(self.beginTimeStep, self.endTimeStep, self.timeStepIncr)

    def _format(self, valid) -> str:
        if self.fileFormat not in valid:
            why = ""
            if self.fileFormat in formats.ALL_FORMATS:
                why = " (ESyS 2.3.5 writes nothing for it here)"
            raise ValueError(f"{type(self).__name__}: fileFormat {self.fileFormat!r} is not "
                             f"supported{why}; valid: {', '.join(valid)}")
        return self.fileFormat


SCALAR_FORMATS = ("SUM", "MAX", "RAW_SERIES", "RAW_WITH_POS_ID", "DX", "POV")
VECTOR_FORMATS = ("SUM", "MAX", "RAW_SERIES", "RAW2", "RAW_WITH_ID", "DX")


class _PovMemory:
    """ESyS's scalar POV saver never clears its maps (see engine/compat/formats.py): the first
    position and radius seen for an id are kept."""

    def __init__(self):
        self.pos: dict[int, np.ndarray] = {}
        self.rad: dict[int, float] = {}

    def __call__(self, pf: fields.ParticleField) -> str:
        for i, p, r in zip(pf.ids.tolist(), pf.pos, pf.rad):
            if i not in self.pos:
                self.pos[i] = p
                self.rad[i] = r
        ids = sorted(self.pos)
        return formats.pov([self.pos[i] for i in ids], [self.rad[i] for i in ids])


def _particle_writer(fmt: str, field: str, base: str):
    """(sink, what the quantity must return: "sum", "max" or "field") of a particle saver."""
    if fmt == "SUM":
        return TextSink(base, formats.line), "sum"
    if fmt == "MAX":
        return TextSink(base, formats.line), "max"
    if fmt == "RAW_SERIES":
        return TextSink(base, lambda pf: formats.raw_series(pf.values)), "field"
    render = {
        "RAW_WITH_POS_ID": lambda pf: formats.raw_with_pos_id(pf.ids, pf.pos, pf.rad, pf.values),
        "RAW2": lambda pf: formats.raw2(pf.pos, pf.values),
        "RAW_WITH_ID": lambda pf: formats.raw_with_id(pf.ids, pf.pos, pf.values),
        "DX": lambda pf: formats.dx(field, pf.pos, pf.values),
        "POV": _PovMemory(),
    }[fmt]
    return StepFiles(base, fmt, render), "field"


def _particle_saver(prms, vector: bool, tag=None, mask=None, trigger=None) -> FieldSaver:
    fmt = prms._format(VECTOR_FORMATS if vector else SCALAR_FORMATS)
    field = prms.fieldName
    spec = {"kind": "particle_vector" if vector else "particle_scalar", "field": field}
    if tag is not None:
        spec.update(tag=tag, mask=mask)

    def quantity_for(what):
        if what == "sum":
            if not vector and tag is None and field in PARTICLE_SCALARS:
                return PARTICLE_SCALARS[field]
            return lambda sim: fields.particle_sum(sim, field, tag, mask)
        if what == "max":
            return lambda sim: fields.particle_max(sim, field, tag, mask)
        return lambda sim: fields.particle_field(sim, field, tag, mask)

    if trigger is not None:
        sink = _TriggeredSink(trigger, prms.fileName, fmt, field)
        spec["reduce"] = "none"
        return FieldSaver(prms.fileName, spec, prms.schedule(), sink, quantity_for("field"))
    sink, what = _particle_writer(fmt, field, prms.fileName)
    spec["reduce"] = "none" if what == "field" else what
    return FieldSaver(prms.fileName, spec, prms.schedule(), sink, quantity_for(what))


def _check_field(prms, sim, vector: bool) -> None:
    msg = fields.field_error(prms.fieldName, vector, fields.particle_type(sim),
                             type(prms).__name__)
    if msg is not None:
        raise ValueError(msg)
    if prms.fieldName in STRESS_FIELDS:     # the stress needs the force passes' positions
        sim.record_force_pass = True


@dataclass(frozen=True)
class ParticleScalarFieldSaverPrms(_SaverPrms):
    """ESyS ParticleScalarFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr)."""

    def make_saver(self, sim) -> Saver:
        _check_field(self, sim, False)
        return _particle_saver(self, False)


@dataclass(frozen=True)
class ParticleVectorFieldSaverPrms(_SaverPrms):
    """ESyS ParticleVectorFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr)."""

    def make_saver(self, sim, trigger=None) -> Saver:
        _check_field(self, sim, True)
        return _particle_saver(self, True, trigger=trigger)


@dataclass(frozen=True)
class TaggedParticleScalarFieldSaverPrms(ParticleScalarFieldSaverPrms):
    """ESyS TaggedParticleScalarFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr, tag, mask): the particles with (tag & mask) == (t & mask)
    (a ParticleScalarFieldSaverPrms, as in ESyS)."""

    tag: int
    mask: int

    def make_saver(self, sim) -> Saver:
        _check_field(self, sim, False)
        return _particle_saver(self, False, self.tag, self.mask)


@dataclass(frozen=True)
class TaggedParticleVectorFieldSaverPrms(ParticleVectorFieldSaverPrms):
    """ESyS TaggedParticleVectorFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr, tag, mask) (a ParticleVectorFieldSaverPrms, as in ESyS)."""

    tag: int
    mask: int

    def make_saver(self, sim, trigger=None) -> Saver:
        _check_field(self, sim, True)
        return _particle_saver(self, True, self.tag, self.mask, trigger)


# ---------------------------------------------------------------------------- trigger
@dataclass(frozen=True)
class MaxTriggerPrms:
    """ESyS MaxTriggerPrms(on_value, off_value, buffer_size, tail_size): for
    createFieldSaver(trigger, ParticleVectorFieldSaverPrms | TaggedParticleVectorFieldSaverPrms)
    (the module docstring says what it does)."""

    on_value: float
    off_value: float
    buffer_size: int
    tail_size: int

    def __post_init__(self):
        for n in ("on_value", "off_value"):
            v = getattr(self, n)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
                raise ValueError(f"MaxTriggerPrms: {n} must be a number, got {v!r}")
        for n in ("buffer_size", "tail_size"):
            _check_int("MaxTriggerPrms", n, getattr(self, n))
        if self.buffer_size < 1:
            raise ValueError(f"MaxTriggerPrms: buffer_size must be >= 1, got {self.buffer_size}")


def _empty_frame() -> fields.ParticleField:
    return fields.ParticleField(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0),
                                np.zeros((0, 3)))


class _TriggeredSink:
    """TriggeredVectorParticleFieldMaster: a ring buffer of frames and the on/off/tail states."""

    def __init__(self, trig: MaxTriggerPrms, base: str, fmt: str, field: str):
        if _root():
            print(f"MaxTrigger ( {formats.num(trig.on_value)},{formats.num(trig.off_value)})",
                  flush=True)
        self.trig = trig
        self.base = base
        self.fmt = fmt
        self.field = field
        self.buffer = [_empty_frame() for _ in range(trig.buffer_size)]
        self.idx = 0
        self.triggered = False
        self.tail = False
        self.tail_counter = 0
        self.n_files = 0
        self.ts = 0
        self.name = base
        self.step_count = 0          # AFieldMaster::m_save_count: runs on over all triggers
        self.sinks: dict[str, TextSink] = {}

    def _insert(self, frame) -> None:
        self.idx = (self.idx + 1) % len(self.buffer)
        self.buffer[self.idx] = frame

    def _on(self, frame) -> bool:
        return bool(np.any(np.sqrt((frame.values ** 2).sum(axis=1)) > self.trig.on_value))

    def _off(self, frame) -> bool:
        return not np.any(np.sqrt((frame.values ** 2).sum(axis=1)) > self.trig.off_value)

    def _write(self, frame) -> None:
        fmt = self.fmt
        if fmt in ("SUM", "MAX", "RAW_SERIES"):
            sink = self.sinks.get(self.name)
            if sink is None:
                sink = self.sinks[self.name] = TextSink(self.name, lambda t: t)
            v = frame.values
            if fmt == "SUM":
                text = formats.line(fields.sequential_sum(v) if v.shape[0] else np.zeros(3))
            elif fmt == "MAX":
                text = formats.line(fields.reduce_max(v))
            else:
                text = formats.raw_series(v)
            sink.write(0, text)
            return
        sink, _ = _particle_writer(fmt, self.field, self.name)
        sink.count = self.step_count
        sink.write(0, frame)
        self.step_count += 1

    def write(self, step: int, frame) -> None:
        self.ts += 1
        if self.triggered:
            if self.tail:
                if self._on(frame):
                    self.tail = False
                else:
                    self.tail_counter -= 1
                if self.tail_counter == 0:
                    self.triggered = False
                    self.tail = False
            elif self._off(frame):
                print(f"trigger off at {self.name}{self.ts}", flush=True)
                self.tail = True
                self.tail_counter = self.trig.tail_size
            self._write(frame)
        elif self._on(frame):
            self.n_files += 1
            self.name = f"{self.base}.{self.n_files}"
            print(f"trigger {self.name} on at  {self.ts}", flush=True)
            self.triggered = True
            self.tail = False
            self._insert(frame)
            size = len(self.buffer)
            for i in range(size):
                self._write(self.buffer[(self.idx + i) % size])
        else:
            self._insert(frame)

    def close(self) -> None:
        for s in self.sinks.values():
            s.close()


# ---------------------------------------------------------------------------- triangles
@dataclass(frozen=True)
class _TriangleSaverPrms(_Getters):
    meshName: str
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    __post_init__ = _SaverPrms.__post_init__
    schedule = _SaverPrms.schedule
    _format = _SaverPrms._format

    _vector = False

    def getMeshName(self):
        return self.meshName

    def make_saver(self, sim) -> Saver:
        who = type(self).__name__
        valid = fields.TRIANGLE_VECTOR_FIELDS if self._vector else fields.TRIANGLE_SCALAR_FIELDS
        if self.fieldName not in valid:
            raise ValueError(f"{who}: fieldName {self.fieldName!r} is not a triangle "
                             f"{'vector' if self._vector else 'scalar'} field; valid: "
                             f"{', '.join(valid)}")
        if self.meshName not in sim.meshes:
            names = ", ".join(sim.meshes) or "none"
            raise ValueError(f"{who}: meshName {self.meshName!r} is not a triangle mesh "
                             f"(meshes: {names})")
        self._format(("RAW",))
        mesh, field = self.meshName, self.fieldName
        spec = {"kind": "triangle_vector" if self._vector else "triangle_scalar",
                "mesh": mesh, "field": field}
        sink = StepFiles(self.fileName, "RAW", lambda tv: formats.raw_id_value(*tv))
        return FieldSaver(self.fileName, spec, self.schedule(), sink,
                          lambda sim: fields.triangle_field(sim, mesh, field))


@dataclass(frozen=True)
class TriangleScalarFieldSaverPrms(_TriangleSaverPrms):
    """ESyS TriangleScalarFieldSaverPrms(meshName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr): "pressure", RAW (for addScalarTriangleSaveField)."""


@dataclass(frozen=True)
class TriangleVectorFieldSaverPrms(_TriangleSaverPrms):
    """ESyS TriangleVectorFieldSaverPrms(meshName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr): "force", RAW (for addVectorTriangleSaveField)."""

    _vector = True


# ---------------------------------------------------------------------------- interactions, walls
@dataclass(frozen=True)
class _InteractionSaverPrms(_Getters):
    """An interaction field saver record; ESyS's getters (no getTag / getMask on the tagged
    one, as in ESyS)."""

    interactionName: str
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    __post_init__ = _SaverPrms.__post_init__
    schedule = _SaverPrms.schedule
    _format = _SaverPrms._format

    _kind = "scalar"                  # "scalar", "checked" or "vector" (engine.savers)
    _formats = ("SUM", "RAW", "RAW2", "RAW_WITH_ID", "RAW_WITH_POS_ID", "DX")
    _tagged_formats = ()              # formats whose values respect the tag (Tagged savers)

    def getInteractionName(self):
        return self.interactionName

    def _tag(self):
        return None

    def make_saver(self, sim) -> Saver:
        who = type(self).__name__
        try:
            group = sim.group(self.interactionName)
        except ValueError as e:
            raise ValueError(f"{who}: {e}") from None
        try:
            check_field(group, self._kind, self.fieldName)
        except ValueError as e:
            raise ValueError(f"{who}: {e}") from None
        fmt = self._format(self._formats)
        tag = self._tag() if (not self._tagged_formats or fmt in self._tagged_formats) else None
        base = {"group": group.name, "field": self.fieldName}
        if tag is not None:
            base["tag"] = tag
        if fmt == "SUM":
            kind = {"scalar": "interaction_scalar", "checked": "interaction_checked",
                    "vector": "interaction_vector"}[self._kind]
            render = (lambda v: formats.vec(v)) if self._kind == "vector" else _e10
            return Saver(self.fileName, {"kind": kind, **base}, self.schedule(),
                         TextSink(self.fileName, render))
        spec = {"kind": "interaction_raw", "value": self._kind, **base}
        if fmt == "DX":
            field = self.fieldName
            render = lambda rec: formats.dx(field, rec["ipos"], rec["value"])  # noqa: E731
        else:
            render = formats.INTERACTION_WRITERS[fmt]
        return Saver(self.fileName, spec, self.schedule(), StepFiles(self.fileName, fmt, render))


@dataclass(frozen=True)
class InteractionScalarFieldSaverPrms(_InteractionSaverPrms):
    """ESyS InteractionScalarFieldSaverPrms(interactionName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr): a scalar field of the group's law (engine/laws/
    fields.py), SUM, RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID or DX."""


@dataclass(frozen=True)
class CheckedInteractionScalarFieldSaverPrms(_InteractionSaverPrms):
    """ESyS CheckedInteractionScalarFieldSaverPrms(interactionName, fieldName, fileName,
    fileFormat, beginTimeStep, endTimeStep, timeStepIncr): a checked scalar field (only the
    interactions where it is valid), SUM, RAW, RAW2, RAW_WITH_ID or DX (2.3.5 hangs on
    RAW_WITH_POS_ID: its checked slave does not implement it)."""

    _kind = "checked"
    _formats = ("SUM", "RAW", "RAW2", "RAW_WITH_ID", "DX")


@dataclass(frozen=True)
class TaggedInteractionScalarFieldSaverPrms(_InteractionSaverPrms):
    """ESyS TaggedInteractionScalarFieldSaverPrms(interactionName, fieldName, fileName,
    fileFormat, beginTimeStep, endTimeStep, timeStepIncr, tag, mask): a scalar field over the
    interactions with a particle whose tag & mask == tag & mask. As in 2.3.5 only SUM, RAW and
    DX respect the tag; RAW2, RAW_WITH_ID and RAW_WITH_POS_ID write every interaction (its
    tagged slave inherits them from the untagged one; measured, tests/data/esys_isavers/
    friction2d)."""

    tag: int
    mask: int

    _tagged_formats = ("SUM", "RAW", "DX")

    def __post_init__(self):
        _SaverPrms.__post_init__(self)
        for f in ("tag", "mask"):
            _check_int(type(self).__name__, f, getattr(self, f))

    def _tag(self):
        return (int(self.tag), int(self.mask))


@dataclass(frozen=True)
class InteractionVectorFieldSaverPrms(_InteractionSaverPrms):
    """ESyS InteractionVectorFieldSaverPrms(interactionName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr): a vector field (force, normal_force, ...), SUM
    (a Vec3 line), RAW2, RAW_WITH_ID, RAW_WITH_POS_ID or DX (2.3.5 writes nothing for RAW, MAX
    and RAW_SERIES)."""

    _kind = "vector"
    _formats = ("SUM", "RAW2", "RAW_WITH_ID", "RAW_WITH_POS_ID", "DX")


@dataclass(frozen=True)
class CheckedInteractionVectorFieldSaverPrms(_InteractionSaverPrms):
    """ESyS CheckedInteractionVectorFieldSaverPrms(interactionName, fieldName, fileName,
    fileFormat, beginTimeStep, endTimeStep, timeStepIncr). ESyS 2.3.5 has no checked vector
    interaction field: its workers make no field slave ("NULL pointer in m_field_slaves!") and
    the run hangs at the first save; createFieldSaver with it is a one-line ValueError."""

    def make_saver(self, sim) -> Saver:
        raise ValueError("CheckedInteractionVectorFieldSaverPrms: ESyS 2.3.5 has no checked "
                         "vector interaction fields (its run hangs at the first save); use "
                         "InteractionVectorFieldSaverPrms")


INTERACTION_SAVER_PRMS = (InteractionScalarFieldSaverPrms, CheckedInteractionScalarFieldSaverPrms,
                          TaggedInteractionScalarFieldSaverPrms, InteractionVectorFieldSaverPrms,
                          CheckedInteractionVectorFieldSaverPrms)


@dataclass(frozen=True)
class WallVectorFieldSaverPrms(_Getters):
    """ESyS WallVectorFieldSaverPrms(wallName (a name or a list), fieldName, fileName,
    fileFormat, beginTimeStep, endTimeStep, timeStepIncr): Position or Force, RAW_SERIES
    (each wall's three components with %.10e, then two blanks)."""

    wallName: object
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    def make_saver(self, sim) -> Saver:
        walls = [self.wallName] if isinstance(self.wallName, str) else list(self.wallName)
        for w in walls:
            sim.wall(w)
        if self.fieldName not in ("Position", "Force"):
            raise ValueError(f"WallVectorFieldSaverPrms: fieldName {self.fieldName!r} is not a "
                             f"wall field; valid: Position, Force")
        if self.fileFormat != "RAW_SERIES":
            raise ValueError(f"WallVectorFieldSaverPrms: fileFormat {self.fileFormat!r} is not "
                             f"supported; valid: RAW_SERIES")
        spec = {"kind": "wall_vector", "walls": walls, "field": self.fieldName}
        return Saver(self.fileName, spec,
                     Schedule(self.beginTimeStep, self.endTimeStep, self.timeStepIncr),
                     TextSink(self.fileName, _wall_row))


PARTICLE_SAVER_PRMS = (ParticleScalarFieldSaverPrms, ParticleVectorFieldSaverPrms,
                       TaggedParticleScalarFieldSaverPrms, TaggedParticleVectorFieldSaverPrms)
TRIGGERED_SAVER_PRMS = (ParticleVectorFieldSaverPrms, TaggedParticleVectorFieldSaverPrms)
TRIANGLE_SAVER_PRMS = (TriangleScalarFieldSaverPrms, TriangleVectorFieldSaverPrms)
FIELD_SAVER_PRMS = (*PARTICLE_SAVER_PRMS, *INTERACTION_SAVER_PRMS, WallVectorFieldSaverPrms)
