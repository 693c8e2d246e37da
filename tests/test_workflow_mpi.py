"""The workflow on 2 MPI ranks, with real processes: `ranks = 2` jobs run under the mpich
wheel's mpiexec, rank 0 alone writes; a SIGTERM to the other rank checkpoints both and the
resumed run is bit-identical to one that never stopped; after kill -9 of a rank the job resumes
on one rank; `mpiexec -n 2 dembatch run JOB` works by hand."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import cli, series, state
from test_workflow import TINY

from dembatch.schedulers import mpiexec
from jobs.runner import EXIT_INTERRUPTED

pytestmark = [pytest.mark.mpi, pytest.mark.slow]


def experiment(tmp_path, steps, ranks, name) -> Path:
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    text = TINY.replace("STEPS", str(steps)).replace("COHESIONS", "[100.0]")
    text = text.replace('name = "tiny"', f'name = "{name}"')
    text = text.replace("[run]\n", f"[run]\nranks = {ranks}\n")
    (d / "experiment.toml").write_text(text)
    return d


def rank_pids(root: Path) -> list[int]:
    """pids of the `dembatch.cli run` processes for ``root`` (the ranks, not mpiexec)."""
    out = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            args = (p / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        text = b" ".join(args).decode(errors="replace")
        if "dembatch.cli run" in text and str(root) in text and "mpiexec" not in args[0].decode(
                errors="replace"):
            out.append(int(p.name))
    return sorted(out)


def wait_for(cond, timeout=120):
    deadline = time.time() + timeout
    while not cond():
        if time.time() > deadline:
            raise AssertionError("timed out")
        time.sleep(0.02)


def test_two_rank_job_agrees_with_one_rank_job(tmp_path):
    for ranks in (1, 2):
        exp = experiment(tmp_path, 3000, ranks, f"r{ranks}")
        r = cli("submit", str(exp), root=tmp_path / f"jobs{ranks}")
        assert r.returncode == 0, r.stdout + r.stderr
        st = state(tmp_path / f"jobs{ranks}" / "job1")
        assert st["status"] == "done" and st["ranks"] == ranks
    log = (tmp_path / "jobs2" / "job1" / "log.txt").read_text()
    assert "running on 2 ranks as" in log
    one, two = series(tmp_path / "jobs1" / "job1"), series(tmp_path / "jobs2" / "job1")
    assert one.keys() == two.keys()
    for k in one:
        assert np.array_equal(one[k][0], two[k][0]), k
        scale = max(np.abs(one[k][1]).max(), 1e-300)
        assert np.abs(one[k][1] - two[k][1]).max() / scale < 1e-8, k
    assert np.array_equal(one["bond_count"][1], two["bond_count"][1])


def _start(root: Path):
    return subprocess.Popen([mpiexec(), "-n", "2", sys.executable, "-m", "dembatch.cli", "run",
                             "job1", "--root", str(root)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def test_sigterm_to_one_rank_checkpoints_both_and_resume_is_bit_identical(tmp_path):
    steps = 60000
    ref_root = tmp_path / "ref"
    exp = experiment(tmp_path, steps, 2, "ref")
    assert cli("submit", str(exp), root=ref_root).returncode == 0
    ref = series(ref_root / "job1")
    root = tmp_path / "jobs"
    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = _start(root)
    wait_for(lambda: (state(root / "job1").get("checkpoint_step") or 0) >= 1000)
    pids = rank_pids(root)
    assert len(pids) == 2, pids
    other = [p for p in pids if p != state(root / "job1")["pid"]]
    assert len(other) == 1
    os.kill(other[0], signal.SIGTERM)            # not rank 0: the one that writes nothing
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_INTERRUPTED, out
    assert "a signal to another rank" in out
    st = state(root / "job1")
    assert st["status"] == "interrupted" and st["checkpoint_step"] == st["step"] > 0
    r = cli("resume", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    got = series(root / "job1")
    for k in ref:
        assert np.array_equal(got[k][0], ref[k][0]), k
        assert np.array_equal(got[k][1], ref[k][1]), k


def test_kill9_of_a_rank_then_resume_on_one_rank(tmp_path):
    steps = 60000
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps, 2, "k")
    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = _start(root)
    wait_for(lambda: (state(root / "job1").get("checkpoint_step") or 0) >= 1000)
    pids = rank_pids(root)
    os.kill(max(pids), signal.SIGKILL)
    proc.communicate(timeout=120)
    assert proc.returncode != 0
    st = json.loads(cli("status", "--json", root=root).stdout)[0]
    assert st["status"] == "interrupted"                       # the dead runner is seen
    ck = state(root / "job1")["checkpoint_step"]
    r = cli("resume", "job1", "--ranks", "1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    st = state(root / "job1")
    assert st["status"] == "done" and st["ranks"] == 1 and st["step"] == steps
    got = series(root / "job1")
    steps_saved = got["kinetic_energy"][0]
    assert np.array_equal(steps_saved, np.arange(0, steps + 1, 10))    # no gap, no repeat
    assert (root / "job1" / "log.txt").read_text().count("resuming from") == 1
    assert ck > 0


def test_bad_mpi_dims_is_one_line_error(tmp_path):
    exp = experiment(tmp_path, 100, 2, "bad")
    toml = exp / "experiment.toml"
    toml.write_text(toml.read_text().replace("ranks = 2\n", "ranks = 2\nmpi_dims = [3, 1, 1]\n"))
    r = cli("submit", str(exp), "--scheduler", "none", root=tmp_path / "jobs")
    assert r.returncode == 2
    assert "run.mpi_dims" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_too_many_ranks_for_the_domain_fails_before_any_step(tmp_path):
    """The shear cell is 2D: one cell in z, so 2 boxes along z cannot be."""
    from test_scenarios import SMALL
    params = "\n".join(f'"{k}" = {json.dumps(v)}' for k, v in SMALL["shearcell"].items())
    exp = tmp_path / "flat"
    exp.mkdir()
    (exp / "experiment.toml").write_text(
        f'[experiment]\nname = "flat"\nscenario = "shearcell"\n[parameters]\n{params}\n'
        f'"time.steps" = 100\n[run]\nranks = 2\nmpi_dims = [1, 1, 2]\n')
    root = tmp_path / "jobs"
    r = cli("submit", str(exp), root=root)
    assert r.returncode == 1, r.stdout + r.stderr
    st = state(root / "job1")
    assert st["status"] == "failed" and "cannot split a domain of" in st["last_error"]
    assert "x 1 cells" in st["last_error"] and "\n" not in st["last_error"]
    assert not list((root / "job1").glob("ckpt_*.h5"))
