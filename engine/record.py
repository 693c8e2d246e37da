"""What a job records on top of its scenario's own series: the ``[record]`` entries of an
experiment (dembatch/experiment.py), as savers of the engine (engine/savers.py).

One entry, one series of series.h5 named after it::

    Record(name="top_force", field="Force", walls=("top_wall",), every=100)

- ``field``: an ESyS field name (seed Appendix B.2). Interaction fields need ``group`` (the
  interaction group's name), wall fields ``walls`` (one or more wall names); anything else is
  a particle field.
- ``every``: the interval in steps (rows at steps 0, every, 2 every, ... up to the run's
  last step); None: the scenario's ``time.save_every``.
- ``format``: how a field with one value per particle or interaction is reduced to a row, with
  ESyS's format names (``"SUM"``, the default). Wall fields give 3 values per wall (x y z,
  walls in the order given).

The engine knows which fields exist (engine/savers.py); :func:`check_record` says in one line
what is wrong with an entry and what would be valid. Groups and walls are checked when the
job's simulation is built (:func:`add_records`), since only then do they exist.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from engine.savers import INTERACTION_SCALARS, PARTICLE_SCALARS, Saver, Schedule

WALL_FIELDS = ("Position", "Force")
FORMATS = ("SUM",)
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")


def field_catalogue() -> dict[str, tuple[str, ...]]:
    """{what: field names}: the fields a record may name, per kind of thing."""
    return {"particle": tuple(PARTICLE_SCALARS), "interaction": tuple(INTERACTION_SCALARS),
            "wall": WALL_FIELDS}


@dataclass(frozen=True)
class Record:
    """One ``[record]`` entry (see the module docstring)."""

    name: str
    field: str
    every: int | None = None
    group: str | None = None
    walls: tuple[str, ...] = ()
    format: str = "SUM"

    @property
    def kind(self) -> str:
        if self.walls:
            return "wall"
        return "interaction" if self.group is not None else "particle"

    def spec(self) -> dict:
        """The engine saver spec (engine.savers.make_quantity); its ``attrs`` go on the
        series' HDF5 group: ``field``, ``group`` / ``walls`` and ``columns`` (a name per
        column)."""
        attrs = {"field": self.field, "columns": [self.field]}
        if self.kind == "wall":
            attrs.update(walls=list(self.walls),
                         columns=[f"{w} {self.field} {c}" for w in self.walls for c in "xyz"])
            return {"kind": "wall_vector", "walls": list(self.walls), "field": self.field,
                    "attrs": attrs}
        if self.kind == "interaction":
            attrs.update(group=self.group, columns=[f"{self.group} {self.field}"])
            return {"kind": "interaction_scalar", "group": self.group, "field": self.field,
                    "attrs": attrs}
        return {"kind": "particle_scalar", "field": self.field, "attrs": attrs}

    def as_dict(self) -> dict:
        out = {"name": self.name, "field": self.field}
        if self.every is not None:
            out["every"] = self.every
        if self.group is not None:
            out["group"] = self.group
        if self.walls:
            out["walls"] = list(self.walls)
        if self.format != "SUM":
            out["format"] = self.format
        return out


def check_record(entry: dict) -> Record:
    """A ``[record]`` entry ({name, field, every?, group?, walls? (or wall), format?}) checked
    and normalised; ValueError (one line, without the entry's name: the caller adds where)."""
    known = ("name", "field", "every", "group", "walls", "wall", "format")
    extra = [k for k in entry if k not in known]
    if extra:
        raise ValueError(f"unknown key {extra[0]!r} (valid: field, every, group, walls, "
                         f"format)")
    name = entry.get("name")
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ValueError(f"the series name must start with a letter and hold only letters, "
                         f"digits, '_', '.' and '-', got {name!r}")
    field = entry.get("field")
    if "wall" in entry and "walls" in entry:
        raise ValueError("give wall or walls, not both")
    walls = entry.get("walls", entry.get("wall", ()))
    if isinstance(walls, str):
        walls = (walls,)
    if not isinstance(walls, (list, tuple)) or not all(isinstance(w, str) and w
                                                       for w in walls):
        raise ValueError(f"walls must be a wall name or a list of them, got {walls!r}")
    group = entry.get("group")
    if group is not None and (not isinstance(group, str) or not group):
        raise ValueError(f"group must be an interaction group's name, got {group!r}")
    if group is not None and walls:
        raise ValueError("give group (an interaction field) or walls (a wall field), not both")
    cat = field_catalogue()
    kind = "wall" if walls else "interaction" if group is not None else "particle"
    if field not in cat[kind]:
        others = [k for k, names in cat.items() if field in names and k != kind]
        hint = ""
        if others == ["interaction"]:
            hint = "; an interaction field needs group = \"<interaction group name>\""
        elif others == ["wall"]:
            hint = "; a wall field needs walls = [\"<wall name>\", ...]"
        raise ValueError(f"field must be one of the {kind} fields {', '.join(cat[kind])}, got "
                         f"{field!r}{hint}")
    every = entry.get("every")
    if every is not None and (isinstance(every, bool) or not isinstance(every, int)
                              or every < 1):
        raise ValueError(f"every must be an integer >= 1 (steps), got {every!r}")
    fmt = entry.get("format", "SUM")
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if kind == "wall" and "format" in entry:
        raise ValueError("wall fields have no format (3 values per wall)")
    return Record(name, field, every, group, tuple(walls), fmt)


def add_records(sim, records, total_steps: int, default_every: int) -> None:
    """Savers for the record entries (dicts as :meth:`Record.as_dict` gives, or Records; an
    entry without ``every`` saves every ``default_every`` steps) that ``sim`` does not have
    yet (a simulation from a checkpoint has them already). ValueError
    (one line) for a group or wall the simulation does not have, or a series name its
    scenario already uses."""
    have = {s.name for s in sim.savers}
    for r in records:
        rec = r if isinstance(r, Record) else check_record(r)
        if rec.name in have:
            continue
        if rec.group is not None:
            group = sim.group(rec.group)
            if rec.field not in INTERACTION_SCALARS:
                raise ValueError(f"record {rec.name}: field {rec.field!r} does not exist for "
                                 f"group {rec.group!r}")
            if rec.field == "potential_energy" and group.category != "bond":
                raise ValueError(f"record {rec.name}: field 'potential_energy' exists only for "
                                 f"bonded groups; {rec.group!r} is not one")
        for w in rec.walls:
            sim.wall(w)
        every = rec.every if rec.every is not None else int(default_every)
        sim.savers.append(Saver(rec.name, rec.spec(), Schedule(0, int(total_steps), every),
                                None))
        have.add(rec.name)
