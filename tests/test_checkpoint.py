"""HDF5 checkpoints: a run of N steps straight and a run of N/2 steps, checkpointed, loaded in
a NEW process and continued for N/2 more give identical particle arrays and saver series, to
the bit — for a UCS sample whose bonds break, a 2D periodic sheared cell with bonded walls and a
servo, and a hopper with a mesh floor whose particles leave the domain. Plus atomic writes and
the one-line errors for damaged, newer or foreign checkpoints."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import resume_scenarios as rs

from engine.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from engine.series import SeriesFile, attach

N = {"ucs": 3000, "shear2d": 1600, "hopper": 2400}


def _straight(name, tmp_path):
    sim = rs.SCENARIOS[name]()
    series = SeriesFile(tmp_path / "straight.h5")
    attach(sim, series)
    sim.run(N[name])
    series.close()
    return sim


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ucs", "shear2d", "hopper"])
def test_resume_in_new_process_is_bit_exact(name, tmp_path):
    straight = _straight(name, tmp_path)
    half = N[name] // 2
    sim = rs.SCENARIOS[name]()
    series = SeriesFile(tmp_path / "resumed.h5")
    attach(sim, series)
    sim.run(half)
    series.flush()
    save_checkpoint(sim, tmp_path / "ckpt.h5", scenario=name)
    checkpointed_broken = sim.bond_groups[0].n_broken if sim.bond_groups else 0
    checkpointed_removed = sim.n_removed
    sim.run(37)               # work after the checkpoint that a crash loses ...
    series.flush()            # ... with its series rows already on disk
    series.close()
    out = tmp_path / "resumed.npz"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run([sys.executable, str(Path(rs.__file__)), "resume", str(tmp_path / "ckpt.h5"),
                        str(tmp_path / "resumed.h5"), str(N[name]), str(out)],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    assert int(got["step"]) == N[name]
    for f, v in rs.state(straight).items():
        assert np.array_equal(got[f], v), f"{name}: particles.{f} differs after resume"
    with h5py.File(tmp_path / "straight.h5") as a, h5py.File(tmp_path / "resumed.h5") as b:
        assert set(a) == set(b)
        for k in a:
            assert np.array_equal(a[k]["step"][()], b[k]["step"][()]), k
            assert np.array_equal(a[k]["value"][()], b[k]["value"][()]), k
    # the physics did happen in each model, also after the checkpoint
    if name == "ucs":
        assert straight.bond_groups[0].n_broken > checkpointed_broken > 0
    if name == "hopper":
        assert straight.n_removed > checkpointed_removed > 0
    if name == "shear2d":
        assert straight.walls["bottom"].origin[0] > 0.5


def test_checkpoint_write_is_atomic_and_versioned(tmp_path):
    sim = rs.shear2d()
    sim.run(5)
    path = tmp_path / "c.h5"
    save_checkpoint(sim, path, scenario="shear2d")
    assert path.exists() and not list(tmp_path.glob("*.tmp")) and not list(tmp_path.glob(".*"))
    with h5py.File(path) as f:
        assert f.attrs["format_version"] == 1 and f.attrs["step"] == 5
        assert np.all(np.diff(f["particles/id"][()]) > 0)      # ordered by particle id
    again = load_checkpoint(path, scenario="shear2d")
    assert again.step == 5 and again.particles.n == sim.particles.n


def test_truncated_checkpoint_is_detected(tmp_path):
    sim = rs.shear2d()
    path = tmp_path / "c.h5"
    save_checkpoint(sim, path)
    data = path.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="cut.h5"):
        load_checkpoint(tmp_path / "cut.h5")


def test_newer_version_foreign_scenario_and_missing_data(tmp_path):
    sim = rs.shear2d()
    path = tmp_path / "c.h5"
    save_checkpoint(sim, path, scenario="shear2d")
    with pytest.raises(CheckpointError, match="scenario 'shear2d', expected 'ucs'"):
        load_checkpoint(path, scenario="ucs")
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(CheckpointError, match="version 99 is newer"):
        load_checkpoint(path)
    save_checkpoint(sim, path)
    with h5py.File(path, "a") as f:
        del f["particles/vel"]
    with pytest.raises(CheckpointError, match="particles/vel"):
        load_checkpoint(path)
    (tmp_path / "junk.h5").write_text("not hdf5")
    with pytest.raises(CheckpointError, match="junk.h5"):
        load_checkpoint(tmp_path / "junk.h5")


ESYS_SCRIPT = """
import sys
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
from esys.lsm.geometry import RandomBoxPacker
restart = len(sys.argv) > 1
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.1)
sim.setNumTimeSteps(400)
sim.setTimeStepSize(1e-4)
sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))
if restart:
    sim.loadCheckPoint(checkPointPrefix="ck", timeStep=200)
