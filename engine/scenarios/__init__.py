"""Standard scenarios. Each is one module with three things side by side: ``SCHEMA`` (its
parameters with defaults — the tutorial's values — types and ranges, dotted names),
``build(params) -> Simulation`` (savers included, without sinks) and ``SERIES`` (what it
records); optionally ``LAWS`` (role -> engine.scenarios.laws.LawSlot), the laws users may
replace by ESyS name (``"friction.law" = "HertzMindlin"`` and the law's own parameters)."""
from __future__ import annotations

from engine.scenarios import hopper, shearcell, ucs
from engine.scenarios.schema import Param

SCENARIOS = {"ucs": ucs, "shearcell": shearcell, "hopper": hopper}

__all__ = ["SCENARIOS", "Param", "law_slot", "resolve"]


def law_slot(scenario: str, name: str):
    """The LawSlot of ``scenario`` that parameter ``name`` belongs to (``<role>.law`` or
    ``<role>.<ESyS parameter>`` of a replaceable law), or None."""
    mod = SCENARIOS[scenario]
    for slot in getattr(mod, "LAWS", {}).values():
        if slot.owns(name, mod.SCHEMA):
            return slot
    return None


def resolve(scenario: str, overrides: dict) -> dict:
    """Defaults of ``scenario`` updated with ``overrides`` (dotted names), validated."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r} (known: {', '.join(SCENARIOS)})")
    schema = SCENARIOS[scenario].SCHEMA
    out = {k: p.default for k, p in schema.items()}
    for k, v in overrides.items():
        if k in schema:
            out[k] = schema[k].check(k, v)
        elif (slot := law_slot(scenario, k)) is not None:
            out[k] = slot.check_value(k, v)
        else:
            raise ValueError(f"unknown parameter {k!r} for scenario {scenario!r}")
    for slot in getattr(SCENARIOS[scenario], "LAWS", {}).values():
        slot.check_point(out, overrides, schema)
    SCENARIOS[scenario].check(out)
    return out
