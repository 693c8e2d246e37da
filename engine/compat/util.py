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
# ESyS's default uniform RNG (Foundation/Rng: one process-wide generator; seedDefaultRng seeds
# it and every packer draws from it). Here each packer's generate() takes one 63-bit seed from
# this stream for its own generator: a script gives the same packings every run, and
# seedDefaultRng(n) makes what follows depend on n alone. Unseeded, the stream hands out
# 0, 1, 2, ... (so a script's first RandomBoxPacker packs as dembatch's seed=0 always has).
# A new script run (a new esys.lsm.util module from engine.compat.script) starts afresh, as a
# new ESyS process does.
# ----------------------------------------------------------------------------------------------
_RNG = {"seed": None, "count": 0, "run": None}


def _current_run():
    return sys.modules.get("esys.lsm.util")


def _rng_state():
    run = _current_run()
    if _RNG["run"] is not run:
        _RNG.update(seed=None, count=0, run=run)
    return _RNG


def seedDefaultRng(seed=1234567891):
    """ESyS seedDefaultRng(seed=1234567891): seeds the generator the packers draw from."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seedDefaultRng: seed must be an unsigned integer, got {seed!r}")
    st = _rng_state()
    st["seed"] = int(seed) & 0xFFFFFFFF       # ESyS takes an unsigned int
    st["count"] = 0


def next_packer_seed() -> int:
    """The next seed of the default stream (what a packer without an explicit seed uses)."""
    st = _rng_state()
    k = st["count"]
    st["count"] = k + 1
    if st["seed"] is None:
        return k
    words = np.random.SeedSequence([st["seed"], k]).generate_state(2, np.uint32)
    return (int(words[0]) << 31) ^ int(words[1])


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
