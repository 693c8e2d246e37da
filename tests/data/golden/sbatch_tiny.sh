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
# SLURM sends SIGUSR1 to this shell before the time limit (and SIGTERM at it): pass
# them on, so the runner checkpoints and exits with code 75; the runner ignores
# USR1 until it has installed its handler
trap '' USR1
PYTHON -m dembatch.cli run "$JOB" --root ROOT &
child=$!
trap 'kill -USR1 $child 2>/dev/null' USR1
trap 'kill -TERM $child 2>/dev/null' TERM
wait $child
rc=$?
while kill -0 $child 2>/dev/null; do wait $child; rc=$?; done
# unless `dembatch cancel` asked this job to stop (it leaves a cancel file)
if [ $rc -eq 75 ] && [ ! -e ROOT/"$JOB"/cancel ]; then
  # continue in a new allocation: resubmit just this task (no requeue delay)
  new=$(sbatch --parsable --array=$SLURM_ARRAY_TASK_ID ROOT/slurm/tiny-STAMP.sh)
  PYTHON -m dembatch.cli slurm-mark "$JOB" "${new%%;*}_$SLURM_ARRAY_TASK_ID" --root ROOT
fi
exit $rc

