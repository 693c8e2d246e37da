"""Shared pieces of the laws: the step context and parameter validation helpers."""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass


@dataclass(frozen=True)
class Context:
    """What a law needs to know about the simulation besides the particles."""

    dt: float
    two_d: bool
    periodic_x: bool
    lx: float


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def check_finite(law: str, name: str, value) -> float:
    if not _is_number(value) or not math.isfinite(value):
        raise ValueError(f"{law}: {name} must be a finite number, got {value!r}")
    return float(value)


def check_poisson(law: str, name: str, value) -> float:
    """A Poisson's ratio: finite, in (-1, 0.5)."""
    nu = check_finite(law, name, value)
    if not -1.0 < nu < 0.5:
        raise ValueError(f"{law}: {name} must be in (-1, 0.5), got {value!r}")
    return nu


def check_positive(law: str, name: str, value) -> float:
    v = check_finite(law, name, value)
    if not v > 0:
        raise ValueError(f"{law}: {name} must be > 0, got {value!r}")
    return v


def check_nonneg(law: str, name: str, value) -> float:
    v = check_finite(law, name, value)
    if v < 0:
        raise ValueError(f"{law}: {name} must be >= 0, got {value!r}")
    return v


def check_name(law: str, value) -> str:
    if not isinstance(value, str) or not value:
        raise ValueError(f"{law}: name must be a non-empty string, got {value!r}")
    return value


def check_bool(law: str, name: str, value) -> bool:
    if isinstance(value, bool) or (isinstance(value, numbers.Integral) and value in (0, 1)):
        return bool(value)
    raise ValueError(f"{law}: {name} must be True or False, got {value!r}")
