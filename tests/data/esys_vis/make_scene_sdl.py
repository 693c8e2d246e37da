"""Record the POV-Ray scene text ESyS-Particle 2.3.5's esys.lsm.vis.povray writes for a scene
with modifiers (Pigment with transmit, Finish), a grey background and a zoomed, moved camera,
into scene_modifiers.pov, for tests/test_esys_vis.py. Nothing is rendered (no povray, no MPI).

    /usr/bin/python3 tests/data/esys_vis/make_scene_sdl.py > tests/data/esys_vis/scene_modifiers.pov

(The povray package comes from the 2.3.5 source tree, as in esys_run_with_vis.py.)
"""
import io
import sys
import types

import esys.lsm
import esys.lsm.util
from esys.lsm.util import Vec3

SRC = "/tmp/esrc/src/esys-particle-2.3.5+dfsg2/Python/esys/lsm/vis"
vis = types.ModuleType("esys.lsm.vis")
vis.__path__ = ["/usr/lib/python3/dist-packages/esys/lsm/vis", SRC]
sys.modules["esys.lsm.vis"] = vis
esys.lsm.vis = vis
import esys.lsm.vis.povray as povray  # noqa: E402

scene = povray.Scene()
scene.setBackground(povray.Colors.Gray50)
a = povray.Sphere(Vec3(1.25, -0.5, 2.0), 0.75)
a.apply(povray.Colors.Red)
a.apply(povray.Finish())
b = povray.Sphere(Vec3(-3.0, 1.0 / 3.0, 0.1), 1.2)
b.apply([povray.Pigment(povray.Colors.SkyBlue, transmit=0.3), povray.Finish(ambient=0.3)])
scene.add(a)
scene.add(b)
cam = scene.getCamera()
cam.setPosn(Vec3(10, 5, 20))
cam.setLookAt(Vec3(0, 0.5, 0))
cam.setZoom(0.25)
renderer = scene.getRenderer()
renderer.setSize([640, 480])
buf = io.StringIO()
renderer.writeSdl(buf, scene.objectList)
sys.stdout.write(buf.getvalue())
