"""Laws a scenario lets its users choose by ESyS name.

A scenario declares its replaceable laws in ``LAWS`` (role -> :class:`LawSlot`), e.g. the
hopper's particle-particle contact::

    LAWS = {"friction": LawSlot("friction", "pair", "NRotFrictionPrms", group="friction")}

and builds the role's group with ``slot.make(p, default)``. An experiment then chooses any
registered law of the same category (engine/laws/registry.py) and gives its parameters under
their ESyS names::

    [parameters]
    "friction.law" = "HertzMindlin"        # or "HertzMindlinPrms"
    "friction.youngsModulus" = 1.0e6
    "friction.poissonsRatio" = 0.25
    "friction.dynamicMu" = 0.6

The scenario fills in what it owns (the group's name, a bond law's tag); every other parameter
without a default in the law must be given. Without ``<role>.law`` the scenario's own law is
used with the scenario's own parameters (``friction.normal_k``, ...), and nothing is added to
the resolved parameters, so the identity (hash) of existing jobs does not change. Everything is
checked when a point is resolved, by building the law's parameter record, so a bad value gets
the record's own one-line error prefixed by the key.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from engine.laws import LAWS

#: parameters naming another object (a wall, a mesh): such laws are not particle-pair laws
_REFERS = {"wallName", "meshName"}


def _canonical(name: str) -> str:
    return name if name.endswith("Prms") else name + "Prms"


@dataclass(frozen=True)
class LawSlot:
    """One replaceable law of a scenario: the ``role`` (the key prefix, e.g. "friction"), the
    registry ``category`` a replacement must have, the ESyS name of the scenario's own law,
    the interaction-group name it gets, what the scenario fixes itself (``fixed``: ESyS
    parameter -> value, e.g. {"tag": 1}) and whether the scenario's particles rotate."""

    role: str
    category: str
    default: str
    group: str
    fixed: dict = field(default_factory=dict)
    rotational: bool = False

    @property
    def law_key(self) -> str:
        return f"{self.role}.law"

    def _fits(self, rec) -> bool:
        names = {f.name for f in dataclasses.fields(rec.prms)}
        return rec.category == self.category and not names & _REFERS

    def choices(self) -> list[str]:
        """ESyS names of the laws this role can take."""
        return [n for n, rec in LAWS.items() if self._fits(rec)
                and (self.rotational or not rec.rotational_only)]

    def owns(self, name: str, schema: dict) -> bool:
        """Whether ``name`` is one of this role's law keys (``<role>.law``, or ``<role>.<P>``
        with P a parameter of one of the laws it can take) rather than a parameter of the
        scenario's schema (a misspelt key is neither)."""
        if not name.startswith(self.role + ".") or name in schema:
            return False
        rest = name[len(self.role) + 1:]
        return rest == "law" or any(rest in {f.name for f in self._fields(law)}
                                    for law in self.choices())

    def check_value(self, name: str, value):
        """A single value given for one of this role's keys (the whole choice is checked by
        :meth:`check_point`)."""
        if name == self.law_key:
            if not isinstance(value, str):
                raise ValueError(f"{name} must be the ESyS name of a law (one of "
                                 f"{', '.join(self.choices())}), got {value!r}")
            law = _canonical(value)
            rec = LAWS.get(law)
            if rec is not None and self._fits(rec) and rec.rotational_only:
                raise ValueError(f"{name} = {value!r} needs rotating particles (RotSphere); "
                                 f"this scenario's are NRotSpheres (choose one of "
                                 f"{', '.join(self.choices())})")
            if law not in self.choices():
                raise ValueError(f"{name} must be one of {', '.join(self.choices())}, got "
                                 f"{value!r}")
            return law
        ok = (bool, int, float, str)
        if not (isinstance(value, ok) or (isinstance(value, list)
                                          and all(isinstance(v, ok) for v in value))):
            raise ValueError(f"{name} must be a number, a boolean, a string or a list of them, "
                             f"got {value!r}")
        return value

    def given(self, params: dict) -> dict:
        """{ESyS parameter: value} of the chosen law in a point's parameters."""
        law = params.get(self.law_key)
        if law is None:
            return {}
        names = {f.name for f in self._fields(law)}
        n = len(self.role) + 1
        return {k[n:]: v for k, v in params.items()
                if k.startswith(self.role + ".") and k[n:] in names}

    def _fields(self, law: str):
        return [f for f in dataclasses.fields(LAWS[law].prms) if f.name != "name"]

    def check_point(self, params: dict, overrides: dict, schema: dict) -> None:
        """The law choice of one resolved point, checked as a whole (ValueError, one line)."""
        mine = {k: v for k, v in overrides.items() if self.owns(k, schema)}
        law = params.get(self.law_key)
        if law is None:
            if mine:
                key = next(iter(mine))
                own = ", ".join(k for k in schema if k.startswith(self.role + "."))
                raise ValueError(f"{key} needs {self.law_key} (the ESyS name of the law it "
                                 f"belongs to); the scenario's own {self.default} takes "
                                 f"{own}")
            return
        own = [k for k in overrides if k in schema and k.startswith(self.role + ".")]
        if own:
            raise ValueError(f"{own[0]} is a parameter of the scenario's own {self.default}; "
                             f"with {self.law_key} = {law!r} give that law's ESyS parameters "
                             f"instead ({self._describe(law)})")
        fields = {f.name: f for f in self._fields(law)}
        prefix = self.role + "."
        for k in mine:
            p = k[len(prefix):]
            if k != self.law_key and (p not in fields or p in self.fixed):
                why = "is set by the scenario" if p in self.fixed else "is not a parameter"
                raise ValueError(f"{k}: {p} {why} of {law} (give: {self._describe(law)})")
        self.build(params)

    def _describe(self, law: str) -> str:
        out = []
        for f in self._fields(law):
            if f.name in self.fixed:
                continue
            req = (f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING)
            out.append(f"{self.role}.{f.name}" + ("" if req else f" (default {f.default!r})"))
        return ", ".join(out)

    def build(self, params: dict):
        """The chosen law's parameter record for a resolved point (ValueError, one line)."""
        law = params[self.law_key]
        cls = LAWS[law].prms
        names = {f.name for f in self._fields(law)}
        kwargs = {k: v for k, v in self.fixed.items() if k in names}
        kwargs.update({k: v for k, v in self.given(params).items() if k in names})
        missing = [f.name for f in self._fields(law) if f.name not in kwargs
                   and f.default is dataclasses.MISSING
                   and f.default_factory is dataclasses.MISSING]
        if missing:
            raise ValueError(f"{self.law_key} = {law!r} needs "
                             f"{', '.join(self.role + '.' + m for m in missing)}")
        try:
            return cls(name=self.group, **kwargs)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{self.law_key} = {law!r}: {exc}".splitlines()[0]) from None

    def make(self, params: dict, default):
        """The role's law for a resolved point: the chosen one, or ``default()`` (the
        scenario's own, built from its own parameters)."""
        if self.law_key in params:
            return self.build(params)
        return default()
