"""What a job records on top of its scenario's own series: the ``[record]`` entries of an
experiment (dembatch/experiment.py), as savers of the engine (engine/savers.py).

One entry, one series of series.h5 named after it::

    Record(name="top_force", field="Force", walls=("top_wall",), every=100)

- ``field``: an ESyS field name (seed Appendix B.2), of one of three kinds of thing:
  - particles (no ``group``, no ``walls``): the scalar fields of engine/fields.py (id, tag,
    radius, v_abs, e_kin, e_kin_linear, e_kin_rot, temperature, ...) and its vector fields
    (displacement, position, force, velocity, ang_velocity), as the particle type has them;
    ``tag`` (and ``mask``, default -1: every bit) keeps the particles whose
    ``tag & mask == tag_wanted & mask`` (ESyS's Tagged* savers);
  - an interaction group (``group``): the scalar, checked and vector fields its law declares
    (engine/laws/fields.py; e.g. count, potential_energy, sticking, slipping, strain,
    breaking_criterion, e_pot_normal, dissipated_energy, f_fric, force, normal_force);
    ``tag`` keeps the interactions with a particle of that tag;
  - walls (``walls``: one or more names): Position and Force, x y z per wall.
- ``every``: the interval in steps (rows at steps 0, every, 2 every, ... up to the run's last
  step); None: the scenario's ``time.save_every``.
- ``format``: how per-particle or per-interaction values become one row, with ESyS's format
  names: ``"SUM"`` (the default: 1 value for a scalar field, x y z for a vector field) or, for
  particle fields, ``"MAX"`` (the largest value; of a vector field, the vector of largest
  norm). Wall fields have none.

Rows of every kind have a fixed width, so every series stays a plain (steps x width) HDF5
dataset; per-particle states over time are what a job's snapshots hold (engine/snapshots.py).
:func:`check_record` says in one line what is wrong with an entry and what would be valid;
:func:`check_target` checks it against a particle type and the law of its group, and
:func:`add_records` against the simulation it is added to.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from engine import fields
from engine.savers import Saver, Schedule, field_names, interaction_field_table

WALL_FIELDS = ("Position", "Force")
FORMATS = ("SUM", "MAX")
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")
KEYS = ("field", "every", "group", "walls", "wall", "tag", "mask", "format")


def _int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass(frozen=True)
class Record:
    """One ``[record]`` entry (see the module docstring)."""

    name: str
    field: str
    every: int | None = None
    group: str | None = None
    walls: tuple[str, ...] = ()
    tag: int | None = None
    mask: int = -1
    format: str = "SUM"

    @property
    def kind(self) -> str:
        if self.walls:
            return "wall"
        return "interaction" if self.group is not None else "particle"

    def spec(self, sim=None) -> dict:
        """The engine saver spec (engine.savers.make_quantity), with ``attrs`` for the series'
        HDF5 group: ``field``, ``group`` / ``walls`` / ``tag`` and ``columns`` (a name per
        column). Interaction fields need the simulation (which table the field is in)."""
        attrs = {"field": self.field}
        if self.kind == "wall":
            attrs.update(walls=list(self.walls),
                         columns=[f"{w} {self.field} {c}" for w in self.walls for c in "xyz"])
            return {"kind": "wall_vector", "walls": list(self.walls), "field": self.field,
                    "attrs": attrs}
        if self.tag is not None:
            attrs.update(tag=self.tag, mask=self.mask)
        if self.kind == "interaction":
            kind = _interaction_kind(sim.group(self.group), self.field)
            spec = {"kind": "interaction_" + kind, "group": self.group, "field": self.field}
            if self.tag is not None:
                spec["tag"] = [self.tag, self.mask]
            label = f"{self.group} {self.field}"
            attrs.update(group=self.group,
                         columns=[f"{label} {c}" for c in "xyz"] if kind == "vector"
                         else [label])
            return {**spec, "attrs": attrs}
        vector = self.field in fields.VECTOR_FIELDS
        spec = {"kind": "particle_vector" if vector else "particle_scalar", "field": self.field,
                "reduce": self.format.lower()}
        if self.tag is not None:
            spec.update(tag=self.tag, mask=self.mask)
        label = f"{self.format.lower()} {self.field}"
        attrs["columns"] = [f"{label} {c}" for c in "xyz"] if vector else [label]
        return {**spec, "attrs": attrs}

    def as_dict(self) -> dict:
        out = {"name": self.name, "field": self.field}
        for k in ("every", "group", "tag"):
            if getattr(self, k) is not None:
                out[k] = getattr(self, k)
        if self.walls:
            out["walls"] = list(self.walls)
        if self.mask != -1:
            out["mask"] = self.mask
        if self.format != "SUM":
            out["format"] = self.format
        return out


def _interaction_kind(group, field: str) -> str:
    for kind in ("scalar", "checked", "vector"):
        if field in field_names(group, kind):
            return kind
    raise ValueError(_no_interaction_field(type(group.prms).__name__, field,
                                           {k: field_names(group, k)
                                            for k in ("scalar", "checked", "vector")}))


def _no_interaction_field(law: str, field: str, table: dict) -> str:
    have = [n for k in ("scalar", "checked", "vector") for n in table.get(k, [])]
    return (f"field {field!r} is not an interaction field of {law} (its fields: "
            f"{', '.join(have) or 'none'})")


def _all_particle_fields() -> list[str]:
    return list(fields.SCALAR_FIELDS) + list(fields.VECTOR_FIELDS)


def _all_interaction_fields() -> set[str]:
    return {n for t in interaction_field_table().values() for names in t.values() for n in names}


def check_record(entry: dict) -> Record:
    """A ``[record]`` entry ({name, field, every?, group?, walls? (or wall), tag?, mask?,
    format?}) checked and normalised; ValueError (one line, without the entry's name: the
    caller adds where)."""
    extra = [k for k in entry if k not in ("name", *KEYS)]
    if extra:
        raise ValueError(f"unknown key {extra[0]!r} (valid: field, every, group, walls, tag, "
                         f"mask, format)")
    name = entry.get("name")
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ValueError(f"the series name must start with a letter and hold only letters, "
                         f"digits, '_', '.' and '-', got {name!r}")
    field = entry.get("field")
    if not isinstance(field, str) or not field:
        raise ValueError(f"field must be an ESyS field name, got {field!r}")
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
    kind = "wall" if walls else "interaction" if group is not None else "particle"
    if kind == "wall" and field not in WALL_FIELDS:
        raise ValueError(f"field must be one of the wall fields {', '.join(WALL_FIELDS)}, got "
                         f"{field!r}")
    if kind == "particle" and field not in _all_particle_fields():
        hint = ""
        if field in WALL_FIELDS:
            hint = "; a wall field needs walls = [\"<wall name>\", ...]"
        elif field in _all_interaction_fields():
            hint = "; an interaction field needs group = \"<interaction group name>\""
        elif field in fields.MISSING_FIELDS:
            hint = f" ({fields.MISSING_FIELDS[field]})"
        raise ValueError(f"field must be one of the particle fields "
                         f"{', '.join(_all_particle_fields())}, got {field!r}{hint}")
    if kind == "interaction" and field not in _all_interaction_fields():
        raise ValueError(f"field {field!r} is no law's interaction field (fields: "
                         f"{', '.join(sorted(_all_interaction_fields()))})")
    every = entry.get("every")
    if every is not None and (not _int(every) or every < 1):
        raise ValueError(f"every must be an integer >= 1 (steps), got {every!r}")
    tag, mask = entry.get("tag"), entry.get("mask", -1)
    if kind == "wall" and ("tag" in entry or "mask" in entry):
        raise ValueError("wall fields take no tag or mask")
    if tag is not None and not _int(tag):
        raise ValueError(f"tag must be an integer (the particle tag), got {tag!r}")
    if not _int(mask):
        raise ValueError(f"mask must be an integer (bits of the tag compared; -1: all), got "
                         f"{mask!r}")
    if "mask" in entry and tag is None:
        raise ValueError("mask needs tag")
    fmt = entry.get("format", "SUM")
    if kind == "wall" and "format" in entry:
        raise ValueError("wall fields have no format (3 values per wall)")
    valid = FORMATS if kind == "particle" else ("SUM",)
    if fmt not in valid:
        raise ValueError(f"format must be one of {', '.join(valid)} for {kind} fields, got "
                         f"{fmt!r}")
    return Record(name, field, every, group, tuple(walls), tag, mask, fmt)


def check_target(rec: Record, particle_type: str, law: str | None = None) -> None:
    """ValueError (one line) unless the particle field exists for ``particle_type`` or the
    interaction field for ``law`` (an ESyS parameter-class name)."""
    if rec.kind == "particle":
        msg = fields.field_error(rec.field, rec.field in fields.VECTOR_FIELDS, particle_type,
                                 "field")
        if msg:
            raise ValueError(msg)
    elif rec.kind == "interaction" and law is not None:
        table = interaction_field_table().get(law, {})
        if not any(rec.field in names for names in table.values()):
            raise ValueError(_no_interaction_field(law, rec.field, table))


def add_records(sim, records, total_steps: int, default_every: int) -> None:
    """Savers for the record entries (dicts as :meth:`Record.as_dict` gives, or Records; an
    entry without ``every`` saves every ``default_every`` steps) that ``sim`` does not have
    yet (a simulation from a checkpoint has them already). ValueError (one line) for a group,
    wall or field the simulation does not have."""
    have = {s.name for s in sim.savers}
    for r in records:
        rec = r if isinstance(r, Record) else check_record(r)
        if rec.name in have:
            continue
        for w in rec.walls:
            sim.wall(w)
        if rec.kind == "particle":
            check_target(rec, fields.particle_type(sim))
        try:
            spec = rec.spec(sim)
        except ValueError as exc:
            raise ValueError(f"record {rec.name}: {exc}") from None
        every = rec.every if rec.every is not None else int(default_every)
        sim.savers.append(Saver(rec.name, spec, Schedule(0, int(total_steps), every), None))
        have.add(rec.name)
