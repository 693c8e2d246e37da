"""The scheduler interface through the real command line, with the fake scheduler: its queue is
a file under the jobs root, so the `dembatch` subprocesses and the test see the same queue, and
it runs its tasks on demand through the real runner (`python -m dembatch.schedulers fake run`).
Submit queues the pending jobs once and records the scheduler in state.json; status shows the
queue's view beside each job; cancel takes queued tasks out; running the queue finishes the
jobs; a done job is never queued again."""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import cli, state
from test_workflow import experiment

from dembatch.schedulers import (
    SCHEDULERS,
    FakeScheduler,
    Owners,
    Scheduler,
    get_scheduler,
    register,
    scheduler_name,
)
from jobs.jobdir import JobRoot
from jobs.runner import EXIT_INTERRUPTED

STEPS = 400          # a tiny UCS sample: about 2 s per job, start-up included


def run_fake_queue(root, *extra):
    return subprocess.run([sys.executable, "-m", "dembatch.schedulers", "fake", "run", "--root",
                           str(root), *extra], capture_output=True, text=True, timeout=120)


def queue(root) -> list[dict]:
    path = root / "fake" / "queue.json"
    return json.loads(path.read_text())["tasks"] if path.exists() else []


def status(root, env=None) -> dict[str, dict]:
    r = cli("status", "--json", root=root, env=env)
    assert r.returncode == 0, r.stderr
    return {row["job_id"]: row for row in json.loads(r.stdout)}


@pytest.mark.slow
def test_submit_queues_pending_jobs_once_and_records_the_scheduler(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS, cohesions=(50.0, 100.0))
    r = cli("submit", str(exp), "--scheduler", "fake", root=root)
    assert r.returncode == 0, r.stderr
    assert "queued 2 jobs in the fake scheduler: job1 as fake1, job2 as fake2" in r.stdout
    for job, task in (("job1", "fake1"), ("job2", "fake2")):
        st = state(root / job)
        assert st["scheduler"] == "fake" and st["scheduler_job_id"] == task
        assert st["status"] == "pending"                      # queued, nothing ran
    assert [(t["id"], t["job"], t["state"]) for t in queue(root)] == [
        ("fake1", "job1", "queued"), ("fake2", "job2", "queued")]
    again = cli("submit", str(exp), "--scheduler", "fake", root=root)
    assert again.returncode == 0
    assert "nothing to submit: every job is done, running or already queued" in again.stdout
    assert len(queue(root)) == 2                                   # not queued twice
    st = status(root)
    assert st["job1"]["scheduler"] == "fake" and st["job1"]["scheduler_view"] == "fake1 queued"
    assert st["job2"]["fake"] == "fake2 queued" and st["job2"]["slurm"] is None
    table = cli("status", root=root).stdout.splitlines()
    assert table[0].split()[7] == "fake"                           # the scheduler's column
    assert "fake1 queued" in table[1] and "fake2 queued" in table[2]


