"""The resumable run loop of one job.

``run_job(job)``: takes the job's lock (or exits at once with EXIT_LOCKED), continues from the
newest valid checkpoint (or builds the scenario), cuts series.h5 back to that step, runs to the
end writing a checkpoint every run.checkpoint_every steps (the last two are kept), and on
SIGTERM, SIGINT or SIGUSR1 (SLURM's warning before the time limit) writes a checkpoint at the
next step boundary and exits with EXIT_INTERRUPTED. The state file follows every change.
"""
from __future__ import annotations

import os
import signal
import socket
import time
import traceback

from engine.checkpoint import CheckpointError, load_newest_valid, save_checkpoint
from engine.scenarios import SCENARIOS
from engine.series import SeriesFile, attach
from jobs.jobdir import JobDir

EXIT_DONE = 0
EXIT_FAILED = 1
EXIT_INTERRUPTED = 75     # EX_TEMPFAIL: the scheduler layer requeues on it
EXIT_LOCKED = 73          # EX_CANTCREAT: another runner holds the job

HEARTBEAT_SECONDS = 1.0  # how often state.json gets the current step


class _Signals:
    def __init__(self):
        self.received = None
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGUSR1):
            self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame):
        self.received = signal.Signals(signum).name

    def __exit__(self, *exc):
        for sig, h in self._old.items():
            signal.signal(sig, h)


def _slurm_id() -> str | None:
    arr, task = os.environ.get("SLURM_ARRAY_JOB_ID"), os.environ.get("SLURM_ARRAY_TASK_ID")
    if arr and task:
        return f"{arr}_{task}"
    return os.environ.get("SLURM_JOB_ID")


def _checkpoint(job: JobDir, sim, series) -> None:
    series.flush()
    save_checkpoint(sim, job.checkpoint_path(sim.step), scenario=job.spec["scenario"],
                    meta={"job_id": job.id, "hash": job.spec["hash"]})
    job.rotate_checkpoints(2)
    job.update_state(checkpoint_step=sim.step, checkpoint_time=time.time(), step=sim.step,
                     heartbeat=time.time())
    job.log(f"checkpoint at step {sim.step}")


def run_job(job: JobDir, progress=None) -> int:
    """Run (or continue) one job in this process; returns the exit code."""
    if not job.try_lock():
        print(f"{job.id}: already being run by {job.lock_holder()}; not starting it twice")
        return EXIT_LOCKED
    try:
        state = job.read_state()
        if state.get("status") == "done":
            print(f"{job.id}: already done")
            return EXIT_DONE
        spec = job.spec
        total = int(spec["params"]["time.steps"])
        every = int(spec["run"].get("checkpoint_every") or max(1, total // 10))
        job.update_state(status="running", attempts=int(state.get("attempts") or 0) + 1,
                         host=socket.gethostname(), pid=os.getpid(), heartbeat=time.time(),
                         total_steps=total, last_error=None,
                         scheduler_job_id=_slurm_id() or state.get("scheduler_job_id"))
        return _run(job, spec, total, every, progress)
    except Exception as exc:  # noqa: BLE001 - any failure is recorded and reported
        msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
        job.update_state(status="failed", last_error=msg, heartbeat=time.time())
        job.log("failed: " + msg + "\n" + traceback.format_exc())
        print(f"{job.id}: failed: {msg}")
        return EXIT_FAILED
    finally:
        job.unlock()


def _run(job, spec, total, every, progress) -> int:
    scenario = SCENARIOS[spec["scenario"]]
    sim = None
    ckpts = job.checkpoints()
    if ckpts:
        try:
            sim, path, skipped = load_newest_valid(ckpts, scenario=spec["scenario"])
            for p, why in skipped:
                job.log(f"skipped checkpoint {p}: {why}")
            job.log(f"resuming from {os.path.basename(path)} at step {sim.step}")
        except CheckpointError as exc:
            job.log(f"no usable checkpoint ({exc}); starting again")
    if sim is None:
        job.series_path.unlink(missing_ok=True)
        sim = scenario.build(spec["params"])
        job.log("built the scenario from its parameters")
    series = SeriesFile(job.series_path)
    series.truncate_after(sim.step)
    attach(sim, series)
    last_beat = time.time()
    try:
        with _Signals() as sig:
            sim.start()
            while sim.step < total:
                sim.step_once()
                if progress is not None:
                    progress(sim.step, total)
                if sig.received:
                    _checkpoint(job, sim, series)
                    job.update_state(status="interrupted", step=sim.step)
                    job.log(f"interrupted by {sig.received} at step {sim.step}")
                    print(f"{job.id}: {sig.received}: checkpointed at step {sim.step}, "
                          f"resume with: dembatch resume {job.id}")
                    return EXIT_INTERRUPTED
                if sim.step % every == 0 and sim.step < total:
                    _checkpoint(job, sim, series)
                now = time.time()
                if now - last_beat > HEARTBEAT_SECONDS:
                    job.update_state(step=sim.step, heartbeat=now)
                    last_beat = now
            _checkpoint(job, sim, series)
    finally:
        series.close()
    job.update_state(status="done", step=sim.step, heartbeat=time.time())
    job.log("done")
    return EXIT_DONE
