"""The registry of interaction laws: one record per ESyS parameter class, made where the class is
defined, read by everything else (the simulation, checkpoints, savers, the MPI engine and the
``esys.lsm`` compat layer).

A law file registers its parameter record with one line::

    @law("pair", history=("shear_x", "shear_y", "shear_z"), count="touching")
    @dataclass(frozen=True)
    class NRotFrictionPrms: ...

What a record declares:

category         where the group's forces come in the force pass, in ESyS's order:
                 "wall" (planar walls, then sphere bodies: order=1), "body" (gravity,
                 buoyancy), "pair" (unbonded pair laws, triangle meshes), "bond" (bonded pair
                 laws), "damping"
group            how its interaction group is built: ``group(prms, sim) -> group``. Default by
                 category: "pair" -> engine.pairs.PairGroup (the shared Verlet list, one
                 history row per pair, carried across rebuilds by particle ids), "bond" ->
                 engine.bonds.BondGroup (the connections of ``prms.tag``), "body" and
                 "damping" -> the parameter record itself (it has ``apply(particles, ctx)``)
history          names of the per-pair history columns of a pair law (its width is their
                 number; () for none)
keep             how many leading history columns the law itself reads from step to step
                 (None: all); the others only serve the interaction field savers, and a
                 group keeps them only while a saver asks for its fields
                 (PairGroup.enable_fields), so that the step does not pay for them; the law's
                 ``init_history`` (if any) may set only those further columns
rotational_only  needs rotating particles (particleType="RotSphere" or "RotThermalSphere")
particle_type    needs exactly this particleType (e.g. "RotThermalSphere"; None: any)
count            what the field saver's "count" counts in this group: "bonds", "interactions"
                 (the Verlet pairs of the group), "touching" (pairs in contact) or None (the
                 field does not exist for this group)
single           at most one group of this law in a simulation (ESyS silently ignores a second)
order            order within the category before the group name (ESyS runs LinDamping before
                 RotDamping whatever their names)
fields           the per-interaction fields ESyS's interaction field savers read from the law's
                 interactions (engine/laws/fields.py: ``Fields(scalar=..., vector=...,
                 checked=..., position=...)``), or None (then only "count", as ``count`` says)

A group (see engine/pairs.py for the protocol) names its per-particle slot arrays in
``slot_fields``; checkpoints store them as particle ids and the MPI engine keeps them to the
particles a rank owns.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

CATEGORIES = ("wall", "body", "pair", "bond", "damping")
COUNTS = ("bonds", "interactions", "touching", None)


@dataclass(frozen=True)
class Law:
    """What the engine knows about one interaction law (see the module docstring)."""

    prms: type
    category: str
    group: Callable | None = None
    history: tuple[str, ...] = ()
    rotational_only: bool = False
    count: str | None = None
    single: bool = False
    order: int = 0
    particle_type: str | None = None
    fields: object = None
    keep: int | None = None

    @property
    def name(self) -> str:
        """The ESyS name of the parameter record (e.g. "NRotFrictionPrms")."""
        return self.prms.__name__

    @property
    def history_width(self) -> int:
        return len(self.history)

    @property
    def lean_width(self) -> int:
        """The history columns a group has while no saver asks for its fields."""
        return self.history_width if self.keep is None else self.keep


#: ESyS parameter class name -> Law, in registration order
LAWS: dict[str, Law] = {}


def law(category: str, *, group: Callable | None = None, history: tuple[str, ...] = (),
        rotational_only: bool = False, count: str | None = None, single: bool = False,
        order: int = 0, particle_type: str | None = None, fields=None,
        keep: int | None = None):
    """Class decorator: register the parameter record it decorates (see the module docstring).
    Registering a second class of the same name replaces the first."""
    if category not in CATEGORIES:
        raise ValueError(f"law category must be one of {', '.join(CATEGORIES)}, "
                         f"got {category!r}")
    if count not in COUNTS:
        raise ValueError(f"law count must be one of {COUNTS}, got {count!r}")
    if group is None and category == "wall":
        raise ValueError("a wall law must say how its group is built (group=...)")

    def register(cls: type) -> type:
        LAWS[cls.__name__] = Law(cls, category, group, tuple(history), rotational_only, count,
                                 single, order, particle_type, fields, keep)
        return cls
    return register


def law_of(prms) -> Law:
    """The registered record of a parameter object; ValueError naming it if unknown."""
    rec = LAWS.get(type(prms).__name__)
    if rec is None or rec.prms is not type(prms):
        raise ValueError(f"unsupported interaction parameters {type(prms).__name__} (known: "
                         f"{', '.join(LAWS)})")
    return rec


def prms_classes() -> dict[str, type]:
    """ESyS name -> parameter class, of every registered law."""
    return {name: rec.prms for name, rec in LAWS.items()}
