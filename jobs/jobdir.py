"""Job directories.

<root>/<job_id>/
  spec.json        frozen at creation: job_id, experiment, scenario, params (resolved), varied,
                   hash, run settings, dembatch version, git commit, created
  state.json       changing: status (pending / running / interrupted / done / failed), step,
                   total_steps, attempts, heartbeat, host, pid, scheduler (the name of the
                   scheduler that queued it; none with a scheduler_job_id: SLURM),
                   scheduler_job_id, last_error, checkpoint_step, checkpoint_time
  lock             held (flock) by a live runner; the kernel releases it when the process dies
  ckpt_<step>.h5   the last two checkpoints
  series.h5        the saver series
  log.txt
Every write goes to a temporary file that is then renamed over the target.
"""
from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
import socket
import tempfile
import time
from pathlib import Path

from engine.atomic import write_bytes_atomic, write_text_atomic

__all__ = ["JobDir", "JobRoot", "ID_RE", "STATUSES", "legacy_hash", "param_hash",
           "write_json_atomic", "write_bytes_atomic", "write_text_atomic"]

STATUSES = ("pending", "running", "interrupted", "done", "failed")
ID_RE = re.compile(r"^job(\d+)$")


class JobLocked(RuntimeError):
    """Another live process holds the job's lock."""


def write_json_atomic(path: Path, data) -> None:
    """``data`` as indented JSON (sorted keys), written atomically (engine/atomic.py)."""
    write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True))


