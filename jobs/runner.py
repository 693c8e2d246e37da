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
from engine.parallel.comm import Team
from engine.record import add_records
from engine.scenarios import SCENARIOS
from engine.series import SeriesFile, attach
from jobs.jobdir import JobDir

EXIT_DONE = 0
EXIT_FAILED = 1
EXIT_INTERRUPTED = 75     # EX_TEMPFAIL: the scheduler layer requeues on it
EXIT_LOCKED = 73          # EX_CANTCREAT: another runner holds the job
EXIT_SPEC = 65            # EX_DATAERR: spec.json no longer matches its hash (edited by hand)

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
    whole = sim.global_simulation()     # collective on ranks; the whole state on rank 0
    if not sim.is_root:
        return
    series.flush()
    save_checkpoint(whole, job.checkpoint_path(sim.step), scenario=job.spec["scenario"],
                    meta={"job_id": job.id, "hash": job.spec["hash"], "ranks": sim.n_ranks})
    job.rotate_checkpoints(2)
    job.update_state(checkpoint_step=sim.step, checkpoint_time=time.time(), step=sim.step,
                     heartbeat=time.time())
    job.log(f"checkpoint at step {sim.step}")


def _refusal(job: JobDir) -> int | None:
    """Why this runner must not start (its exit code), or None: the lock is taken (EXIT_LOCKED),
    the job is done, or its spec no longer matches its hash (EXIT_SPEC). Rank 0 only; on
    EXIT_DONE and EXIT_SPEC it holds the lock."""
    if not job.try_lock():
        print(f"{job.id}: already being run by {job.lock_holder()}; not starting it twice")
        return EXIT_LOCKED
    if job.read_state().get("status") == "done":
        print(f"{job.id}: already done")
        return EXIT_DONE
    problem = job.spec_problem()
    if problem:
        job.update_state(last_error=problem)
        job.log("refused: " + problem)
        print(f"error: {problem}")
        return EXIT_SPEC
    return None


def run_job(job: JobDir, progress=None, comm=None) -> int:
    """Run (or continue) one job in this process — or, under an MPI launcher, on all its ranks
    together (``comm``: default the launcher's world); returns the exit code (the same on
    every rank). Rank 0 holds the lock and writes; every rank computes."""
    team = Team(comm if comm is not None else world())
    verdict = _refusal(job) if team.root else None
    verdict = team.bcast(verdict)
    if verdict is not None:
        if team.root and verdict != EXIT_LOCKED:
            job.unlock()
        return verdict
    in_loop = [False]
    try:
        spec = job.spec
        total = int(spec["params"]["time.steps"])
        every = int(spec["run"].get("checkpoint_every") or max(1, total // 10))
        if team.root:
            state = job.read_state()
            job.update_state(status="running", attempts=int(state.get("attempts") or 0) + 1,
                             host=socket.gethostname(), pid=os.getpid(), heartbeat=time.time(),
                             total_steps=total, last_error=None, ranks=team.size,
                             scheduler_job_id=_slurm_id() or state.get("scheduler_job_id"))
        return _run(job, spec, total, every, progress if team.root else None, team, in_loop)
    except Exception as exc:  # noqa: BLE001 - any failure is recorded and reported
        msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
        if team.root:
            job.update_state(status="failed", last_error=msg, heartbeat=time.time())
            job.log("failed: " + msg + "\n" + traceback.format_exc())
            print(f"{job.id}: failed: {msg}")
        else:
            print(f"{job.id}: rank {team.rank} failed: {msg}", file=sys.stderr)
        if in_loop[0] and team.size > 1:
            # the other ranks wait in a collective for this one: end them all
            sys.stdout.flush()
            team.abort(EXIT_FAILED)
        return EXIT_FAILED
    finally:
        if team.root:
            job.unlock()


def _load_or_build(job, spec, team):
    """The newest valid checkpoint (rank 0 chooses, every rank reads it) or a new build, split
    over the team's ranks."""
    scenario = SCENARIOS[spec["scenario"]]
    sim, chosen = None, None
    ckpts = job.checkpoints() if team.root else []
    if ckpts:
        try:
            sim, chosen, skipped = load_newest_valid(ckpts, scenario=spec["scenario"])
            for p, why in skipped:
                job.log(f"skipped checkpoint {p}: {why}")
            job.log(f"resuming from {os.path.basename(chosen)} at step {sim.step}")
        except CheckpointError as exc:
            job.log(f"no usable checkpoint ({exc}); starting again")
    chosen = team.bcast(chosen)
    if chosen is not None and sim is None:
        sim = load_checkpoint(chosen, scenario=spec["scenario"])
    if sim is None:
        if team.root:
            job.series_path.unlink(missing_ok=True)
        sim = scenario.build(spec["params"])
        if team.root:
            job.log("built the scenario from its parameters")
    # the experiment's [record] entries (a checkpoint has them already)
    add_records(sim, spec.get("record") or [], int(spec["params"]["time.steps"]),
                int(spec["params"].get("time.save_every", 1)))
    if team.size > 1:
        sim = make_parallel(sim, team.comm, spec["run"].get("mpi_dims"))
        if team.root:
            job.log(f"running on {sim.decomposition.describe()}")
    return sim


class _NoSeries:
    def flush(self):
        pass

    def close(self):
        pass


def _run(job, spec, total, every, progress, team, in_loop) -> int:
    sim = _load_or_build(job, spec, team)
    root = team.root
    if root:
        series = SeriesFile(job.series_path)
        series.truncate_after(sim.step)
        attach(sim, series)
    else:
        series = _NoSeries()
    in_loop[0] = True
    last_beat = time.time()
    try:
        with _Signals() as sig:
            sim.start()
            while sim.step < total:
                sim.step_once()
                if progress is not None:
                    progress(sim.step, total)
                stop = team.any(sig.received is not None) and (
                    sig.received or "a signal to another rank")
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
