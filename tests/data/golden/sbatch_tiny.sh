#!/bin/bash
#SBATCH --job-name=dembatch-tiny
#SBATCH --array=0-2%4
#SBATCH --ntasks=1
#SBATCH --time=00:10:00
#SBATCH --signal=B:USR1@60
#SBATCH --requeue
#SBATCH --output=ROOT/slurm/%A_%a.out
#SBATCH --partition=short

# one array task = one dembatch job; the manifest maps task index -> job id
JOB=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" ROOT/slurm/tiny-STAMP.jobs)
# SLURM sends SIGUSR1 to this shell before the time limit: pass it on, so the
# runner checkpoints and exits with code 75, then requeue this task
PYTHON -m dembatch.cli run "$JOB" --root ROOT &
child=$!
trap 'kill -USR1 $child' USR1
wait $child
rc=$?
while kill -0 $child 2>/dev/null; do wait $child; rc=$?; done
if [ $rc -eq 75 ]; then
  scontrol requeue "${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
fi
exit $rc