else:
    pk = RandomBoxPacker(minRadius=0.2, maxRadius=0.4, cubicPackRadius=2.2, maxInsertFails=200,
                         bBox=BoundingBox(Vec3(-2, 0, -2), Vec3(2, 3, 2)),
                         circDimList=[False, False, False], tolerance=1e-5)
    pk.generate()
    sim.createParticles(pk.getSimpleSphereCollection())
    sim.createWall(name="floor", posn=Vec3(0, 0, 0), normal=Vec3(0, 1, 0))
    sim.createInteractionGroup(NRotFrictionPrms(name="f", normalK=1000.0, dynamicMu=0.6,
                                                shearK=100.0, scaling=True))
    sim.createInteractionGroup(NRotElasticWallPrms(name="w", wallName="floor", normalK=1e4))
    sim.createInteractionGroup(GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
    sim.createInteractionGroup(LinDampingPrms(name="d", viscosity=0.1, maxIterations=100))
    sim.createRestartCheckPointer(RestartCheckPointPrms(fileNamePrefix="ck", beginTimeStep=0,
                                                        endTimeStep=400, timeStepIncr=200))
sim.run()
for p in sim.getParticleList():
    print(p.getId(), "%.17g %.17g %.17g" % tuple(p.getPosn()), "%.17g" % p.getVelocity()[1])
print("step", sim.getTimeStep(), "wall", "%.17g" % sim.getWallForce("floor")[1])
"""


@pytest.mark.slow
def test_esys_restart_checkpoint_and_load(tmp_path):
    (tmp_path / "s.py").write_text(ESYS_SCRIPT)
    run = [sys.executable, "-m", "dembatch.cli", "esys", "s.py"]
    full = subprocess.run(run, cwd=tmp_path, capture_output=True, text=True)
    assert full.returncode == 0, full.stderr
    assert (tmp_path / "ck_t=200.h5").exists() and (tmp_path / "ck_t=400.h5").exists()
    again = subprocess.run(run + ["restart"], cwd=tmp_path, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert again.stdout == full.stdout
    assert full.stdout.splitlines()[-1].startswith("step 400 ")


def test_fall_back_to_previous_checkpoint(tmp_path):
    from engine.checkpoint import load_newest_valid
    sim = rs.shear2d()
    sim.run(10)
    save_checkpoint(sim, tmp_path / "a.h5")
    sim.run(10)
    save_checkpoint(sim, tmp_path / "b.h5")
    data = (tmp_path / "b.h5").read_bytes()
    (tmp_path / "b.h5").write_bytes(data[:1000])                    # the newest is damaged
    got, path, skipped = load_newest_valid([tmp_path / "a.h5", tmp_path / "b.h5"])
    assert got.step == 10 and path.endswith("a.h5") and len(skipped) == 1
    (tmp_path / "a.h5").write_bytes(b"")
    with pytest.raises(CheckpointError, match="no valid checkpoint"):
        load_newest_valid([tmp_path / "a.h5", tmp_path / "b.h5"])


def test_series_truncate_and_esys_export(tmp_path):
    from engine.series import export_esys
    s = SeriesFile(tmp_path / "series.h5")
    k = s.sink("out_Force.dat", 6)
    n = s.sink("nbonds.dat", 1)
    for step in range(0, 50, 10):
        k.write(step, np.arange(6.0) + step)
        n.write(step, float(100 - step))
    s.truncate_after(20)                          # rows of steps 30, 40 are dropped
    for step in range(30, 60, 10):
        k.write(step, -np.arange(6.0))
        n.write(step, 1.0)
    s.close()
    with h5py.File(tmp_path / "series.h5") as f:
        assert f["out_Force.dat/step"][()].tolist() == [0, 10, 20, 30, 40, 50]
        assert f["nbonds.dat/value"][()][:, 0].tolist() == [100, 90, 80, 1, 1, 1]
    export_esys(tmp_path / "series.h5", "nbonds.dat", tmp_path / "nbonds.dat", "SUM")
    assert (tmp_path / "nbonds.dat").read_text().splitlines()[0] == "1.0000000000e+02"
    export_esys(tmp_path / "series.h5", "out_Force.dat", tmp_path / "f.dat", "RAW_SERIES")
    row = (tmp_path / "f.dat").read_text().splitlines()[1]
    assert row == ("1.0000000000e+01 1.1000000000e+01 1.2000000000e+01  "
                   "1.3000000000e+01 1.4000000000e+01 1.5000000000e+01  ")
