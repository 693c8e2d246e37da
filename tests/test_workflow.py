"""The workflow with the real engine, real files and real processes: submit / run / resume /
status, idempotent re-submission, kill -9 and SIGTERM in the middle of a run, two runners on one
job, and the sbatch script against a golden file."""
from __future__ import annotations

import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import cli, popen, series, state

from jobs.runner import EXIT_INTERRUPTED, EXIT_LOCKED

TINY = """
[experiment]
name = "tiny"
scenario = "ucs"

[parameters]
"sample.width" = 3.0
"sample.height" = 6.0
"sample.depth" = 3.0
"packing.min_radius" = 0.3
"packing.max_radius" = 0.6
"packing.max_insert_fails" = 300
"walls.speed" = 2.0
"walls.ramp_steps" = 200
"time.dt" = 2e-6
"time.steps" = STEPS
"time.save_every" = 10

[sweep]
"bond.cohesion" = COHESIONS

[run]
checkpoint_every = 500
max_parallel = 2

[run.slurm]
time = "00:10:00"
partition = "short"
signal_seconds = 60
array_limit = 4
"""


def experiment(tmp_path, steps=3000, cohesions=(100.0,), name="tiny") -> Path:
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    text = TINY.replace("STEPS", str(steps)).replace("COHESIONS", json.dumps(list(cohesions)))
    (d / "experiment.toml").write_text(text.replace('name = "tiny"', f'name = "{name}"'))
    return d


@pytest.mark.slow
def test_submit_is_idempotent_and_adds_only_new_points(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, cohesions=(50.0, 100.0))
    r = cli("submit", str(exp), "--scheduler", "none", root=root)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in root.iterdir() if p.name.startswith("job")) == ["job1", "job2"]
    spec1 = json.loads((root / "job1" / "spec.json").read_text())
    assert spec1["varied"] == {"bond.cohesion": 50.0} and len(spec1["hash"]) == 16
    r = cli("submit", str(exp), "--scheduler", "none", root=root)
    assert "new jobs: none" in r.stdout
    exp = experiment(tmp_path, cohesions=(50.0, 100.0, 150.0))
    r = cli("submit", str(exp), "--scheduler", "none", root=root)
    assert "new jobs: job3" in r.stdout
    assert json.loads((root / "job1" / "spec.json").read_text()) == spec1   # untouched
    st = json.loads(cli("status", "--json", root=root).stdout)
    assert [s["status"] for s in st] == ["pending"] * 3


def test_invalid_experiment_exit_2_and_nothing_created(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path)
    (exp / "experiment.toml").write_text((exp / "experiment.toml").read_text().replace(
        '"walls.speed" = 2.0', '"walls.sped" = 2.0'))
    r = cli("submit", str(exp), "--scheduler", "none", root=root)
    assert r.returncode == 2
    assert "walls.sped" in r.stderr and "experiment.toml" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not root.exists() or not any(root.iterdir())


