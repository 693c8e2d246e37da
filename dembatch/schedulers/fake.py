"""The fake scheduler: a queue kept in a file under the jobs root, run on demand.

For tests and dry runs of the queueing workflow without a batch system. ``submit`` appends one
task per job to ``<root>/fake/queue.json`` (ids ``fake1``, ``fake2``, ...; nothing runs yet),
so every process that uses the same jobs root — a ``dembatch`` subprocess, a test — sees the
same queue. The queue is run on demand, one task at a time, through the real runner
(``python -m dembatch.cli run JOB``)::

    python -m dembatch.schedulers fake run --root jobs      # run every queued task
    python -m dembatch.schedulers fake show --root jobs     # the queue, one task a line

A task leaves the queue when its runner exits; like a SLURM array task, a task whose runner was
interrupted (exit EXIT_INTERRUPTED) goes back into the queue as a new task unless
``dembatch cancel`` left a cancel file. With ``DEMBATCH_FAKE_QUERY=fail`` in the environment the
queue cannot be read (as when squeue is missing or too slow): status shows "unknown" and
submit takes jobs with a task as still queued.
"""
from __future__ import annotations

import argparse
import contextlib
import fcntl
import json
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from dembatch.schedulers.base import Queue, Scheduler, Submission, register
from dembatch.schedulers.local import runner_command

if TYPE_CHECKING:
    from jobs.jobdir import JobDir

QUERY_ENV = "DEMBATCH_FAKE_QUERY"


def _n(jobs: list) -> str:
    return f"{len(jobs)} job" + ("" if len(jobs) == 1 else "s")


@register
class FakeScheduler(Scheduler):
    name = "fake"
    summary = "queue in a file under the jobs root, run on demand (tests, dry runs)"

    @property
    def queue_path(self) -> Path:
        return self.root / "fake" / "queue.json"

    @contextlib.contextmanager
    def _queue(self) -> Iterator[dict]:
        """The queue file's contents under an exclusive lock; written back (atomically) when
        the block ends normally."""
        from jobs.jobdir import write_json_atomic
        self.queue_path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.queue_path.with_suffix(".lock"), "a+") as lk:
            fcntl.flock(lk.fileno(), fcntl.LOCK_EX)
            try:
                data = json.loads(self.queue_path.read_text())
            except FileNotFoundError:
                data = {"next": 1, "tasks": []}
            before = json.dumps(data, sort_keys=True)
            yield data
            if json.dumps(data, sort_keys=True) != before:
                write_json_atomic(self.queue_path, data)

    def tasks(self) -> list[dict]:
        """The queued and running tasks, oldest first: {"id", "job", "state", "ranks"}."""
        with self._queue() as q:
            return [dict(t) for t in q["tasks"]]

    def _enqueue(self, q: dict, job: JobDir, ranks: int) -> str:
        tid = f"fake{q['next']}"
        q["next"] += 1
        q["tasks"].append({"id": tid, "job": job.id, "state": "queued", "ranks": ranks})
        return tid

    # ------------------------------------------------------------ the interface
    def submit(self, jobs: list[JobDir], run: dict, *, experiment: str | None = None,
               pretend: bool = False, max_parallel: int | None = None,
               ranks: int | None = None) -> Submission:
        n_ranks = int(ranks or run.get("ranks", 1))
        if pretend:
            return Submission(f"would queue {_n(jobs)} in {self.queue_path}: "
                              + ", ".join(j.id for j in jobs))
        with self._queue() as q:
            ids = [self._enqueue(q, j, n_ranks) for j in jobs]
        for j, tid in zip(jobs, ids):
            self.mark(j, tid)
        return Submission(f"queued {_n(jobs)} in the fake scheduler: "
                          + ", ".join(f"{j.id} as {tid}" for j, tid in zip(jobs, ids)))

    def query(self) -> Queue | None:
        if os.environ.get(QUERY_ENV) == "fail":
            return None
        return {t["id"]: t["state"] for t in self.tasks()}

    def cancel(self, job: JobDir, queue: Queue | None) -> str | None:
        sid = self.task_id(job)
        if not sid:
            return None
        if queue is None:
            if job.effective_status() in ("done", "failed"):
                return None
            return f"the fake queue could not be read: task {sid} not cancelled"
        if sid not in queue:
            return None
        with self._queue() as q:
            q["tasks"] = [t for t in q["tasks"] if t["id"] != sid]
        if not job.is_locked():
            job.update_state(scheduler_job_id=None)
        return f"fake task {sid} cancelled"

    # ------------------------------------------------------------ running the queue
    def run_queue(self, max_tasks: int | None = None) -> dict[str, int]:
        """Run the queued tasks one after another (and those that requeue themselves) until
        the queue holds none, or ``max_tasks`` have run; returns job id -> last exit code."""
        from jobs.jobdir import JobDir
        from jobs.runner import EXIT_INTERRUPTED
        codes: dict[str, int] = {}
        ran = 0
        while max_tasks is None or ran < max_tasks:
            with self._queue() as q:
                task = next((t for t in q["tasks"] if t["state"] == "queued"), None)
                if task is None:
                    break
                task["state"] = "running"
            job = JobDir(self.root / task["job"])
            if not (job.path / "spec.json").exists():
                self._drop(task["id"])
                continue
            with open(job.path / "runner.out", "a") as log:
                proc = subprocess.Popen(runner_command(job.id, self.root, task["ranks"]),
                                        stdout=log, stderr=subprocess.STDOUT)
                try:
                    rc = proc.wait()
                except KeyboardInterrupt:       # the runner got the SIGINT too: it checkpoints
                    proc.wait()
                    self._drop(task["id"], back=True)
                    raise
            ran += 1
            codes[job.id] = rc
            self._drop(task["id"])
            if rc == EXIT_INTERRUPTED and not (job.path / "cancel").exists():
                with self._queue() as q:
                    tid = self._enqueue(q, job, task["ranks"])
                self.mark(job, tid)
            self.echo(f"{job.id}: {job.read_state().get('status')} (exit {rc})")
        return codes

    def _drop(self, task_id: str, back: bool = False) -> None:
        """Remove a task from the queue (``back``: make it queued again instead)."""
        with self._queue() as q:
            if back:
                for t in q["tasks"]:
                    if t["id"] == task_id:
                        t["state"] = "queued"
            else:
                q["tasks"] = [t for t in q["tasks"] if t["id"] != task_id]


def main(argv: list[str] | None = None) -> int:
    """``python -m dembatch.schedulers fake run|show [--root R] [--max-tasks N]``."""
    ap = argparse.ArgumentParser(prog="python -m dembatch.schedulers fake",
                                 description="Run or show the fake scheduler's queue.")
    ap.add_argument("action", choices=("run", "show"))
    ap.add_argument("--root", default=None, help="jobs root (default: $DEMBATCH_ROOT or ./jobs)")
    ap.add_argument("--max-tasks", type=int, default=None, help="run at most this many tasks")
    args = ap.parse_args(argv)
    root = Path(args.root or os.environ.get("DEMBATCH_ROOT") or "jobs").resolve()
    fake = FakeScheduler(root)
    if args.action == "show":
        for t in fake.tasks():
            print(f"{t['id']} {t['job']} {t['state']}")
        return 0
    try:
        codes = fake.run_queue(args.max_tasks)
    except KeyboardInterrupt:
        return 130
    from jobs.runner import EXIT_DONE
    return 0 if all(c == EXIT_DONE for c in codes.values()) else 1

