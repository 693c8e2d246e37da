"""Scenario parameter records."""
from __future__ import annotations

import numbers
from dataclasses import dataclass


@dataclass(frozen=True)
class Param:
    """One scenario parameter: default, type (float / int), inclusive bounds, meaning."""

    default: object
    kind: type
    lo: float | None = None
    hi: float | None = None
    doc: str = ""
    lo_open: bool = False

    def check(self, name: str, value):
        """The value, converted; ValueError naming the parameter and what would be valid."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{name} must be a number ({self.kind.__name__}), got {value!r}")
        if self.kind is int:
            if not float(value).is_integer():
                raise ValueError(f"{name} must be an integer, got {value!r}")
            value = int(value)
        else:
            value = float(value)
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            op = ">" if self.lo_open else ">="
            raise ValueError(f"{name} must be {op} {self.lo:g}, got {value!r}")
        if self.hi is not None and value > self.hi:
            raise ValueError(f"{name} must be <= {self.hi:g}, got {value!r}")
        return value


