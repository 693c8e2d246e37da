"""The SLURM scheduler: one sbatch job array per submission.

``submit`` writes ``<root>/slurm/<experiment>-<stamp>.sh`` (one array task per job; the task
index is mapped to a job id through the manifest ``<experiment>-<stamp>.jobs`` beside it), asks
SLURM to send SIGUSR1 ``run.slurm.signal_seconds`` before the time limit, and calls sbatch.
A task whose runner exits with EXIT_INTERRUPTED (checkpointed on the signal) resubmits just
itself as a new one-task array, which continues from the checkpoint (SLURM's own requeue would
hold it for two minutes), and records its new id with ``dembatch slurm-mark``. ``query`` reads
squeue with a timeout; ``cancel`` scancels a queued or running task.
"""
from __future__ import annotations

import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from dembatch.schedulers.base import Queue, Scheduler, Submission, register

if TYPE_CHECKING:
    from jobs.jobdir import JobDir


@register
class SlurmScheduler(Scheduler):
    name = "slurm"
    summary = "an sbatch job array"
    query_timeout = 10.0     # seconds squeue may take before its view counts as unknown

    def script(self, experiment: str, jobs: list[JobDir], run: dict, manifest: Path,
               script: Path) -> str:
        """The sbatch script of one job array (golden-tested: tests/data/golden)."""
        from jobs.runner import EXIT_INTERRUPTED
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
            f"  {py} -m dembatch.cli {self.name}-mark \"$JOB\" "
            f"\"${{new%%;*}}_$SLURM_ARRAY_TASK_ID\" --root {root}",
            "fi",
            "exit $rc",
            "",
        ]
        return "\n".join(lines)

    def submit(self, jobs: list[JobDir], run: dict, *, experiment: str | None = None,
               pretend: bool = False, max_parallel: int | None = None,
               ranks: int | None = None) -> Submission:
        """Write the manifest and script; unless pretend, sbatch it and record the SLURM ids
        (``<array id>_<task index>``). The message is the script (pretend) or one line."""
        from jobs.jobdir import write_json_atomic
        experiment = experiment or jobs[0].spec.get("experiment") or "dembatch"
        (self.root / "slurm").mkdir(parents=True, exist_ok=True)
        stamp = time.strftime("%Y%m%d-%H%M%S")
        manifest = self.root / "slurm" / f"{experiment}-{stamp}.jobs"
        script = self.root / "slurm" / f"{experiment}-{stamp}.sh"
        text = self.script(experiment, jobs, run, manifest, script)
        if pretend:
            return Submission(text)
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
            self.mark(j, f"{slurm_id}_{k}")
        write_json_atomic(self.root / "slurm" / f"{experiment}-{stamp}.json",
                          {"slurm_job_id": slurm_id, "jobs": [j.id for j in jobs]})
        return Submission(f"submitted SLURM job array {slurm_id} ({len(jobs)} tasks)")

    def query(self) -> Queue | None:
        """SLURM's state of every queued or running array task ("123_4" -> "PENDING", ...);
        None when squeue is missing, slow or failing."""
        squeue = shutil.which("squeue")
        if squeue is None:
            return None
        try:
            out = subprocess.run([squeue, "-h", "-r", "-o", "%i %T"], capture_output=True,
                                 text=True, timeout=self.query_timeout)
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

    def cancel(self, job: JobDir, queue: Queue | None) -> str | None:
        """scancel the job's task if SLURM lists it (the batch shell passes SIGTERM on to the
        runner, which checkpoints; the cancel file keeps the task from resubmitting itself)."""
        sid = self.task_id(job)
        if not sid:
            return None
        if queue is None:
            if job.effective_status() in ("done", "failed"):
                return None
            return f"SLURM did not answer (squeue): task {sid} not cancelled (scancel {sid})"
        if sid not in queue:
            return None
        scancel = shutil.which("scancel")
        if scancel is None:
            return f"SLURM task {sid} is queued but scancel is not found here"
        subprocess.run([scancel, sid], capture_output=True, timeout=30)
        if not job.is_locked():
            job.update_state(scheduler_job_id=None)
        return f"SLURM task {sid} cancelled"
