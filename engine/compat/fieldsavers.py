"""ESyS field savers (createFieldSaver) writing ESyS's ASCII formats (seed Appendix C).

Supported: ParticleScalarFieldSaverPrms (e_kin, e_kin_linear, e_kin_rot; SUM),
InteractionScalarFieldSaverPrms (count, potential_energy; SUM) and
WallVectorFieldSaverPrms (Position, Force; RAW_SERIES); anything else fails with a one-line
UnsupportedEsysCall. Number formats are ESyS's: particle
scalars %g, interaction scalars and wall vectors %.10e; a RAW_SERIES row has each wall's three
components followed by a blank, like ESyS's.
"""
from __future__ import annotations

import atexit
import os
import weakref
from dataclasses import dataclass

from engine.compat import unsupported
from engine.savers import INTERACTION_SCALARS, PARTICLE_SCALARS, Saver, Schedule

_open_sinks: "weakref.WeakSet[TextSink]" = weakref.WeakSet()


class TextSink:
    """Appends one line per saved step to an ASCII file."""

    def __init__(self, path: str, fmt):
        self.path = path
        self.fmt = fmt
        from engine.parallel.comm import world_rank
        # on several ranks only rank 0 writes (engine.savers.Saver); the others open nothing
        self._fh = open(path if world_rank() == 0 else os.devnull, "w")
        _open_sinks.add(self)

    def write(self, step: int, value) -> None:
        self._fh.write(self.fmt(value) + "\n")

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()


@atexit.register
def _close_all() -> None:
    for s in list(_open_sinks):
        s.close()


def _g(v) -> str:
    return "%g" % v


def _e10(v) -> str:
    return "%.10e" % v


def _wall_row(values) -> str:
    parts = []
    for k in range(0, len(values), 3):
        parts.append("".join("%.10e " % c for c in values[k:k + 3]) + " ")
    return "".join(parts)


@dataclass(frozen=True)
class _SaverPrms:
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    def schedule(self) -> Schedule:
        return Schedule(self.beginTimeStep, self.endTimeStep, self.timeStepIncr)


@dataclass(frozen=True)
class ParticleScalarFieldSaverPrms(_SaverPrms):
    """ESyS ParticleScalarFieldSaverPrms(fieldName, fileName, fileFormat, beginTimeStep,
    endTimeStep, timeStepIncr)."""

    def make_saver(self, sim) -> Saver:
        if self.fieldName not in PARTICLE_SCALARS:
            raise unsupported(f"ParticleScalarFieldSaverPrms fieldName={self.fieldName!r}",
                              "supported: " + ", ".join(PARTICLE_SCALARS))
        if self.fileFormat != "SUM":
            raise unsupported(f"ParticleScalarFieldSaverPrms fileFormat={self.fileFormat!r}",
                              "supported: SUM")
        spec = {"kind": "particle_scalar", "field": self.fieldName}
        return Saver(self.fileName, spec, self.schedule(), TextSink(self.fileName, _g))


@dataclass(frozen=True)
class InteractionScalarFieldSaverPrms:
    """ESyS InteractionScalarFieldSaverPrms(interactionName, fieldName, fileName, fileFormat,
    beginTimeStep, endTimeStep, timeStepIncr)."""

    interactionName: str
    fieldName: str
    fileName: str
    fileFormat: str
    beginTimeStep: int
    endTimeStep: int
    timeStepIncr: int

    def make_saver(self, sim) -> Saver:
        group = sim.group(self.interactionName)
        if self.fieldName not in INTERACTION_SCALARS:
            raise unsupported(f"InteractionScalarFieldSaverPrms fieldName={self.fieldName!r}",
                              "supported: " + ", ".join(INTERACTION_SCALARS))
        if self.fileFormat != "SUM":
            raise unsupported(f"InteractionScalarFieldSaverPrms fileFormat={self.fileFormat!r}",
                              "supported: SUM")
        if self.fieldName == "potential_energy" and group.category != "bond":
            raise unsupported(f"InteractionScalarFieldSaverPrms potential_energy of "
                              f"{type(group.prms).__name__}", "supported for bonded groups")
        spec = {"kind": "interaction_scalar", "group": group.name, "field": self.fieldName}
        return Saver(self.fileName, spec,
                     Schedule(self.beginTimeStep, self.endTimeStep, self.timeStepIncr),
                     TextSink(self.fileName, _e10))


@dataclass(frozen=True)
class WallVectorFieldSaverPrms:
    """ESyS WallVectorFieldSaverPrms(wallName (a name or a list), fieldName, fileName,
    fileFormat, beginTimeStep, endTimeStep, timeStepIncr)."""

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
            raise unsupported(f"WallVectorFieldSaverPrms fieldName={self.fieldName!r}",
                              "supported: Position, Force")
        if self.fileFormat != "RAW_SERIES":
            raise unsupported(f"WallVectorFieldSaverPrms fileFormat={self.fileFormat!r}",
                              "supported: RAW_SERIES")
        spec = {"kind": "wall_vector", "walls": walls, "field": self.fieldName}
        return Saver(self.fileName, spec,
                     Schedule(self.beginTimeStep, self.endTimeStep, self.timeStepIncr),
                     TextSink(self.fileName, _wall_row))


FIELD_SAVER_PRMS = (ParticleScalarFieldSaverPrms, InteractionScalarFieldSaverPrms,
                    WallVectorFieldSaverPrms)
