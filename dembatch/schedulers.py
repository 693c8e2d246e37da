"""Schedulers: how jobs get run.

LocalScheduler runs `dembatch run JOB` subprocesses, at most max_parallel at once, showing one
progress line; Ctrl-C (SIGINT) or SIGTERM makes every running job checkpoint and stop (they can
be resumed). SlurmScheduler writes an sbatch job-array script (one array task per job, the
task index mapped to a job id through a manifest file in the jobs root), asks SLURM to send
SIGUSR1 some time before the limit, and resubmits just the task whose runner exits with
EXIT_INTERRUPTED (a new allocation continues from the checkpoint; SLURM's own requeue would
hold it for two minutes). ``slurm_queue`` reads SLURM's view (squeue) with a timeout.
"""
from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from jobs.jobdir import JobDir, write_json_atomic
from jobs.runner import EXIT_INTERRUPTED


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
    cmd = [sys.executable, "-m", "dembatch.cli", "run", job_id, "--root", str(root)]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    return cmd


class LocalScheduler:
    name = "local"

    def __init__(self, root: Path, max_parallel: int | None = None, echo=print,
                 ranks: int | None = None):
        self.root = Path(root)
        self.ranks = ranks   # MPI ranks per job; None: each job's run.ranks
        self.max_parallel = max(1, int(max_parallel or os.cpu_count() or 1))
        self.echo = echo

    def run(self, jobs: list[JobDir]) -> dict[str, int]:
        """Run the jobs; returns job id -> exit code."""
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
                while queue and len(running) < self.max_parallel and not stopping:
                    j = queue.pop(0)
                    log = open(j.path / "runner.out", "a")
                    ranks = self.ranks or int(j.spec.get("run", {}).get("ranks", 1))
                    running[j.id] = (subprocess.Popen(runner_command(j.id, self.root, ranks),
                                                      stdout=log, stderr=subprocess.STDOUT),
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
                    parts = []
                    for jid, (_, j) in running.items():
                        st = j.read_state()
                        frac = min(1.0, (st.get("step") or 0) / (st.get("total_steps") or 1))
                        bar = "#" * int(10 * frac)
                        parts.append(f"{jid} [{bar:<10s}] {100.0 * frac:5.1f}%")
                    line = "running: " + "  ".join(parts) + \
                        (f"  (+{len(queue)} queued)" if queue else "")
                    if tty:
                        sys.stdout.write("\r" + line[:200].ljust(80))
                        sys.stdout.flush()
                    else:
                        self.echo(line)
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


def parse_time_limit(text: str) -> int:
    """SLURM time ([D-]HH:MM:SS, HH:MM:SS, MM:SS or minutes) in seconds."""
    m = re.fullmatch(r"(?:(\d+)-)?(\d+):(\d\d):(\d\d)", text)
    if m:
        d, h, mi, s = (int(g or 0) for g in m.groups())
        return ((d * 24 + h) * 60 + mi) * 60 + s
    m = re.fullmatch(r"(\d+):(\d\d)", text)
    if m:
        return int(m.group(1)) * 60 + int(m.group(2))
    if re.fullmatch(r"\d+", text):
        return int(text) * 60
    raise ValueError(f"SLURM time limit must be [D-]HH:MM:SS, MM:SS or minutes, got {text!r}")


class SlurmScheduler:
    name = "slurm"

    def __init__(self, root: Path):
        self.root = Path(root)

    def script(self, experiment: str, jobs: list[JobDir], run: dict, manifest: Path,
               script: Path) -> str:
        slurm = run.get("slurm", {})
        ranks = int(run.get("ranks", 1))
        limit = int(slurm.get("array_limit", 0) or 0)
        signal_s = int(slurm.get("signal_seconds", 120))
        lines = [
            "#!/bin/bash",
            f"#SBATCH --job-name=dembatch-{experiment}",
            f"#SBATCH --array=0-{len(jobs) - 1}" + (f"%{limit}" if limit else ""),
            f"#SBATCH --ntasks={ranks}",
            f"#SBATCH --time={slurm.get('time', '01:00:00')}",
            f"#SBATCH --signal=B:USR1@{signal_s}",
            "#SBATCH --requeue",
            f"#SBATCH --output={self.root}/slurm/%A_%a.out",
        ]
        if slurm.get("partition"):
            lines.append(f"#SBATCH --partition={slurm['partition']}")
        if slurm.get("account"):
            lines.append(f"#SBATCH --account={slurm['account']}")
        py = shlex.quote(sys.executable)
        root = shlex.quote(str(self.root))
        mpi = shlex.quote(str(slurm.get("mpi") or "pmi2"))
        launcher = f"srun --mpi={mpi} --ntasks={ranks} " if ranks > 1 else ""
        lines += [
            "",
            "# one array task = one dembatch job; the manifest maps task index -> job id",
            f"JOB=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {shlex.quote(str(manifest))})",
            "# SLURM sends SIGUSR1 to this shell before the time limit (and SIGTERM at it): pass",
            "# them on, so the runner checkpoints and exits with code 75; the runner ignores",
            "# USR1 until it has installed its handler",
            "trap '' USR1",
            f"{launcher}{py} -m dembatch.cli run \"$JOB\" --root {root} &",
            "child=$!",
            "trap 'kill -USR1 $child 2>/dev/null' USR1",
            "trap 'kill -TERM $child 2>/dev/null' TERM",
            "wait $child",
            "rc=$?",
            "while kill -0 $child 2>/dev/null; do wait $child; rc=$?; done",
            "# unless `dembatch cancel` asked this job to stop (it leaves a cancel file)",
            f"if [ $rc -eq {EXIT_INTERRUPTED} ] && [ ! -e {root}/\"$JOB\"/cancel ]; then",
            "  # continue in a new allocation: resubmit just this task (no requeue delay)",
            f"  new=$(sbatch --parsable --array=$SLURM_ARRAY_TASK_ID {shlex.quote(str(script))})",
            f"  {py} -m dembatch.cli slurm-mark \"$JOB\" \"${{new%%;*}}_$SLURM_ARRAY_TASK_ID\" "
            f"--root {root}",
            "fi",
            "exit $rc",
            "",
        ]
        return "\n".join(lines)

    def submit(self, experiment: str, jobs: list[JobDir], run: dict,
               pretend: bool = False) -> str:
        """Write the manifest and script; unless pretend, sbatch it and record the SLURM ids.
        Returns the script text (pretend) or the SLURM job id."""
        (self.root / "slurm").mkdir(parents=True, exist_ok=True)
        stamp = time.strftime("%Y%m%d-%H%M%S")
        manifest = self.root / "slurm" / f"{experiment}-{stamp}.jobs"
        script = self.root / "slurm" / f"{experiment}-{stamp}.sh"
        text = self.script(experiment, jobs, run, manifest, script)
        if pretend:
            return text
        manifest.write_text("".join(j.id + "\n" for j in jobs))
        script.write_text(text)
        sbatch = shutil.which("sbatch")
        if sbatch is None:
            raise RuntimeError("sbatch not found: SLURM is not installed here (use "
                               "--scheduler local, or --pretend to see the script)")
        out = subprocess.run([sbatch, "--parsable", str(script)], capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError("sbatch refused the job array: "
                               + (out.stderr.strip().splitlines() or ["no message"])[-1])
        slurm_id = out.stdout.strip().split(";")[0]
        for k, j in enumerate(jobs):
            j.update_state(scheduler_job_id=f"{slurm_id}_{k}")
        write_json_atomic(self.root / "slurm" / f"{experiment}-{stamp}.json",
                          {"slurm_job_id": slurm_id, "jobs": [j.id for j in jobs]})
        return slurm_id


def slurm_queue(timeout: float = 10.0) -> dict[str, str] | None:
    """SLURM's state of every queued or running array task ("123_4" -> "PENDING", ...);
    None when squeue is missing, slow or failing."""
    squeue = shutil.which("squeue")
    if squeue is None:
        return None
    try:
        out = subprocess.run([squeue, "-h", "-r", "-o", "%i %T"], capture_output=True, text=True,
                             timeout=timeout)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    states = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2:
            states[parts[0]] = parts[1]
    return states
