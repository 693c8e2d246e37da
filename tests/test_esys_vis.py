"""esys.lsm.vis (engine/compat/vis.py): the tutorial's snapshot scripts write their PNG images.

Recorded ESyS-Particle 2.3.5 output (tests/data/esys_vis/README.md): the POV-Ray scene and
povray arguments of bingle_vis.py's first image, and two of its images. The scripts there are
the tutorial's with 300 steps instead of 10000 (3 images).
"""
from __future__ import annotations

import json
import os
import shutil
import stat
from pathlib import Path

import numpy as np
import pytest

from engine.compat import UnsupportedEsysCall

DATA = Path(__file__).parent / "data" / "esys_vis"
TUTORIAL = Path("/work/shared/reference/esys-tutorial")
SCRIPTS = ("bingle_vis.py", "bingle_Runnable.py", "POVsnaps.py")


@pytest.fixture
def vis(monkeypatch):
    """The esys.lsm.vis modules as a script sees them, with the renderer line re-armed."""
    import engine.compat.vis as impl
    from engine.compat.script import esys_modules
    monkeypatch.setattr(impl, "_announced", set())
    return esys_modules()


def _png(path) -> np.ndarray:
    from PIL import Image
    with Image.open(path) as im:
        assert im.mode == "RGB"
        return np.asarray(im).astype(int)


def _ink(img) -> np.ndarray:
    """Pixels that are not the white background."""
    return img.sum(axis=2) < 3 * 240


def _two_sphere_scene(vis, size=(800, 600)):
    povray = vis["esys.lsm.vis.povray"]
    Vec3 = vis["esys.lsm.util"].Vec3
    scene = povray.Scene()
    for c, r in ((Vec3(-4.999, 4.999, -4.999), 1.0), (Vec3(4.999, 4.999, 4.999), 1.5)):
        s = povray.Sphere(c, r)
        s.apply(povray.Colors.Red)
        scene.add(s)
    cam = scene.getCamera()
    cam.setLookAt(Vec3(0, 0, 0))
    cam.setPosn(Vec3(0, 0, 20))
    cam.setZoom(0.1)
    return scene


def _no_povray_path(tmp_path) -> str:
    d = tmp_path / "bin-without-povray"
    d.mkdir(exist_ok=True)
    return str(d)


# ------------------------------------------------------------------ fast


def test_pov_scene_text_is_esys(vis):
    """bingle_vis.py's first scene, as ESyS 2.3.5 wrote it for povray."""
    text = _two_sphere_scene(vis).getSdl((800, 600))
    assert text == (DATA / "bingle_vis_snap_0000.pov").read_text()


def test_pov_scene_text_with_modifiers_is_esys(vis):
    """tests/data/esys_vis/make_scene_sdl.py's scene: Finish, Pigment with transmit, a grey
    background, a moved and zoomed camera, 640×480."""
    povray = vis["esys.lsm.vis.povray"]
    Vec3 = vis["esys.lsm.util"].Vec3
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
    assert scene.getSdl((640, 480)) == (DATA / "scene_modifiers.pov").read_text()


