"""Schedulers: how jobs get run — one interface (``base.Scheduler``), one registry.

``local`` runs jobs here and now, ``slurm`` submits an sbatch job array, ``fake`` keeps a queue
in a file under the jobs root that tests (and dry runs) run on demand. The command line's
``--scheduler`` choices are the names in ``SCHEDULERS``; importing this package registers the
three. ``mpiexec()`` and ``runner_command()`` are the one rule for launching a job's runner.
"""
from dembatch.schedulers.base import (
    SCHEDULERS,
    Owners,
    Queue,
    Scheduler,
    Submission,
    get_scheduler,
    register,
    scheduler_name,
)
from dembatch.schedulers.local import LocalScheduler, mpiexec, runner_command
from dembatch.schedulers.slurm import SlurmScheduler

# isort: split
# registered in this order, which is the order of the CLI's --scheduler choices
from dembatch.schedulers.fake import FakeScheduler

__all__ = ["SCHEDULERS", "Owners", "Queue", "Scheduler", "Submission", "get_scheduler",
           "register", "scheduler_name", "LocalScheduler", "SlurmScheduler", "FakeScheduler",
           "mpiexec", "runner_command"]
