"""Run an ESyS-Particle Python script on the dembatch engine (on N ranks when launched with
``mpiexec -n N dembatch esys script.py``: every rank runs the script, rank 0 prints and writes).

The ``esys`` package is provided as modules aliased into ``sys.modules`` for the duration of the
run: ``esys.lsm`` (engine.compat.lsm), ``esys.lsm.util`` (engine.compat.util) and
``esys.lsm.geometry`` (engine.compat.geometry), ``esys.lsm.vis`` with its packages core, povray
and vtk (engine.compat.vis), with ESyS's own aliases of them
(``esys.lsm.LsmPy``, ``esys.lsm.util.FoundationPy``, ``esys.lsm.geometry.GeometryPy``). As in
ESyS, geometry also has util's names, and util the modules it imports (os, sys, subprocess,
threading, esys). Each ESyS name of the table engine/compat/names.py that a module does not
define is a stand-in there that raises ``UnsupportedEsysCall`` with the reason when used. Any
other ``esys.*`` import fails with an ``UnsupportedEsysCall`` naming the module.
"""
from __future__ import annotations

import importlib.abc
import importlib.machinery
import os
import runpy
import subprocess
import sys
import threading
import types

from engine.compat import is_stub, stub, unsupported
from engine.compat.names import in_section

ALIASES = {
    "esys.lsm": "engine.compat.lsm",
    "esys.lsm.util": "engine.compat.util",
    "esys.lsm.geometry": "engine.compat.geometry",
}
#: ESyS's names of its compiled extension modules, each the same namespace as its package
EXTENSION_ALIASES = {
    "esys.lsm.LsmPy": "esys.lsm",
    "esys.lsm.util.FoundationPy": "esys.lsm.util",
    "esys.lsm.geometry.GeometryPy": "esys.lsm.geometry",
}
#: ESyS's pure-Python submodules of esys.lsm.geometry (module objects of engine.compat.geometry)
SUBMODULES = ("SingleParticleGrainGen", "SphericalGrainGen")
#: stdlib modules esys.lsm.util (and so esys.lsm.geometry) has as names
_UTIL_MODULES = {"os": os, "sys": sys, "subprocess": subprocess, "threading": threading}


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


def _alias_module(alias: str, real: str) -> types.ModuleType:
    """A package-like copy of the real module (so "import esys.lsm.vis" reaches the finder),
    without the real module's own stand-ins (its ``UNSUPPORTED_NAMES``: the table of
    engine/compat/names.py is the one list)."""
    module = __import__(real, fromlist=["*"])
    mod = types.ModuleType(alias, module.__doc__)
    own_stubs = set(getattr(module, "UNSUPPORTED_NAMES", ()))
    mod.__dict__.update({k: v for k, v in module.__dict__.items()
                         if k not in ("__name__", "__spec__", "__loader__", "__path__")
                         and not (k in own_stubs and not is_stub(v))})
    mod.__path__ = []
    return mod


def esys_modules() -> dict[str, types.ModuleType]:
    """The modules a script sees as ``esys``, ``esys.lsm``, ... (new objects each call)."""
    esys = types.ModuleType("esys")
    esys.__path__ = []
    mods = {"esys": esys}
    for alias, real in ALIASES.items():
        mods[alias] = _alias_module(alias, real)
    lsm, util, geometry = (mods[a] for a in ALIASES)
    esys.lsm = lsm
    lsm.util = util
    lsm.geometry = geometry
    util.__dict__.update({k: v for k, v in _UTIL_MODULES.items() if k not in util.__dict__})
    util.__dict__.setdefault("esys", esys)
    for alias, target in EXTENSION_ALIASES.items():
        mods[alias] = mods[target]
        setattr(mods[target], alias.rsplit(".", 1)[1], mods[target])
    # ESyS's Python submodules of geometry (``from esys.lsm.geometry.SingleParticleGrainGen
    # import SingleParticleGrainGen``): geometry's module objects of those names
    for name in SUBMODULES:
        mods[f"esys.lsm.geometry.{name}"] = geometry.__dict__[name]
    # ESyS's geometry module re-exports esys.lsm.util
    for k, v in list(util.__dict__.items()):
        if not k.startswith("_") and k not in geometry.__dict__ and k != "annotations":
            geometry.__dict__[k] = v
    # the table's stand-ins for every listed name a module does not define
    for section in ("esys.lsm", "esys.lsm.util", "esys.lsm.geometry"):
        mod = mods[section]
        for name in in_section(section):
            if name not in mod.__dict__:
                mod.__dict__[name] = stub(f"{section}.{name}")
        if section == "esys.lsm.util":     # geometry has util's stand-ins too
            for name in in_section(section):
                geometry.__dict__.setdefault(name, mod.__dict__[name])
    # esys.lsm.vis (core, povray, vtk): engine/compat/vis.py
    from engine.compat.vis import vis_modules
    mods.update(vis_modules())
    lsm.vis = mods["esys.lsm.vis"]      # "import esys.lsm.vis" then esys.lsm.vis.povray...
    # "from esys.lsm import *" also gives ESyS's module names
    lsm.__all__ = [*lsm.__dict__.get("__all__", ()), "LsmPy", "geometry", "util"]
    return mods


def install_esys_modules() -> dict:
    """Alias the esys modules; returns what was in sys.modules before, for restore."""
    mods = esys_modules()
    saved = {k: sys.modules.get(k) for k in mods}
    sys.modules.update(mods)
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
    old_env = os.environ.get("DEMBATCH_ESYS_SCRIPT")
    os.environ["DEMBATCH_ESYS_SCRIPT"] = path       # where notes point (engine/compat/lsm.py)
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
        if old_env is None:
            os.environ.pop("DEMBATCH_ESYS_SCRIPT", None)
        else:
            os.environ["DEMBATCH_ESYS_SCRIPT"] = old_env
        restore_modules(saved)
