"""Run an ESyS-Particle Python script on the dembatch engine (on N ranks when launched with
``mpiexec -n N dembatch esys script.py``: every rank runs the script, rank 0 prints and writes).

The ``esys`` package is provided as modules aliased into ``sys.modules`` for the duration of the
run: ``esys.lsm`` (engine.compat.lsm), ``esys.lsm.util`` (engine.compat.util) and
``esys.lsm.geometry`` (engine.compat.geometry). Any other ``esys.*`` import fails with an
``UnsupportedEsysCall`` naming the module.
"""
from __future__ import annotations

import importlib.abc
import importlib.machinery
import os
import runpy
import sys
import types

from engine.compat import unsupported

ALIASES = {
    "esys.lsm": "engine.compat.lsm",
    "esys.lsm.util": "engine.compat.util",
    "esys.lsm.geometry": "engine.compat.geometry",
}


class _UnsupportedEsysFinder(importlib.abc.MetaPathFinder):
    """Turns an import of any other esys.* module into a one-line UnsupportedEsysCall."""

    def find_spec(self, fullname, path=None, target=None):
        if fullname == "esys" or fullname.startswith("esys."):
            if fullname not in sys.modules:
                parent = fullname.rsplit(".", 1)[0]
                if parent in ALIASES:  # "from esys.lsm.geometry import Name" of a missing name
                    raise unsupported(fullname)
                raise unsupported(f"module {fullname}")
        return None


def install_esys_modules() -> dict:
    """Alias the esys modules; returns what was in sys.modules before, for restore."""
    saved = {k: sys.modules.get(k) for k in ["esys", *ALIASES]}
    esys = types.ModuleType("esys")
    esys.__path__ = []
    sys.modules["esys"] = esys
    for alias, real in ALIASES.items():
        # a package-like copy of the real module, so "import esys.lsm.vis" reaches the finder
        mod = types.ModuleType(alias, __import__(real, fromlist=["*"]).__doc__)
        mod.__dict__.update({k: v for k, v in sys.modules[real].__dict__.items()
                             if k not in ("__name__", "__spec__", "__loader__", "__path__")})
        mod.__path__ = []
        sys.modules[alias] = mod
    esys.lsm = sys.modules["esys.lsm"]
    esys.lsm.util = sys.modules["esys.lsm.util"]
    esys.lsm.geometry = sys.modules["esys.lsm.geometry"]
    finder = _UnsupportedEsysFinder()
    sys.meta_path.insert(0, finder)
    saved["__finder__"] = finder
    return saved


def restore_modules(saved: dict) -> None:
    finder = saved.pop("__finder__", None)
    if finder in sys.meta_path:
        sys.meta_path.remove(finder)
    for k, v in saved.items():
        if v is None:
            sys.modules.pop(k, None)
        else:
            sys.modules[k] = v


def run_script(path: str, argv: list[str] | None = None) -> None:
    """Execute an ESyS script as __main__, with its directory first on sys.path (so helper
    modules such as WallLoader.py next to it import) and the cwd unchanged."""
    path = os.path.abspath(path)
    saved = install_esys_modules()
    old_path = list(sys.path)
    old_argv = list(sys.argv)
    sys.path.insert(0, os.path.dirname(path))
    sys.argv = [path, *(argv or [])]
    from engine.parallel.comm import world_rank
    quiet = world_rank() != 0       # under mpiexec -n N the script's prints come from rank 0
    old_stdout = sys.stdout
    if quiet:
        sys.stdout = open(os.devnull, "w")
    try:
        runpy.run_path(path, run_name="__main__")
    finally:
        if quiet:
            sys.stdout.close()
            sys.stdout = old_stdout
        sys.path[:] = old_path
        sys.argv = old_argv
        restore_modules(saved)
