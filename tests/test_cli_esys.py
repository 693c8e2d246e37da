"""`dembatch esys`: bundled examples, tutorial scripts, and one-line errors."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TUTORIAL = Path(__file__).resolve().parents[2] / "shared" / "reference" / "esys-tutorial"


def dembatch(*args, cwd, env=None, timeout=600):
    e = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "dembatch.cli", *args], cwd=cwd, env=e,
                          capture_output=True, text=True, timeout=timeout)


def test_help(tmp_path):
    r = dembatch("esys", "--help", cwd=tmp_path)
    assert r.returncode == 0 and "ESyS-Particle" in r.stdout


@pytest.mark.slow
def test_two_particle_example(tmp_path):
    r = dembatch("esys", "--example", "two_particles", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 12
    # the spheres approach, collide and separate again
    x_first = float(lines[0].split()[1])
    x_last = float(lines[-1].split()[1])
    assert x_first == pytest.approx(-3.998) and x_last < -6


@pytest.mark.slow
def test_default_job_writes_snapshots(tmp_path):
    r = dembatch("esys", cwd=tmp_path, env={"NSTEPS": "400"})
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("particles ")
    assert (tmp_path / "pile_t=400_1.txt").exists()
    assert (tmp_path / "pile_t=0_0.txt").read_text().startswith("V 3\n400\n")


def _script(tmp_path, body: str) -> Path:
    p = tmp_path / "s.py"
    p.write_text("from esys.lsm import *\nfrom esys.lsm.util import Vec3, BoundingBox\n" + body)
    return p


def test_unsupported_prms_is_one_line_error(tmp_path):
    from engine.compat.names import UNSUPPORTED
    listed = sorted(k for k in UNSUPPORTED if k.startswith("esys.lsm.") and k.endswith("Prms"))
    if not listed:
        pytest.skip("every ESyS parameter class is implemented")
    name = listed[0].rsplit(".", 1)[1]
    s = _script(tmp_path, "sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])\n"
                          f"b = {name}(name='b', normalK=1.0)\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == (f"error: s.py:4: esys.lsm.{name} is not supported by "
                                f"dembatch: {UNSUPPORTED[listed[0]]}")


def test_wrong_arguments_are_one_line_error(tmp_path):
    s = _script(tmp_path, "b = BrittleBeamPrms(name='b', youngsModulus=1.0)\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: s.py:3: ")
    assert "poissonsRatio" in lines[0]


def test_unsupported_method_is_one_line_error(tmp_path):
    from engine.compat.names import in_section
    listed = sorted(in_section("esys.lsm.LsmMpi"))
    if not listed:
        pytest.skip("every LsmMpi method of ESyS 2.3.5 is implemented")
    s = _script(tmp_path, "sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])\n"
                          f"sim.{listed[0]}(None)\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [
        f"error: s.py:4: LsmMpi.{listed[0]} is not supported by dembatch: "
        f"{in_section('esys.lsm.LsmMpi')[listed[0]]}"]


def test_unsupported_module_is_one_line_error(tmp_path):
    # esys.lsm.vis is provided (engine/compat/vis.py), its povray package's modules are not
    s = _script(tmp_path, "from esys.lsm.vis.povray.povRenderer import PovRenderer\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == ("error: s.py:3: module esys.lsm.vis.povray.povRenderer is not "
                                "supported by dembatch")


def test_bad_parameter_is_one_line_error(tmp_path):
    s = _script(tmp_path, "p = NRotElasticPrms(name='e', normalK=-5.0)\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == "error: s.py:3: NRotElasticPrms: normalK must be > 0, got -5.0"


def test_missing_script_is_usage_error(tmp_path):
    r = dembatch("esys", "nope.py", cwd=tmp_path)
    assert r.returncode == 2 and "nope.py" in r.stderr


def test_esys_package_not_installed():
    import importlib.util
    assert importlib.util.find_spec("esys") is None


@pytest.mark.slow
@pytest.mark.parametrize("script", ["slope_fail.py", "slope_friction.py",
                                    "slope_friction_floor.py", "slope_friction_walls.py"])
def test_tutorial_scripts_run(script, tmp_path):
    if not (TUTORIAL / script).exists():
        pytest.skip(f"{script} not found in {TUTORIAL}")
    r = dembatch("esys", str(TUTORIAL / script), cwd=tmp_path, env={"NSTEPS": "300"})
    assert r.returncode == 0, r.stderr
    n = int(r.stdout.split()[1])
    assert 4600 < n < 5900  # ESyS packs 5167 particles in this box
    snap = tmp_path / "slope_data_t=300_1.txt"
    assert int(snap.read_text().split("\n", 1)[0]) == n


@pytest.mark.slow
@pytest.mark.parametrize("script, helpers, outputs", [
    ("rot_compress.py", ["WallLoader.py"], ["nbonds.dat", "ekin.dat", "epot.dat",
                                            "out_Position.dat", "out_Force.dat"]),
    ("hopper_flow.py", ["floorMesh.msh"], ["flow_data_t=200_1.txt"]),
    ("shearcell.py", ["WallLoader.py", "ServoWallLoader.py"], ["ekin.dat", "out_Position.dat",
                                                               "out_Force.dat"]),
])
def test_bonded_mesh_and_servo_tutorial_scripts_run(script, helpers, outputs, tmp_path):
    if not (TUTORIAL / script).exists():
        pytest.skip(f"{script} not found in {TUTORIAL}")
    import shutil
    for f in [script, *helpers]:
        shutil.copy(TUTORIAL / f, tmp_path)
    r = dembatch("esys", script, cwd=tmp_path, env={"NSTEPS": "200"})
    assert r.returncode == 0, r.stderr
    for f in outputs:
        assert (tmp_path / f).stat().st_size > 0, f
    if script == "rot_compress.py":
        lines = (tmp_path / "nbonds.dat").read_text().splitlines()
        assert len(lines) == 201 and float(lines[0]) > 2000      # ~2400 brittle bonds
        assert (tmp_path / "out_Position.dat").read_text().count("\n") == 21


def test_time_step_size_may_come_after_the_particles(tmp_path):
    """As in ESyS, particles, walls and groups may come before setTimeStepSize; only a run
    without one is an error (one line)."""
    setup = ("sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])\n"
             "sim.initNeighbourSearch(particleType='NRotSphere', gridSpacing=2.5, "
             "verletDist=0.5)\n"
             "sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)))\n"
             "sim.createParticle(NRotSphere(id=0, posn=Vec3(0,0,0), radius=1.0, mass=1.0))\n"
             "sim.createInteractionGroup(GravityPrms(name='g', acceleration=Vec3(0,-10,0)))\n")
    s = _script(tmp_path, setup + "sim.setTimeStepSize(0.01)\nsim.setNumTimeSteps(10)\n"
                "sim.run()\nprint(sim.getParticleList()[0].getVelocity())\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert [float(v) for v in r.stdout.split()] == pytest.approx([0.0, -1.0, 0.0])
    s = _script(tmp_path, setup + "sim.setNumTimeSteps(10)\nsim.run()\n")
    r = dembatch("esys", str(s), cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == ("error: s.py:9: setTimeStepSize must be called before the "
                                "first time step")
