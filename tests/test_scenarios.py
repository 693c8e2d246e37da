"""The standard scenarios: each builds from its defaults plus overrides, runs, records its
series; and a job of each resumes exactly through the workflow after kill -9."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from engine.scenarios import SCENARIOS, resolve
from engine.series import SeriesFile, attach

SMALL = {
    "ucs": {"sample.width": 3.0, "sample.height": 6.0, "sample.depth": 3.0,
            "packing.min_radius": 0.3, "packing.max_radius": 0.6,
            "packing.max_insert_fails": 300, "time.dt": 2e-6, "walls.speed": 2.0,
            "walls.ramp_steps": 200},
    "shearcell": {"cell.width": 6.0, "cell.height": 5.0, "packing.min_radius": 0.15,
                  "packing.max_radius": 0.4, "packing.max_insert_fails": 300,
                  "servo.ramp_steps": 200, "shear.start_steps": 300, "shear.ramp_steps": 200,
                  "shear.speed": 1.0, "neighbours.verlet_dist": 0.2},
    "hopper": {"block.width": 4.0, "block.height": 3.0, "outlet.size": 6.0,
               "packing.min_radius": 0.2, "packing.max_radius": 0.4,
               "packing.max_insert_fails": 300, "gravity": 98.1, "time.dt": 2e-4,
               "time.save_every": 10},
}


@pytest.mark.parametrize("name", sorted(SMALL))
def test_scenario_builds_runs_and_records(name, tmp_path):
    p = resolve(name, dict(SMALL[name], **{"time.steps": 600}))
    sim = SCENARIOS[name].build(p)
    series = SeriesFile(tmp_path / "s.h5")
    attach(sim, series)
    sim.run(600)
    series.close()
    with h5py.File(tmp_path / "s.h5") as f:
        assert set(f) == set(SCENARIOS[name].SERIES)
        for k in f:
            assert f[k]["step"][0] == 0 and f[k]["step"][-1] == 600
            assert np.all(np.isfinite(f[k]["value"][()]))
    if name == "shearcell":
        assert abs(sim.walls["top_wall"].force[1]) > 0            # the servo loads the cell
        assert sim.walls["bottom_wall"].origin[0] > 0             # and the shear started
    if name == "hopper":
        assert f is not None and sim.savers[0].quantity(sim)[0] > 0   # particles came out
    if name == "ucs":
        assert sim.bond_groups[0].n > 0


def test_scenario_parameters_are_validated():
    with pytest.raises(ValueError, match="unknown parameter 'shear.sped'"):
        resolve("shearcell", {"shear.sped": 1.0})
    with pytest.raises(ValueError, match="outlet.size"):
        resolve("hopper", {"outlet.size": 30.0})
    with pytest.raises(ValueError, match="cell.width"):
        resolve("shearcell", {"cell.width": 1.0})


TOML = """
[experiment]
name = "{name}_t"
scenario = "{name}"
[parameters]
{params}
"time.steps" = {steps}
[run]
checkpoint_every = 500
"""


def _toml(name, steps):
    params = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in SMALL[name].items())
    return TOML.format(name=name, params=params, steps=steps)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["shearcell", "hopper"])
def test_scenario_job_resumes_exactly_after_kill(name, tmp_path, cli, read_series):
    steps = 20000
    exp = tmp_path / "exp"
    exp.mkdir()
    (exp / "experiment.toml").write_text(_toml(name, steps))
    ref_root, root = tmp_path / "ref", tmp_path / "jobs"
    assert cli("submit", str(exp), "--scheduler", "none", root=ref_root).returncode == 0
    r = cli("run", "job1", root=ref_root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    proc = subprocess.Popen([sys.executable, "-m", "dembatch.cli", "run", "job1", "--root",
                             str(root)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    state = root / "job1" / "state.json"
    while time.time() < deadline and (json.loads(state.read_text()).get("checkpoint_step")
                                      or 0) < 1000:
        time.sleep(0.02)
    time.sleep(0.3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = json.loads(state.read_text())
    assert killed_at["status"] == "running" and killed_at["step"] < steps  # killed mid-run
    r = cli("resume", "--all", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    a, b = read_series(ref_root / "job1" / "series.h5"), read_series(root / "job1" / "series.h5")
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k][0], b[k][0]) and np.array_equal(a[k][1], b[k][1]), k
