"""Against a live SLURM (a one-node cluster that .ci/slurm-up.sh starts; skipped, with the
reason, where sinfo does not answer): job arrays run every job, a job whose work needs several
allocations checkpoints on SLURM's SIGUSR1 before each time limit and continues in a new one
until done, with series bit-identical to an uninterrupted run; no job is ever queued twice;
status shows SLURM's view; cancel stops queued and running tasks."""
from __future__ import annotations

import json
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import cli, series


def _slurm_up() -> str | None:
    if shutil.which("sinfo") is None or shutil.which("sbatch") is None:
        return "SLURM is not installed (run .ci/slurm-up.sh as root)"
    try:
        out = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True,
                             timeout=10)
    except subprocess.TimeoutExpired:
        return "sinfo did not answer within 10 s"
    if out.returncode != 0 or not any(s in out.stdout for s in ("idle", "mix", "alloc")):
        return f"no SLURM node is up ({out.stderr.strip() or out.stdout.strip()})"
    return None


REASON = _slurm_up()
pytestmark = [pytest.mark.slurm, pytest.mark.skipif(REASON is not None, reason=REASON or "")]

TOML = """
[experiment]
name = "{name}"
scenario = "hopper"
[parameters]
"block.width" = {width}
"block.height" = 4.0
"outlet.size" = {outlet}
"time.steps" = {steps}
"time.save_every" = 100
[sweep]
"friction.dynamic_mu" = {mus}
[run]
checkpoint_every = 20000
ranks = {ranks}
[run.slurm]
time = "00:01:00"
signal_seconds = 30
"""


def experiment(tmp_path, name, steps, mus=(0.6,), width=6.0, outlet=8.0, ranks=1) -> Path:
    d = tmp_path / name
    d.mkdir()
    (d / "experiment.toml").write_text(TOML.format(name=name, steps=steps, width=width,
                                                  outlet=outlet, mus=json.dumps(list(mus)),
                                                  ranks=ranks))
    return d


def status(root):
    return json.loads(cli("status", "--json", root=root).stdout)


