"""Run a tutorial vis script in ESyS-Particle 2.3.5 (Debian) with ESyS's own esys.lsm.vis.povray.

Debian's esys-particle package ships esys.lsm.vis.core and .vtk but not .povray (its build found no
povray), and its esys.lsm.vis/__init__.py imports .vtk, which fails without Kitware's vtk module.
This harness puts the povray package of the 2.3.5 source tree beside Debian's core, then runs the
script named by $REF_SCRIPT unchanged:

    cd <dir with the script> && REF_SCRIPT=bingle_vis.py PATH=<dir with a recording povray>:$PATH \
      timeout 900 mpirun.openmpi --allow-run-as-root -x PATH -x REF_SCRIPT --oversubscribe -np 2 \
      esysparticle esys_run_with_vis.py

(the recording povray was a shell script appending its arguments to a file, copying the +I scene
file, then exec'ing /usr/bin/povray: ESyS deletes its temporary scene file after rendering).
"""
import os
import sys
import types

import esys.lsm
import esys.lsm.util  # noqa: F401

SRC = "/tmp/esrc/src/esys-particle-2.3.5+dfsg2/Python/esys/lsm/vis"
vis = types.ModuleType("esys.lsm.vis")
vis.__path__ = ["/usr/lib/python3/dist-packages/esys/lsm/vis", SRC]
sys.modules["esys.lsm.vis"] = vis
esys.lsm.vis = vis
import esys.lsm.vis.core as core  # noqa: E402
import esys.lsm.vis.povray as povray  # noqa: E402

vis.core = core
vis.povray = povray
script = os.environ["REF_SCRIPT"]
sys.path.insert(0, os.getcwd())
sys.argv = [script]
exec(compile(open(script).read(), script, "exec"), {"__name__": "__main__"})
