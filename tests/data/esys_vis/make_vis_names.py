"""Record the public classes and functions of ESyS-Particle 2.3.5's esys.lsm.vis packages
(core, povray, vtk) into vis_names.json, for tests/test_esys_vis.py.

Run with Debian's interpreter: /usr/bin/python3 tests/data/esys_vis/make_vis_names.py >
tests/data/esys_vis/vis_names.json. Debian ships core and vtk (not povray: see
esys_run_with_vis.py, whose path trick this repeats for the source tree's povray package); ESyS's
vtk package imports Kitware's vtk, absent there, so a stand-in module answers its attribute
look-ups (only names are recorded; nothing is rendered). Recorded: what each package defines
itself (classes and functions whose module is under esys.lsm.vis), not what its star imports
drag in (os, string, Vec3, ...).
"""
import json
import sys
import types

import esys.lsm
import esys.lsm.util  # noqa: F401


class _Anything(types.ModuleType):
    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return type(name, (), {})


sys.modules["vtk"] = _Anything("vtk")
SRC = "/tmp/esrc/src/esys-particle-2.3.5+dfsg2/Python/esys/lsm/vis"
vis = types.ModuleType("esys.lsm.vis")
vis.__path__ = ["/usr/lib/python3/dist-packages/esys/lsm/vis", SRC]
sys.modules["esys.lsm.vis"] = vis
esys.lsm.vis = vis
out = {"source": "ESyS-Particle 2.3.5: Debian's esys.lsm.vis.core and .vtk, the source tree's "
                 ".povray (" + sys.version.split()[0] + ")"}
for pkg in ("core", "povray", "vtk"):
    mod = __import__("esys.lsm.vis." + pkg, fromlist=["*"])
    names = {}
    for n in sorted(dir(mod)):
        obj = getattr(mod, n)
        if n.startswith("_") or not callable(obj) or isinstance(obj, types.ModuleType):
            continue
        if not str(getattr(obj, "__module__", "")).startswith("esys.lsm.vis"):
            continue
        names[n] = "class" if isinstance(obj, type) else "function"
    out["esys.lsm.vis." + pkg] = names
json.dump(out, sys.stdout, indent=1, sort_keys=True)
sys.stdout.write("\n")
