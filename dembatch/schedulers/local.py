"""The local scheduler: run ``dembatch run JOB`` subprocesses on this machine, now.

At most ``max_parallel`` at once (default: the experiment's run.max_parallel, else the number
of cores), with one progress line; Ctrl-C (SIGINT) or SIGTERM makes every running job
checkpoint and stop (they can be resumed). It keeps no queue: ``submit`` returns when the
jobs have ended, and a job is "queued" here only while its runner holds the job's lock.
``cancel`` asks a runner on this machine (whoever started it) to checkpoint and stop.
"""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from dembatch.schedulers.base import Queue, Scheduler, Submission, register

if TYPE_CHECKING:
    from jobs.jobdir import JobDir


def mpiexec() -> str:
    """The MPI launcher for local runs: $DEMBATCH_MPIEXEC, else the mpiexec next to this
    Python (the mpich wheel's), else the first mpiexec on PATH."""
    env = os.environ.get("DEMBATCH_MPIEXEC")
    if env:
        return env
    here = Path(sys.executable).parent / "mpiexec"
    if here.exists():
        return str(here)
    found = shutil.which("mpiexec")
    if found is None:
        raise RuntimeError("a job with ranks > 1 needs mpiexec: pip install mpich (the "
                           "project's dependency) or set DEMBATCH_MPIEXEC")
    return found


def runner_command(job_id: str, root: Path, ranks: int = 1) -> list[str]:
    """The command that runs one job in a process of its own (under mpiexec for ranks > 1)."""
    cmd = [sys.executable, "-m", "dembatch.cli", "run", job_id, "--root", str(root)]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    return cmd


def job_ranks(job: JobDir, override: int | None = None) -> int:
    """MPI ranks for a job: the override, else its spec's run.ranks (1)."""
    return int(override or job.spec.get("run", {}).get("ranks", 1))


@register
class LocalScheduler(Scheduler):
    name = "local"
    summary = "run now"
    keeps_queue = False
    nothing_to_do = "nothing to run"

    def submit(self, jobs: list[JobDir], run: dict, *, experiment: str | None = None,
               pretend: bool = False, max_parallel: int | None = None,
               ranks: int | None = None) -> Submission:
        parallel = max(1, int(max_parallel or run.get("max_parallel") or os.cpu_count() or 1))
        if pretend:
            lines = [f"would run, {parallel} at once:"]
            lines += ["  " + " ".join(runner_command(j.id, self.root, job_ranks(j, ranks)))
                      for j in jobs]
            return Submission("\n".join(lines))
        return Submission(codes=self._run(list(jobs), parallel, ranks))

    def query(self) -> Queue | None:
        return {}

    def is_queued(self, job: JobDir, queue: Queue | None) -> bool:
        return job.is_locked()

    def view(self, job: JobDir, queue: Queue | None) -> str | None:
        return None

    def cancel(self, job: JobDir, queue: Queue | None) -> str | None:
        """SIGTERM to the job's runner if it runs on this machine: it checkpoints and stops."""
        st = job.read_state()
        if job.is_locked() and st.get("pid") and st.get("host") == socket.gethostname():
            try:
                os.kill(int(st["pid"]), signal.SIGTERM)
            except ProcessLookupError:
                return None
            return f"runner {st['pid']} asked to checkpoint and stop"
        return None

    # ------------------------------------------------------------ the run loop
    def _run(self, jobs: list[JobDir], max_parallel: int, ranks: int | None) -> dict[str, int]:
        """Run the jobs; returns job id -> exit code (EXIT_INTERRUPTED for jobs never
        started because of a stop)."""
        from jobs.runner import EXIT_INTERRUPTED
        queue = list(jobs)
        running: dict[str, tuple[subprocess.Popen, JobDir]] = {}
        codes: dict[str, int] = {}
        stopping = False
        tty = sys.stdout.isatty()

        def stop(*_):
            nonlocal stopping
            if not stopping:
                stopping = True
                for proc, _ in running.values():
                    if proc.poll() is None:
                        proc.send_signal(signal.SIGTERM)

        old_term = signal.signal(signal.SIGTERM, stop)
        last_line = 0.0
        try:
            while queue or running:
                while queue and len(running) < max_parallel and not stopping:
                    j = queue.pop(0)
                    log = open(j.path / "runner.out", "a")
                    cmd = runner_command(j.id, self.root, job_ranks(j, ranks))
                    running[j.id] = (subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT),
                                     j)
                    log.close()
                for jid, (proc, j) in list(running.items()):
                    rc = proc.poll()
                    if rc is not None:
                        codes[jid] = rc
                        del running[jid]
                        if tty:
                            sys.stdout.write("\r" + " " * 80 + "\r")
                        self.echo(f"{jid}: {j.read_state().get('status')} (exit {rc})")
                if time.time() - last_line > (1.0 if tty else 30.0) and running:
                    self._progress(running, len(queue), tty)
                    last_line = time.time()
                time.sleep(0.2)
        except KeyboardInterrupt:
            stop()
            for proc, _ in running.values():
                proc.wait()
            for jid, (proc, _j) in running.items():
                codes[jid] = proc.returncode
            if tty:
                sys.stdout.write("\n")
            self.echo("interrupted: running jobs checkpointed; continue with "
                      "`dembatch resume --all`")
            raise
        finally:
            signal.signal(signal.SIGTERM, old_term)
        if tty:
            sys.stdout.write("\n")
        for j in queue:
            codes.setdefault(j.id, EXIT_INTERRUPTED)
        return codes

    def _progress(self, running: dict, queued: int, tty: bool) -> None:
        parts = []
        for jid, (_, j) in running.items():
            st = j.read_state()
            frac = min(1.0, (st.get("step") or 0) / (st.get("total_steps") or 1))
            bar = "#" * int(10 * frac)
            parts.append(f"{jid} [{bar:<10s}] {100.0 * frac:5.1f}%")
        line = "running: " + "  ".join(parts) + (f"  (+{queued} queued)" if queued else "")
        if tty:
            sys.stdout.write("\r" + line[:200].ljust(80))
            sys.stdout.flush()
        else:
            self.echo(line)
