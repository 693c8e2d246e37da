"""The resumable run loop of one job.

``run_job(job)``: takes the job's lock (or exits at once with EXIT_LOCKED), continues from the
newest valid checkpoint (or builds the scenario), cuts series.h5 back to that step, runs to the
end writing a checkpoint every run.checkpoint_every steps (the last two are kept), and on
SIGTERM, SIGINT or SIGUSR1 (SLURM's warning before the time limit) writes a checkpoint at the
next step boundary and exits with EXIT_INTERRUPTED. The state file follows every change.

On several MPI ranks (launched as ``mpiexec -n N dembatch run JOB`` or ``srun``), every rank runs
the same loop on its part of the domain (engine.parallel); rank 0 alone holds the lock and writes
the state, log, series and checkpoints (gathered from all ranks). A signal to any rank is seen
by all at the next step (one collective test per step), so they write one checkpoint and exit
together with EXIT_INTERRUPTED.
"""
from __future__ import annotations

import os
import signal
import socket
import sys
import time
import traceback

from engine.checkpoint import CheckpointError, load_checkpoint, load_newest_valid, save_checkpoint
from engine.parallel import make_parallel, world
from engine.parallel.comm import any_rank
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
    if sim.comm is not None:
        whole = sim.global_simulation()     # collective; the whole state on rank 0
        if not sim.is_root:
            return
    else:
        whole = sim
    series.flush()
    save_checkpoint(whole, job.checkpoint_path(sim.step), scenario=job.spec["scenario"],
                    meta={"job_id": job.id, "hash": job.spec["hash"],
                          "ranks": 1 if sim.comm is None else sim.size})
    job.rotate_checkpoints(2)
    job.update_state(checkpoint_step=sim.step, checkpoint_time=time.time(), step=sim.step,
                     heartbeat=time.time())
    job.log(f"checkpoint at step {sim.step}")


def run_job(job: JobDir, progress=None, comm=None) -> int:
    """Run (or continue) one job in this process — or, under an MPI launcher, on all its ranks
    together (``comm``: default the launcher's world); returns the exit code (the same on
    every rank)."""
    comm = comm if comm is not None else world()
    if comm is not None:
        return _run_job_ranks(job, progress, comm)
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
                         total_steps=total, last_error=None, ranks=1,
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


def _run_job_ranks(job: JobDir, progress, comm) -> int:
    """run_job on the ranks of ``comm``: rank 0 locks and writes, every rank computes."""
    root = comm.Get_rank() == 0
    verdict = None
    if root:
        if not job.try_lock():
            print(f"{job.id}: already being run by {job.lock_holder()}; not starting it twice")
            verdict = EXIT_LOCKED
        elif job.read_state().get("status") == "done":
            print(f"{job.id}: already done")
            verdict = EXIT_DONE
    verdict = comm.bcast(verdict, root=0)
    if verdict is not None:
        if root and verdict == EXIT_DONE:
            job.unlock()
        return verdict
    in_loop = [False]
    try:
        spec = job.spec
        total = int(spec["params"]["time.steps"])
        every = int(spec["run"].get("checkpoint_every") or max(1, total // 10))
        if root:
            state = job.read_state()
            job.update_state(status="running", attempts=int(state.get("attempts") or 0) + 1,
                             host=socket.gethostname(), pid=os.getpid(), heartbeat=time.time(),
                             total_steps=total, last_error=None, ranks=comm.Get_size(),
                             scheduler_job_id=_slurm_id() or state.get("scheduler_job_id"))
        return _run(job, spec, total, every, progress if root else None, comm, in_loop)
    except Exception as exc:  # noqa: BLE001 - any failure is recorded and reported
        msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
        if root:
            job.update_state(status="failed", last_error=msg, heartbeat=time.time())
            job.log("failed: " + msg + "\n" + traceback.format_exc())
            print(f"{job.id}: failed: {msg}")
        else:
            print(f"{job.id}: rank {comm.Get_rank()} failed: {msg}", file=sys.stderr)
        if in_loop[0]:
            # the other ranks wait in a collective for this one: end them all
            sys.stdout.flush()
            comm.Abort(EXIT_FAILED)
        return EXIT_FAILED
    finally:
        if root:
            job.unlock()


def _load_or_build(job, spec, comm):
    """The newest valid checkpoint (rank 0 chooses, every rank reads it) or a new build."""
    scenario = SCENARIOS[spec["scenario"]]
    root = comm is None or comm.Get_rank() == 0
    sim, chosen = None, None
    ckpts = job.checkpoints() if root else []
    if ckpts:
        try:
            sim, chosen, skipped = load_newest_valid(ckpts, scenario=spec["scenario"])
            for p, why in skipped:
                job.log(f"skipped checkpoint {p}: {why}")
            job.log(f"resuming from {os.path.basename(chosen)} at step {sim.step}")
        except CheckpointError as exc:
            job.log(f"no usable checkpoint ({exc}); starting again")
    if comm is not None:
        chosen = comm.bcast(chosen, root=0)
        if chosen is not None and not root:
            sim = load_checkpoint(chosen, scenario=spec["scenario"])
    if sim is None:
        if root:
            job.series_path.unlink(missing_ok=True)
        sim = scenario.build(spec["params"])
        if root:
            job.log("built the scenario from its parameters")
    if comm is not None:
        dims = spec["run"].get("mpi_dims")
        sim = make_parallel(sim, comm, dims)
        if root:
            job.log(f"running on {sim.decomposition.describe()}")
    return sim


class _NoSeries:
    def flush(self):
        pass

    def close(self):
        pass


def _run(job, spec, total, every, progress, comm=None, in_loop=None) -> int:
    sim = _load_or_build(job, spec, comm)
    root = sim.is_root
    if root:
        series = SeriesFile(job.series_path)
        series.truncate_after(sim.step)
        attach(sim, series)
    else:
        series = _NoSeries()
    if in_loop is not None:
        in_loop[0] = True
    last_beat = time.time()
    try:
        with _Signals() as sig:
            sim.start()
            while sim.step < total:
                sim.step_once()
                if progress is not None:
                    progress(sim.step, total)
                stop = sig.received if comm is None else (
                    any_rank(comm, sig.received is not None) and (sig.received or "a signal "
                                                                  "to another rank"))
                if stop:
                    _checkpoint(job, sim, series)
                    if root:
                        job.update_state(status="interrupted", step=sim.step)
                        job.log(f"interrupted by {stop} at step {sim.step}")
                        print(f"{job.id}: {stop}: checkpointed at step {sim.step}, "
                              f"resume with: dembatch resume {job.id}", flush=True)
                    return EXIT_INTERRUPTED
                if sim.step % every == 0 and sim.step < total:
                    _checkpoint(job, sim, series)
                now = time.time()
                if root and now - last_beat > HEARTBEAT_SECONDS:
                    job.update_state(step=sim.step, heartbeat=now)
                    last_beat = now
            _checkpoint(job, sim, series)
    finally:
        series.close()
    if root:
        job.update_state(status="done", step=sim.step, heartbeat=time.time())
        job.log("done")
    return EXIT_DONE
