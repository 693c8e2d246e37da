"""The ``esys.lsm.util`` namespace: Vec3, BoundingBox, BoundingSphere, Quaternion and the
default random number generator (seedDefaultRng) that ESyS's packers draw from."""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import types

import numpy as np

from engine.compat import unsupported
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


# ----------------------------------------------------------------------------------------------
# ESyS's helper modules that are not part of the modelling API
# ----------------------------------------------------------------------------------------------
_HELPER_WHY = ("an ESyS helper for launching processes, parsing options and finding files, "
               "not part of the modelling API")


class _UnsupportedModule(types.ModuleType):
    """A module name ESyS has that dembatch does not provide: any use raises."""

    def __init__(self, name, why):
        super().__init__(name)
        self.__dict__["_why"] = why

    def __getattr__(self, attr):
        if attr.startswith("__"):
            raise AttributeError(attr)
        raise unsupported(f"{self.__name__}.{attr}", self.__dict__["_why"])

    def __call__(self, *a, **k):
        raise unsupported(self.__name__, self.__dict__["_why"])


def _stub(qualname, why):
    def f(*a, **k):
        raise unsupported(qualname, why)
    f.__name__ = qualname.rsplit(".", 1)[-1]
    f.__doc__ = f"Not supported by dembatch ({why})."
    return f


FileUtil = _UnsupportedModule("esys.lsm.util.FileUtil", _HELPER_WHY)
InstallInfo = _UnsupportedModule("esys.lsm.util.InstallInfo", _HELPER_WHY)
OptParse = _UnsupportedModule("esys.lsm.util.OptParse", _HELPER_WHY)
pathSearcher = _UnsupportedModule("esys.lsm.util.pathSearcher", _HELPER_WHY)
process = _UnsupportedModule("esys.lsm.util.process", _HELPER_WHY)
PathSearcher = _stub("esys.lsm.util.PathSearcher", _HELPER_WHY)
Process = _stub("esys.lsm.util.Process", _HELPER_WHY)
ThreadedWriter = _stub("esys.lsm.util.ThreadedWriter", _HELPER_WHY)
getLogger = _stub("esys.lsm.util.getLogger", _HELPER_WHY)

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