def test_povray_called_with_esys_arguments(vis, tmp_path, monkeypatch, capsys):
    """A stand-in povray on PATH records its arguments and writes the image."""
    bindir = tmp_path / "bin"
    bindir.mkdir()
    fake = bindir / "povray"
    fake.write_text(f'#!/bin/sh\necho "$@" > "{bindir}/args"\n'
                    'for a in "$@"; do case "$a" in +O*) echo png > "${a#+O}";; esac; done\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", str(bindir))
    monkeypatch.chdir(tmp_path)
    _two_sphere_scene(vis).render(offScreen=True, interactive=False,
                                  fileName="snap_0000.png", size=[800, 600])
    ours = (bindir / "args").read_text().split()
    esys = (DATA / "povray_args.txt").read_text().split()
    same = [a if not a.startswith("+I") else "+I" for a in ours]
    assert same == [a if not a.startswith("+I") else "+I" for a in esys]
    assert not os.path.exists(ours[[a[:2] for a in ours].index("+I")][2:])  # temp scene gone
    assert (tmp_path / "snap_0000.png").exists()
    assert capsys.readouterr().err.count("esys.lsm.vis: images rendered with POV-Ray") == 1


def test_povray_failure_is_one_line(vis, tmp_path, monkeypatch):
    bindir = tmp_path / "bin"
    bindir.mkdir()
    fake = bindir / "povray"
    fake.write_text('#!/bin/sh\necho "Parse Error: No objects in scene." >&2\nexit 1\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", str(bindir))
    with pytest.raises(RuntimeError, match=r"^povray failed to render .*a\.png \(exit 1\): "
                                           r"Parse Error: No objects in scene\.$"):
        _two_sphere_scene(vis).render(offScreen=True, fileName=str(tmp_path / "a.png"),
                                      size=[80, 60])


def test_fallback_renderer_without_povray(vis, tmp_path, monkeypatch, capsys):
    """PATH without povray: matplotlib's Agg draws the same view; spheres where ESyS has them."""
    monkeypatch.setenv("PATH", _no_povray_path(tmp_path))
    out = tmp_path / "snap.png"
    _two_sphere_scene(vis).render(offScreen=True, interactive=False, fileName=str(out),
                                  size=[800, 600])
    assert "images rendered with matplotlib Agg (povray is not on PATH)" in \
        capsys.readouterr().err
    ours, esys = _ink(_png(out)), _ink(_png(DATA / "esys_bingle_vis_snap_0000.png"))
    assert ours.shape == esys.shape == (600, 800)
    assert (ours ^ esys).sum() < 0.05 * esys.sum()      # the same discs, to their rims
    assert _png(out)[153, 253, 0] > 100 and _png(out)[153, 253, 1] < 50     # red centre


def test_vtk_package_without_vtk_falls_back(vis, tmp_path, monkeypatch, capsys):
    import sys
    monkeypatch.setitem(sys.modules, "vtkmodules", None)        # not importable
    vtk = vis["esys.lsm.vis.vtk"]
    scene = vtk.Scene()
    s = vtk.Sphere((1.0, 0.0, 0.0), 0.5)
    s.apply(vtk.Colors.Blue)
    scene.add(s)
    scene.getCamera().setPosn((0, 0, 10))
    scene.render(offScreen=True, interactive=False, fileName=str(tmp_path / "v.pnm"),
                 size=[64, 48])
    assert "matplotlib Agg (the vtk package is not importable)" in capsys.readouterr().err
    raw = (tmp_path / "v.pnm").read_bytes()
    assert raw.startswith(b"P6\n64 48\n255\n") and len(raw) == 13 + 64 * 48 * 3
    img = np.frombuffer(raw[13:], dtype=np.uint8).reshape(48, 64, 3).astype(int)
    assert img[24, 48, 2] > 100 and img[24, 48, 0] < 50 and img[2, 2].tolist() == [255] * 3


def test_unsupported_parts_raise_one_line(vis, tmp_path, monkeypatch):
    from engine.compat.script import install_esys_modules, restore_modules
    povray = vis["esys.lsm.vis.povray"]
    with pytest.raises(UnsupportedEsysCall) as e:
        povray.Box                                                   # noqa: B018
    assert str(e.value).startswith("esys.lsm.vis.povray.Box is not supported by dembatch: "
                                   "dembatch's esys.lsm.vis.povray has ")
    assert "Scene" in str(e.value) and "\n" not in str(e.value)
    saved = install_esys_modules()
    try:
        with pytest.raises(UnsupportedEsysCall, match="module esys.lsm.vis.mayavi"):
            exec("from esys.lsm.vis import mayavi", {})
        with pytest.raises(UnsupportedEsysCall, match="esys.lsm.vis.vtk.Cylinder"):
            exec("from esys.lsm.vis.vtk import Cylinder", {})
        ns: dict = {}
        exec("from esys.lsm.vis import povray, vtk", ns)
        assert ns["povray"].Scene is povray.Scene
        exec("import esys.lsm.vis\nscene = esys.lsm.vis.povray.Scene", ns)
        assert ns["scene"] is povray.Scene
    finally:
        restore_modules(saved)
    scene = _two_sphere_scene(vis)
    monkeypatch.setenv("PATH", _no_povray_path(tmp_path))
    with pytest.raises(ValueError, match=r"no image format for '\.jpg'; valid image formats "
                                         r"are PNG, PNM"):
        scene.render(offScreen=True, fileName=str(tmp_path / "a.jpg"), size=[8, 6])
    with pytest.raises(ValueError, match="fileName is needed"):
        scene.render(offScreen=True, size=[8, 6])
    with pytest.raises(ValueError, match="size must be"):
        scene.render(offScreen=True, fileName=str(tmp_path / "a.png"), size=[0, 6])
    with pytest.raises(UnsupportedEsysCall, match="Scene.add"):
        scene.add("a cone")
    with pytest.raises(ValueError, match="RgbColor: red must be"):
        povray.RgbColor(2, 0, 0)


def test_every_esys_vis_name_is_implemented_or_raises(vis):
    """vis_names.json: ESyS 2.3.5's classes and functions of esys.lsm.vis.core/.povray/.vtk."""
    import engine.compat.vis as impl
    names = json.loads((DATA / "vis_names.json").read_text())
    for pkg in ("core", "povray", "vtk"):
        esys = set(names[f"esys.lsm.vis.{pkg}"])
        ours = {n for n in impl._CONTENTS[pkg] if callable(impl._CONTENTS[pkg][n])}
        missing = set(impl._NOT_IMPLEMENTED[pkg])
        assert not ours & missing
        assert esys == (ours | missing) & esys, f"{pkg}: {sorted(esys - ours - missing)}"
        assert missing <= esys, f"{pkg}: not ESyS names {sorted(missing - esys)}"
        assert ours <= esys, f"{pkg}: not ESyS names {sorted(ours - esys)}"
        mod = vis[f"esys.lsm.vis.{pkg}"]
        for n in missing:
            with pytest.raises(UnsupportedEsysCall, match=f"esys.lsm.vis.{pkg}.{n} is not"):
                getattr(mod, n)
    with pytest.raises(UnsupportedEsysCall, match="Camera.SetViewUp .a vtkCamera method"):
        vis["esys.lsm.vis.vtk"].Scene().getCamera().SetViewUp(0, 1, 0)


def test_data_scripts_are_the_tutorials_with_fewer_steps():
    if not TUTORIAL.is_dir():
        pytest.skip(f"the tutorial's scripts are not on this machine ({TUTORIAL})")
    for name in SCRIPTS:
        orig = (TUTORIAL / name).read_text()
        ours = (DATA / name).read_text()
        assert ours == orig.replace("sim.setNumTimeSteps(10000)", "sim.setNumTimeSteps(300)")


# ------------------------------------------------------------------ slow: the tutorial's scripts


def _run(script: str, tmp_path: Path, monkeypatch) -> list[Path]:
    from helpers import run_esys_script
    for name in SCRIPTS:
        shutil.copy(DATA / name, tmp_path)
    run_esys_script(tmp_path / script, tmp_path)
    return sorted(tmp_path.glob("*.png"))


def _check_frames(pngs, names):
    assert [p.name for p in pngs] == names
    imgs = [_png(p) for p in pngs]
    for img in imgs:
        assert img.shape == (600, 800, 3)
        assert 5000 < _ink(img).sum() < 20000           # two discs of ~30 and ~44 px radius
    for a, b in zip(imgs, imgs[1:]):
        assert (a != b).any()
    return imgs


@pytest.mark.slow
@pytest.mark.parametrize("povray", ["on PATH", "not on PATH"])
def test_bingle_vis_writes_its_snapshots(vis, tmp_path, monkeypatch, capsys, povray):
    if povray == "on PATH" and shutil.which("povray") is None:
        pytest.skip("povray is not installed (Debian package povray)")
    if povray == "not on PATH":
        monkeypatch.setenv("PATH", _no_povray_path(tmp_path))
    pngs = _run("bingle_vis.py", tmp_path, monkeypatch)
    imgs = _check_frames(pngs, ["snap_0000.png", "snap_0100.png", "snap_0200.png"])
    err = capsys.readouterr().err
    assert err.count("esys.lsm.vis: images rendered with") == 1
    for ours, n in ((imgs[0], "0000"), (imgs[2], "0200")):
        esys = _png(DATA / f"esys_bingle_vis_snap_{n}.png")
        assert (_ink(ours) ^ _ink(esys)).sum() < 0.05 * _ink(esys).sum()
        if povray == "on PATH":       # the same scene through the same POV-Ray
            assert np.abs(ours - esys).max() <= 8


@pytest.mark.slow
def test_bingle_runnable_writes_its_snapshots(vis, tmp_path, monkeypatch):
    """POVsnaps as a post-timestep Runnable: an image every 100 steps from step 100, named by
    count (as ESyS: snap_0000.png is step 100)."""
    pngs = _run("bingle_Runnable.py", tmp_path, monkeypatch)
    imgs = _check_frames(pngs, ["snap_0000.png", "snap_0001.png", "snap_0002.png"])
    esys = _png(DATA / "esys_bingle_vis_snap_0200.png")     # bingle_vis.py's step 201
    assert (_ink(imgs[1]) ^ _ink(esys)).sum() < 0.1 * _ink(esys).sum()


@pytest.mark.slow
def test_vtk_package_renders(vis, tmp_path, monkeypatch):
    """The tutorial's 'pkg = vtk' variant of bingle_vis.py (VTK off-screen when importable)."""
    text = (DATA / "bingle_vis.py").read_text()
    text = text.replace("from esys.lsm.vis import povray", "from esys.lsm.vis import vtk")
    text = text.replace("pkg = povray", "pkg = vtk").replace("(300)", "(200)")
    (tmp_path / "bingle_vtk.py").write_text(text)
    from helpers import run_esys_script
    run_esys_script(tmp_path / "bingle_vtk.py", tmp_path)
    imgs = _check_frames(sorted(tmp_path.glob("*.png")), ["snap_0000.png", "snap_0100.png"])
    esys = _png(DATA / "esys_bingle_vis_snap_0000.png")     # POV-Ray's view is 2.5% larger
    assert (_ink(imgs[0]) ^ _ink(esys)).sum() < 0.25 * _ink(esys).sum()
