"""Interaction laws, one law (or law family) per file, with ESyS-Particle's names and parameters.

Every law file holds a parameter record that validates on construction (``ValueError`` naming the
parameter), a numba kernel, and registers the record once with ``@law(...)``
(engine/laws/registry.py says what a registration declares). Importing this package imports
every module in it, so a new law is one new file here: nothing else names it. Every registered
record is an attribute of this package (``engine.laws.NRotFrictionPrms``).

Pair laws act on the pairs of the shared Verlet list and keep any per-pair history in arrays
parallel to it (rows are carried across rebuilds by particle ids; engine/pairs.py); bond laws on
the bonds of a tag (engine/bonds.py); wall laws on a wall's candidate particles; body laws
(gravity) and damping on every particle.
"""
import importlib
import pkgutil

from engine.laws.base import Context, check_finite, check_nonneg, check_positive
from engine.laws.registry import CATEGORIES, LAWS, Law, law, law_of, prms_classes

#: modules of this package that hold no law
_SUPPORT = {"base", "registry", "pairwise"}

for _module in sorted(m.name for m in pkgutil.iter_modules(__path__)):
    if _module not in _SUPPORT:
        importlib.import_module(f"{__name__}.{_module}")

globals().update(prms_classes())

__all__ = ["CATEGORIES", "Context", "LAWS", "Law", "check_finite", "check_nonneg",
           "check_positive", "law", "law_of", "prms_classes", *prms_classes()]