def test_pretend_queues_nothing(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    r = cli("submit", str(exp), "--scheduler", "fake", "--pretend", root=root)
    assert r.returncode == 0, r.stderr
    assert "would queue 1 job" in r.stdout and "job1" in r.stdout
    assert queue(root) == []
    assert state(root / "job1").get("scheduler") is None


@pytest.mark.slow
def test_cancel_takes_queued_tasks_out_and_submit_queues_them_again(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS, cohesions=(50.0, 100.0))
    assert cli("submit", str(exp), "--scheduler", "fake", root=root).returncode == 0
    r = cli("cancel", "job1", root=root)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "job1: fake task fake1 cancelled"
    assert [t["id"] for t in queue(root)] == ["fake2"]
    st = status(root)
    assert st["job1"]["scheduler_view"] is None and st["job2"]["scheduler_view"] == "fake2 queued"
    r = cli("cancel", "job1", root=root)
    assert r.stdout.strip() == "job1: pending, nothing to cancel"
    r = cli("submit", str(exp), "--scheduler", "fake", root=root)      # only the cancelled one
    assert "queued 1 job in the fake scheduler: job1 as fake3" in r.stdout
    assert not (root / "job1" / "cancel").exists()
    r = cli("cancel", "tiny", root=root)                               # by experiment name
    assert sorted(r.stdout.splitlines()) == ["job1: fake task fake3 cancelled",
                                             "job2: fake task fake2 cancelled"]
    assert queue(root) == []


@pytest.mark.slow
def test_running_the_queue_finishes_the_jobs_and_a_done_job_is_never_queued_again(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS, cohesions=(50.0, 100.0))
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    assert cli("run", "job1", root=root).returncode == 0                # job1 done already
    r = cli("submit", str(exp), "--scheduler", "fake", root=root)
    assert "queued 1 job in the fake scheduler: job2 as fake1" in r.stdout
    assert state(root / "job1").get("scheduler") is None               # done: not queued
    ran = run_fake_queue(root)
    assert ran.returncode == 0, ran.stdout + ran.stderr
    assert ran.stdout.strip() == "job2: done (exit 0)"
    assert queue(root) == []
    st = status(root)
    assert st["job2"]["status"] == "done" and st["job2"]["step"] == STEPS
    assert st["job2"]["scheduler_view"] == "fake1 gone"               # left the queue
    assert state(root / "job2")["attempts"] == 1
    r = cli("submit", str(exp), "--scheduler", "fake", root=root)
    assert "nothing to submit" in r.stdout and queue(root) == []


@pytest.mark.slow
def test_unreadable_queue_shows_unknown_and_risks_no_second_submission(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    assert cli("submit", str(exp), "--scheduler", "fake", root=root).returncode == 0
    broken = {"DEMBATCH_FAKE_QUERY": "fail"}        # as when squeue is missing or too slow
    assert status(root, env=broken)["job1"]["scheduler_view"] == "unknown"
    r = cli("submit", str(exp), "--scheduler", "fake", root=root, env=broken)
    assert "nothing to submit" in r.stdout and len(queue(root)) == 1
    r = cli("cancel", "job1", root=root, env=broken)
    assert "could not be read" in r.stdout and len(queue(root)) == 1


def test_local_submit_leaves_a_job_queued_elsewhere_alone(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    assert cli("submit", str(exp), "--scheduler", "fake", root=root).returncode == 0
    r = cli("submit", str(exp), root=root)                              # --scheduler local
    assert r.returncode == 0, r.stderr
    assert "job1: already queued by fake (fake1 queued), left alone" in r.stdout
    assert r.stdout.strip().endswith("nothing to run")
    assert state(root / "job1")["status"] == "pending"


def test_a_task_without_a_scheduler_record_is_slurms(tmp_path):
    """Job roots from before state.json named the scheduler: a scheduler_job_id is SLURM's.
    Without squeue (PATH empty) SLURM's view is "unknown", never an error."""
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    JobRoot(root).job("job1").update_state(scheduler_job_id="4242_0")
    assert state(root / "job1")["scheduler"] is None
    assert scheduler_name(state(root / "job1")) == "slurm"
    row = status(root, env={"PATH": "/nonexistent"})["job1"]
    assert row["scheduler"] == "slurm" and row["slurm"] == "unknown"
    r = cli("submit", str(exp), "--scheduler", "fake", root=root, env={"PATH": "/nonexistent"})
    assert "job1: already queued by slurm (unknown), left alone" in r.stdout
    assert queue(root) == []


def test_the_cli_choices_are_the_registry(tmp_path):
    assert list(SCHEDULERS)[:3] == ["local", "slurm", "fake"]
    r = cli("submit", "--help", root=tmp_path)
    assert "[local|slurm|fake|none]" in r.stdout
    for name, cls in SCHEDULERS.items():
        assert issubclass(cls, Scheduler) and cls.name == name
    with pytest.raises(ValueError, match="lower-case word other than 'none'"):
        @register
        class _Bad(FakeScheduler):
            name = "none"
    with pytest.raises(TypeError):
        Scheduler(tmp_path)                                 # abstract: one shape for all


def doc_scheduler():
    """The worked example of docs/extending.md's "Add a scheduler", run as written (it
    registers itself); returns its class."""
    doc = (Path(__file__).resolve().parents[1] / "docs" / "extending.md").read_text("utf-8")
    section = doc.split("## Add a scheduler\n", 1)[1].split("\n## ", 1)[0]
    (block,) = re.findall(r"^```python\n(.*?)^```$", section, flags=re.M | re.S)
    ns = {"__name__": "dembatch.schedulers.script"}
    exec(compile(block, "docs/extending.md", "exec"), ns)
    return ns["ScriptScheduler"]


@pytest.mark.slow
def test_a_new_scheduler_needs_only_submit_query_and_cancel(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    script_scheduler = doc_scheduler()
    try:
        assert SCHEDULERS["script"] is script_scheduler
        job = JobRoot(root).job("job1")
        out = get_scheduler("script")(root).submit([job], {}, experiment="tiny")
        assert out.message.startswith("wrote ") and out.not_done() == {}
        ran = subprocess.run(["sh", str(root / "tiny.sh")], capture_output=True, text=True,
                             timeout=120)
        assert ran.returncode == 0, ran.stdout + ran.stderr
        assert state(root / "job1")["status"] == "done"
        owners = Owners(root)                       # what submit, status and cancel ask
        assert owners.view(job) == (None, None) and owners.holder(job) is None
        assert owners.cancel(job) == []
    finally:
        del SCHEDULERS["script"]


def test_local_pretend_runs_nothing(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=STEPS)
    r = cli("submit", str(exp), "--pretend", root=root)
    assert r.returncode == 0, r.stderr
    assert "would run, 2 at once:" in r.stdout and "dembatch.cli run job1" in r.stdout
    assert state(root / "job1")["status"] == "pending"


@pytest.mark.slow
def test_cancel_stops_a_running_task_and_it_is_not_queued_again(tmp_path):
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=200000)
    assert cli("submit", str(exp), "--scheduler", "fake", root=root).returncode == 0
    proc = subprocess.Popen([sys.executable, "-m", "dembatch.schedulers", "fake", "run",
                             "--root", str(root)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 60
    while (state(root / "job1").get("step") or 0) < 1 and time.time() < deadline:
        time.sleep(0.1)
    row = status(root)["job1"]
    assert row["status"] == "running" and row["scheduler_view"] == "fake1 running"
    r = cli("cancel", "job1", root=root)
    assert r.stdout.splitlines()[0] == "job1: fake task fake1 cancelled", r.stdout
    assert "asked to checkpoint and stop" in r.stdout
    out, _ = proc.communicate(timeout=60)
    assert f"job1: interrupted (exit {EXIT_INTERRUPTED})" in out
    assert queue(root) == []                              # the cancel file: no requeue
    st = state(root / "job1")
    assert st["status"] == "interrupted" and 0 < st["checkpoint_step"] < 200000


@pytest.mark.slow
def test_an_interrupted_task_goes_back_into_the_queue(tmp_path):
    """Like a SLURM task signalled before its time limit: the runner checkpoints, exits with
    EXIT_INTERRUPTED, and a new task continues the job until it is done."""
    root = tmp_path / "jobs"
    exp = experiment(tmp_path, steps=6000)
    assert cli("submit", str(exp), "--scheduler", "fake", root=root).returncode == 0
    proc = subprocess.Popen([sys.executable, "-m", "dembatch.schedulers", "fake", "run",
                             "--root", str(root)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 60
    while (state(root / "job1").get("step") or 0) < 1 and time.time() < deadline:
        time.sleep(0.05)
    os.kill(int(state(root / "job1")["pid"]), signal.SIGUSR1)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0, out
    assert out.splitlines() == [f"job1: interrupted (exit {EXIT_INTERRUPTED})",
                                "job1: done (exit 0)"]
    st = state(root / "job1")
    assert st["status"] == "done" and st["attempts"] == 2 and st["scheduler_job_id"] == "fake2"
    assert queue(root) == []