def _reference(tmp_path, steps):
    root = tmp_path / "ref"
    exp = experiment(tmp_path, steps=steps, name="ref")
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    r = cli("run", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    return series(root / "job1")


@pytest.mark.slow
def test_kill9_then_resume_gives_identical_series(tmp_path):
    steps = 30000
    ref = _reference(tmp_path, steps)
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=steps, name="ref")
    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = popen("run", "job1", root=root)
    deadline = time.time() + 120
    while (state(root / "job1").get("checkpoint_step") or 0) < 1000 and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(random.uniform(0.0, 1.0))          # somewhere between two checkpoints
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert state(root / "job1")["status"] == "running"              # stale: the runner died
    st = json.loads(cli("status", "--json", root=root).stdout)[0]
    assert st["status"] == "interrupted"                             # seen as dead
    r = cli("resume", "--all", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert state(root / "job1")["status"] == "done"
    got = series(root / "job1")
    assert got.keys() == ref.keys()
    for k in ref:
        assert np.array_equal(got[k][0], ref[k][0]), k
        assert np.array_equal(got[k][1], ref[k][1]), k
    assert len(list((root / "job1").glob("ckpt_*.h5"))) == 2        # the last two are kept
    again = cli("run", "job1", root=root)                            # done: exits at once
    assert again.returncode == 0 and "already done" in again.stdout


@pytest.mark.slow
def test_sigterm_checkpoints_and_second_runner_is_refused(tmp_path):
    steps = 30000
    ref = _reference(tmp_path, steps)
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=steps, name="ref")
    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = popen("run", "job1", root=root)
    deadline = time.time() + 120
    while state(root / "job1").get("status") != "running" and time.time() < deadline:
        time.sleep(0.05)
    while (state(root / "job1").get("step") or 0) < 1 and time.time() < deadline:
        time.sleep(0.05)
    second = cli("run", "job1", root=root)                 # a second runner on the same job
    assert second.returncode == EXIT_LOCKED
    assert "already being run" in second.stdout
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_INTERRUPTED, out
    st = state(root / "job1")
    assert st["status"] == "interrupted" and st["checkpoint_step"] == st["step"] > 0
    r = cli("resume", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    got = series(root / "job1")
    for k in ref:
        assert np.array_equal(got[k][1], ref[k][1]), k


def test_sbatch_script_matches_golden(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, cohesions=(50.0, 100.0, 150.0))
    r = cli("submit", str(exp), "--scheduler", "slurm", "--pretend", root=root)
    assert r.returncode == 0, r.stderr
    script = r.stdout.split("\n", 1)[1]        # the first line is the expansion summary
    script = script.replace(str(root), "ROOT").replace(sys.executable, "PYTHON")
    script = re.sub(r"tiny-\d{8}-\d{6}", "tiny-STAMP", script)
    golden = Path(__file__).parent / "data" / "golden" / "sbatch_tiny.sh"
    if os.environ.get("DEMBATCH_UPDATE_GOLDEN"):
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(script)
    assert script == golden.read_text()
    assert all(state(root / f"job{k}")["scheduler_job_id"] is None for k in (1, 2, 3))


def test_sbatch_missing_is_one_line_error_and_nothing_marked(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path)
    env = dict(os.environ, PATH="/nonexistent")
    r = subprocess.run([sys.executable, "-m", "dembatch.cli", "submit", str(exp), "--scheduler",
                        "slurm", "--root", str(root)], capture_output=True, text=True, env=env)
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and "sbatch" in r.stderr
    assert state(root / "job1")["scheduler_job_id"] is None


@pytest.mark.parametrize("cmd", ["submit", "resume", "status", "run", "analyse", "esys"])
def test_every_command_has_help(cmd, tmp_path):
    r = cli(cmd, "--help", root=tmp_path) if cmd != "esys" else subprocess.run(
        [sys.executable, "-m", "dembatch.cli", cmd, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "Usage" in r.stdout


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGUSR1, signal.SIGINT])
def test_usr1_and_int_checkpoint_and_exit_75(sig, tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=200000)
    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = popen("run", "job1", root=root)
    deadline = time.time() + 120
    while (state(root / "job1").get("step") or 0) < 1 and time.time() < deadline:
        time.sleep(0.05)
    while state(root / "job1").get("status") != "running" and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_INTERRUPTED, out
    st = state(root / "job1")
    assert st["status"] == "interrupted" and 0 < st["checkpoint_step"] < 200000
    assert (root / "job1" / f"ckpt_{st['checkpoint_step']:012d}.h5").exists()


@pytest.mark.slow
def test_ctrl_c_on_local_submit_checkpoints_every_job(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=200000, cohesions=(50.0, 100.0))
    proc = popen("submit", str(exp), root=root)
    deadline = time.time() + 120
    while time.time() < deadline and not all(
            (root / j / "state.json").exists() and (state(root / j).get("step") or 0) > 0
            for j in ("job1", "job2")):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=120)
    assert proc.returncode == 130
    for j in ("job1", "job2"):
        st = state(root / j)
        assert st["status"] == "interrupted", st
        assert st["checkpoint_step"] and st["checkpoint_step"] == st["step"]
    st = json.loads(cli("status", "--json", root=root).stdout)
    assert [s["status"] for s in st] == ["interrupted", "interrupted"]
