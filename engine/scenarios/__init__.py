"""Standard scenarios. Each is one module with three things side by side: ``SCHEMA`` (its
parameters with defaults — the tutorial's values — types and ranges, dotted names),
``build(params) -> Simulation`` (savers included, without sinks) and ``SERIES`` (what it
records)."""
from __future__ import annotations

from engine.scenarios import hopper, shearcell, ucs
from engine.scenarios.schema import Param

SCENARIOS = {"ucs": ucs, "shearcell": shearcell, "hopper": hopper}

__all__ = ["SCENARIOS", "Param", "resolve"]


def resolve(scenario: str, overrides: dict) -> dict:
    """Defaults of ``scenario`` updated with ``overrides`` (dotted names), validated."""
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r} (known: {', '.join(SCENARIOS)})")
    schema = SCENARIOS[scenario].SCHEMA
    out = {k: p.default for k, p in schema.items()}
    for k, v in overrides.items():
        if k not in schema:
            raise ValueError(f"unknown parameter {k!r} for scenario {scenario!r}")
        out[k] = schema[k].check(k, v)
    SCENARIOS[scenario].check(out)
    return out