def param_hash(scenario: str, params: dict) -> str:
    """Stable identity of one job: first 16 hex digits of the sha256 of
    ``json.dumps({"scenario": scenario, "params": params}, sort_keys=True)`` (floats as repr).
    ``params`` are the resolved simulation parameters only: run and analysis settings are not
    part of a job's identity."""
    text = json.dumps({"scenario": scenario, "params": params}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: prefix of the job parameters that older versions kept analysis settings under
LEGACY_ANALYSIS_PREFIX = "analysis."


def legacy_hash(spec: dict) -> str | None:
    """For a job made by an older version whose params hold analysis settings
    (``analysis.*`` keys): the hash of its params without them, i.e. the hash the same point
    has now; None for any other job."""
    params = spec.get("params") or {}
    if not any(k.startswith(LEGACY_ANALYSIS_PREFIX) for k in params):
        return None
    kept = {k: v for k, v in params.items() if not k.startswith(LEGACY_ANALYSIS_PREFIX)}
    return param_hash(spec.get("scenario"), kept)


class JobDir:
    def __init__(self, path):
        self.path = Path(path)
        self.id = self.path.name
        self._spec = None
        self._lock_fh = None

    # ------------------------------------------------------------ spec and state
    @property
    def spec(self) -> dict:
        if self._spec is None:
            self._spec = json.loads((self.path / "spec.json").read_text())
        return self._spec

    def spec_problem(self) -> str | None:
        """None if spec.json still matches the hash it was created with, else a one-line
        message (a job's parameters are its identity: they are frozen)."""
        spec = self.spec
        if "hash" not in spec or "params" not in spec or "scenario" not in spec:
            return f"{self.id}: {self.path / 'spec.json'} lacks its scenario, params or hash"
        actual = param_hash(spec["scenario"], spec["params"])
        if actual != spec["hash"]:
            return (f"{self.id}: {self.path / 'spec.json'} was edited: its parameters no "
                    f"longer match the job's hash {spec['hash']} (now {actual}); restore it, "
                    f"or change the experiment and submit it, which makes a new job")
        return None

    def set_record(self, record: list) -> bool:
        """Give a job that has not started yet other ``[record]`` entries (they are not part
        of its identity); False, changing nothing, once it has started (it records what it
        started with) or while a runner holds it."""
        if not self.try_lock():
            return False
        try:
            state = self.read_state()
            if state.get("status") != "pending" or state.get("attempts") or self.checkpoints():
                return False
            spec = dict(self.spec, record=list(record))
            write_json_atomic(self.path / "spec.json", spec)
            self._spec = spec
            return True
        finally:
            self.unlock()

    def read_state(self) -> dict:
        try:
            return json.loads((self.path / "state.json").read_text())
        except (OSError, ValueError):
            return {"status": "failed", "last_error": "state.json is missing or unreadable"}

    def update_state(self, **changes) -> dict:
        state = self.read_state()
        state.update(changes)
        write_json_atomic(self.path / "state.json", state)
        return state

    # ------------------------------------------------------------ lock
    def try_lock(self) -> bool:
        """Take the job's lock without waiting; False if a live process holds it."""
        fh = open(self.path / "lock", "a+")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.close()
            return False
        fh.seek(0)
        fh.truncate()
        fh.write(f"{socket.gethostname()} {os.getpid()}\n")
        fh.flush()
        self._lock_fh = fh
        return True

    def unlock(self) -> None:
        if self._lock_fh is not None:
            fcntl.flock(self._lock_fh.fileno(), fcntl.LOCK_UN)
            self._lock_fh.close()
            self._lock_fh = None

    def is_locked(self) -> bool:
        """True while a live runner holds the lock (checked without disturbing it)."""
        if self._lock_fh is not None:
            return True
        try:
            fh = open(self.path / "lock", "a+")
        except OSError:
            return False
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        else:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
            return False
        finally:
            fh.close()

    def lock_holder(self) -> str:
        try:
            return (self.path / "lock").read_text().strip() or "another process"
        except OSError:
            return "another process"

    def effective_status(self) -> str:
        """The status, with a "running" job whose runner has died reported as interrupted."""
        st = self.read_state().get("status", "failed")
        if st == "running" and not self.is_locked():
            return "interrupted"
        return st

    # ------------------------------------------------------------ files
    def checkpoints(self) -> list[Path]:
        def step(p: Path) -> int:
            m = re.match(r"ckpt_(\d+)\.h5$", p.name)
            return int(m.group(1)) if m else -1
        return sorted((p for p in self.path.glob("ckpt_*.h5") if step(p) >= 0), key=step)

    def checkpoint_path(self, step: int) -> Path:
        return self.path / f"ckpt_{step:012d}.h5"

    def rotate_checkpoints(self, keep: int = 2) -> None:
        for p in self.checkpoints()[:-keep]:
            p.unlink(missing_ok=True)

    @property
    def series_path(self) -> Path:
        return self.path / "series.h5"

    def log(self, msg: str) -> None:
        with open(self.path / "log.txt", "a") as fh:
            fh.write(f"{time.strftime('%Y-%m-%d %H:%M:%S')} [{os.getpid()}] {msg}\n")


class JobRoot:
    """A jobs root: job1, job2, ... (ids never reused), created under an exclusive lock."""

    def __init__(self, path):
        self.path = Path(path)

    def jobs(self) -> list[JobDir]:
        if not self.path.is_dir():
            return []
        found = [(int(m.group(1)), p) for p in self.path.iterdir()
                 if (m := ID_RE.match(p.name)) and (p / "spec.json").exists()]
        return [JobDir(p) for _, p in sorted(found)]

    def of_experiment(self, name: str) -> list[JobDir]:
        """The jobs whose spec names experiment ``name``, in id order (jobs whose spec cannot
        be read are left out)."""
        out = []
        for j in self.jobs():
            try:
                if j.spec.get("experiment") == name:
                    out.append(j)
            except (OSError, ValueError):
                continue
        return out

    def job(self, job_id: str) -> JobDir:
        j = JobDir(self.path / job_id)
        if not ID_RE.match(job_id) or not (j.path / "spec.json").exists():
            raise KeyError(f"no job {job_id!r} in {self.path}")
        return j

    def _next_number(self) -> int:
        nums = [int(m.group(1)) for p in self.path.iterdir() if (m := ID_RE.match(p.name))]
        return max(nums, default=0) + 1

    def create(self, specs: list[dict]) -> tuple[list[JobDir], list[JobDir]]:
        """Make a job for every spec whose hash is new; returns (created, already there).
        A job of an older version whose params hold ``analysis.*`` keys also answers to the
        hash of its params without them (:func:`legacy_hash`)."""
        self.path.mkdir(parents=True, exist_ok=True)
        with open(self.path / ".lock", "a+") as lk:
            fcntl.flock(lk.fileno(), fcntl.LOCK_EX)
            by_hash = {}
            for j in self.jobs():
                by_hash[j.spec.get("hash")] = j
                legacy = legacy_hash(j.spec)
                if legacy is not None:
                    by_hash.setdefault(legacy, j)
            created, existing = [], []
            for spec in specs:
                if spec["hash"] in by_hash:
                    existing.append(by_hash[spec["hash"]])
                    continue
                job_id = f"job{self._next_number()}"
                tmp = Path(tempfile.mkdtemp(dir=self.path, prefix=f".{job_id}."))
                full = dict(spec, job_id=job_id)
                write_json_atomic(tmp / "spec.json", full)
                write_json_atomic(tmp / "state.json", {
                    "status": "pending", "step": 0,
                    "total_steps": int(spec["params"].get("time.steps", 0)), "attempts": 0,
                    "heartbeat": None, "host": None, "pid": None, "scheduler": None,
                    "scheduler_job_id": None, "last_error": None, "checkpoint_step": None,
                    "checkpoint_time": None})
                os.replace(tmp, self.path / job_id)
                j = JobDir(self.path / job_id)
                by_hash[spec["hash"]] = j
                created.append(j)
            return created, existing
