"""The run loop's refusals (jobs/runner.py): a job whose spec.json was edited by hand is never run
(its parameters are its identity), with a one-line error and nothing changed but last_error."""
from __future__ import annotations

import json
import subprocess
import sys

from jobs.jobdir import JobRoot, param_hash
from jobs.runner import EXIT_SPEC


def _job(tmp_path):
    from engine.scenarios import resolve
    params = resolve("hopper", {"block.width": 3.0, "block.height": 2.0, "outlet.size": 3.0,
                                "time.steps": 50, "time.save_every": 10})
    spec = {"experiment": "edited", "scenario": "hopper", "params": params, "varied": {},
            "hash": param_hash("hopper", params), "run": {"checkpoint_every": 25}}
    (job,), _ = JobRoot(tmp_path).create([spec])
    return job


def _run(tmp_path, job):
    return subprocess.run([sys.executable, "-m", "dembatch.cli", "run", job.id, "--root",
                           str(tmp_path)], capture_output=True, text=True, timeout=300)


def test_a_hand_edited_spec_is_refused(tmp_path):
    job = _job(tmp_path)
    assert job.spec_problem() is None
    spec = json.loads((job.path / "spec.json").read_text())
    spec["params"]["gravity"] = 1.0                  # edited by hand, hash left as it was
    (job.path / "spec.json").write_text(json.dumps(spec))
    r = _run(tmp_path, type(job)(job.path))
    assert r.returncode == EXIT_SPEC
    lines = (r.stdout + r.stderr).strip().splitlines()
    assert len(lines) == 1 and "was edited" in lines[0] and job.id in lines[0]
    state = json.loads((job.path / "state.json").read_text())
    assert state["status"] == "pending" and state["step"] == 0 and "was edited" in \
        state["last_error"]
    assert not list(job.path.glob("ckpt_*.h5")) and not (job.path / "series.h5").exists()


def test_resume_refuses_an_edited_spec_with_one_line(tmp_path, cli):
    job = _job(tmp_path)
    spec = json.loads((job.path / "spec.json").read_text())
    spec["params"]["time.steps"] = 60
    (job.path / "spec.json").write_text(json.dumps(spec))
    r = cli("resume", job.id, root=tmp_path)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "was edited" in r.stderr
    assert json.loads((job.path / "state.json").read_text())["status"] == "pending"


def test_an_intact_spec_runs(tmp_path):
    job = _job(tmp_path)
    r = _run(tmp_path, job)
    assert r.returncode == 0, r.stdout + r.stderr
    assert json.loads((job.path / "state.json").read_text())["status"] == "done"
