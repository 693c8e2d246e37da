"""The ``esys.lsm.util`` namespace: Vec3, BoundingBox, BoundingSphere, Quaternion and the
default random number generator (seedDefaultRng) that ESyS's packers draw from."""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import types

import numpy as np

from engine.compat import stub
from engine.compat.vec import BoundingBox, BoundingSphere, Quaternion, Vec3

# ----------------------------------------------------------------------------------------------
# ESyS's default uniform RNG (Foundation/Rng: one process-wide boost::mt19937; seedDefaultRng
# seeds it and every packer draws from it). Here too: one mt19937 stream per script run
# (engine.geometry.fit_packer.rng_state / uniform), seeded as ESyS seeds it, that every packer
# without an explicit seed draws from and advances -- the packers draw what ESyS's draw, in
# ESyS's order, so seedDefaultRng(n) gives ESyS's packings of seed n. Unseeded, the stream
# starts from boost's default seed (5489), as ESyS's does. A new script run (a new
# esys.lsm.util module from engine.compat.script) starts afresh, as a new ESyS process does.
# ----------------------------------------------------------------------------------------------
_BOOST_DEFAULT_SEED = 5489
_RNG = {"state": None, "run": None}


def _current_run():
    return sys.modules.get("esys.lsm.util")


def _rng_state():
    run = _current_run()
    if _RNG["run"] is not run:
        _RNG.update(state=None, run=run)
    return _RNG


def seedDefaultRng(seed=1234567891):
    """ESyS seedDefaultRng(seed=1234567891): seeds the generator the packers draw from."""
    from engine.geometry.fit_packer import rng_state
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seedDefaultRng: seed must be an unsigned integer, got {seed!r}")
    _rng_state()["state"] = rng_state(int(seed) & 0xFFFFFFFF)   # ESyS takes an unsigned int


def default_stream() -> np.ndarray:
    """The default generator's state (what a packer without an explicit seed draws from; the
    packer advances it in place)."""
    from engine.geometry.fit_packer import rng_state
    st = _rng_state()
    if st["state"] is None:
        st["state"] = rng_state(_BOOST_DEFAULT_SEED)
    return st["state"]


# ESyS's helper modules and functions for its own tools (not the modelling API): stand-ins of
# the one table of unsupported names (engine/compat/names.py), which says why
# ----------------------------------------------------------------------------------------------
FileUtil, InstallInfo, OptParse, pathSearcher, process, PathSearcher, Process, ThreadedWriter, \
    getLogger = (stub(f"esys.lsm.util.{n}") for n in (
        "FileUtil", "InstallInfo", "OptParse", "pathSearcher", "process", "PathSearcher",
        "Process", "ThreadedWriter", "getLogger"))

#: ESyS's compiled module of these classes (esys.lsm.util.FoundationPy): the same classes.
FoundationPy = types.ModuleType("esys.lsm.util.FoundationPy",
                                "ESyS's compiled Foundation module: Vec3, BoundingBox, "
                                "BoundingSphere, Quaternion, seedDefaultRng.")
FoundationPy.__dict__.update(Vec3=Vec3, BoundingBox=BoundingBox, BoundingSphere=BoundingSphere,
                             Quaternion=Quaternion, seedDefaultRng=seedDefaultRng)


def __getattr__(name):
    # ``esys.lsm.util.esys``: the esys package itself, as ESyS's star imports leave it
    if name == "esys" and "esys" in sys.modules:
        return sys.modules["esys"]
    raise AttributeError(f"module 'esys.lsm.util' has no attribute {name!r}")


__all__ = ["Vec3", "BoundingBox", "BoundingSphere", "Quaternion", "seedDefaultRng",
           "FoundationPy", "FileUtil", "InstallInfo", "OptParse", "PathSearcher", "Process",
           "ThreadedWriter", "getLogger", "pathSearcher", "process", "os", "subprocess", "sys",
           "threading"]