def wait_done(root, n, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        st = status(root)
        if len(st) == n and all(s["status"] in ("done", "failed") for s in st):
            return st
        time.sleep(2)
    raise AssertionError(f"jobs not done after {timeout} s: {status(root)}")


def reference(tmp_path, name, steps, mu, **kw):
    """The same job run straight through, locally."""
    root = tmp_path / ("ref_" + name)
    (tmp_path / "ref_exp").mkdir()
    exp = experiment(tmp_path / "ref_exp", name, steps, (mu,), **kw)
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    r = cli("run", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    return series(root / "job1" / "series.h5")


@pytest.mark.slow
def test_array_runs_every_job_and_no_duplicates(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, "arr", 20000, (0.4, 0.6))
    r = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert r.returncode == 0, r.stderr
    assert "submitted SLURM job array" in r.stdout
    again = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert "nothing to submit" in again.stdout                 # queued already: not twice
    st = status(root)
    assert all(s["scheduler_job_id"] for s in st)
    assert all(s["slurm"] and s["slurm"].split()[1] in ("PENDING", "RUNNING", "gone")
               for s in st)
    st = wait_done(root, 2, 300)
    assert [s["status"] for s in st] == ["done", "done"]
    third = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert "nothing to submit" in third.stdout                 # done: never again


@pytest.mark.slow
def test_time_limit_checkpoint_and_continue_until_done(tmp_path):
    # a block that jams on a small outlet keeps its ~1600 particles: 50-100 s of work on this
    # kind of machine, while SLURM signals each allocation within its first 30 s
    steps = 1000000
    shape = {"width": 8.0, "outlet": 2.0}
    ref = reference(tmp_path, "long", steps, 0.6, **shape)
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, "long", steps, **shape)
    r = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert r.returncode == 0, r.stderr
    st = wait_done(root, 1, 900)[0]
    assert st["status"] == "done", st
    state = json.loads((root / "job1" / "state.json").read_text())
    # more than one allocation, every one but the last ended by SLURM's signal (how many
    # depends on the machine's speed: ~100 s of work, ~30 s per allocation)
    assert state["attempts"] >= 2, state
    log = (root / "job1" / "log.txt").read_text()
    assert log.count("interrupted by SIGUSR1") >= state["attempts"] - 1 >= 1
    got = series(root / "job1" / "series.h5")
    for k in ref:
        assert np.array_equal(ref[k][0], got[k][0]) and np.array_equal(ref[k][1], got[k][1]), k


@pytest.mark.mpi
@pytest.mark.slow
def test_two_rank_job_under_srun_continues_across_allocations_bit_identical(tmp_path):
    """ranks = 2: the array task runs `srun --mpi=pmi2 --ntasks=2`; SLURM's SIGUSR1 reaches
    both ranks through srun, they checkpoint together, and the new allocation continues (on 2
    ranks) until done, bit-identical to the same 2-rank job run straight through locally."""
    steps = 400000
    shape = {"width": 8.0, "outlet": 2.0, "ranks": 2}
    root_ref = tmp_path / "ref2"
    (tmp_path / "ref_exp2").mkdir()
    exp = experiment(tmp_path / "ref_exp2", "long2", steps, (0.6,), **shape)
    r = cli("submit", str(exp), root=root_ref)
    assert r.returncode == 0, r.stdout + r.stderr
    ref = series(root_ref / "job1" / "series.h5")
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, "long2", steps, **shape)
    r = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert r.returncode == 0, r.stderr
    st = wait_done(root, 1, 900)[0]
    assert st["status"] == "done", st
    state = json.loads((root / "job1" / "state.json").read_text())
    assert state["attempts"] >= 2 and state["ranks"] == 2, state
    log = (root / "job1" / "log.txt").read_text()
    assert "running on 2 ranks" in log and log.count("interrupted by SIGUSR1") >= 1
    got = series(root / "job1" / "series.h5")
    for k in ref:
        assert np.array_equal(ref[k][0], got[k][0]) and np.array_equal(ref[k][1], got[k][1]), k


@pytest.mark.slow
def test_cancel_stops_a_running_task(tmp_path):
    # a block that jams on a small outlet: minutes of work, so it is still running when
    # cancelled (a draining hopper empties and then runs its remaining steps in seconds)
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, "stop", 2000000, width=8.0, outlet=2.0)
    assert cli("submit", str(exp), "--scheduler", "slurm", root=root).returncode == 0
    deadline = time.time() + 120
    seen = None
    while time.time() < deadline:
        seen = status(root)[0]["status"]
        if seen == "running":          # (SLURM may signal an allocation early: it may be
            break                      # between two allocations a moment later)
        time.sleep(1)
    assert seen == "running"
    r = cli("cancel", "stop", root=root)
    assert r.returncode == 0 and "cancelled" in r.stdout
    deadline = time.time() + 180
    while time.time() < deadline:
        st = status(root)[0]
        q = subprocess.run(["squeue", "-h", "-n", "dembatch-stop"], capture_output=True,
                           text=True)
        if st["status"] != "running" and q.stdout.strip() == "":
            break
        time.sleep(2)
    time.sleep(5)
    st = status(root)[0]
    assert st["status"] == "interrupted" and st["step"] < 2000000, st
    q = subprocess.run(["squeue", "-h", "-n", "dembatch-stop"], capture_output=True, text=True)
    assert q.stdout.strip() == ""                              # nothing queued again


def test_unknown_partition_is_one_line_error_and_nothing_marked(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, "badpart", 2000)
    toml = exp / "experiment.toml"
    toml.write_text(toml.read_text() + 'partition = "no_such_partition"\n')
    r = cli("submit", str(exp), "--scheduler", "slurm", root=root)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "sbatch refused" in lines[0], r.stderr
    assert status(root)[0]["scheduler_job_id"] is None
