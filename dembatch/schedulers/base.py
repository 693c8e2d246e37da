"""The scheduler interface: one shape for every way of getting jobs run.

A scheduler takes a list of job directories and gets them run: here and now (local), by a
batch system (slurm), or by a queue kept in a file that a test drives (fake). Every scheduler
answers the same questions, so the command line never needs to know which one it talks to:

``submit(jobs, run, ...)``
    run or queue the jobs with the experiment's ``[run]`` settings (``pretend``: show what
    would happen, change nothing); returns a :class:`Submission`.
``query()``
    the scheduler's own view of its queue, ``{task id: state word}``, or None when it cannot
    be asked (command missing, too slow, failing). Asked at most once per command.
``is_queued(job, queue)``
    whether the job already waits or runs there (so it is never submitted twice).
``view(job, queue)``
    one short string for ``dembatch status`` ("123_4 PENDING", "fake2 gone", "unknown").
``cancel(job, queue)``
    take the job out of the queue (and stop it); a one-line report, or None if there was
    nothing to do.

A queueing scheduler records itself in the job's state.json when it accepts a job:
``scheduler`` (its registered name) and ``scheduler_job_id`` (its id for the task). A job with
a ``scheduler_job_id`` but no ``scheduler`` was queued before that field existed, by SLURM.

Schedulers are registered once, by name, with :func:`register`; the command line's
``--scheduler`` choices are the registry's names (plus ``none``: only create the jobs).
"""
from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

if TYPE_CHECKING:
    from jobs.jobdir import JobDir

__all__ = ["Scheduler", "Submission", "Queue", "SCHEDULERS", "register", "get_scheduler",
           "scheduler_name", "Owners", "LEGACY_SCHEDULER"]

Queue = dict[str, str]
"""A scheduler's view of its queue: task id -> state word (PENDING, RUNNING, queued, ...)."""

LEGACY_SCHEDULER = "slurm"
"""Who owns a job whose state has a scheduler_job_id but no scheduler (older job roots)."""

NOTHING_QUEUED = "nothing to submit: every job is done, running or already queued"


@dataclass
class Submission:
    """What ``Scheduler.submit`` did.

    ``message``: text for the user (one line, or under ``pretend`` the script or the list of
    what would be queued), None for nothing. ``codes``: job id -> runner exit code, for the
    jobs a scheduler ran to their end before returning (local); empty for queueing ones."""
    message: str | None = None
    codes: dict[str, int] = field(default_factory=dict)

    def not_done(self) -> dict[str, int]:
        """The jobs that ran here and did not finish (exit code other than EXIT_DONE)."""
        from jobs.runner import EXIT_DONE
        return {j: c for j, c in self.codes.items() if c != EXIT_DONE}


class Scheduler(ABC):
    """Base class of every scheduler (see the module docstring for the contract).

    Subclasses set ``name`` (the registry key, also the ``--scheduler`` choice), ``summary``
    (a few words for ``dembatch submit --help``), ``keeps_queue`` (False for schedulers that
    run jobs at once and hold no queue of their own) and ``nothing_to_do`` (what ``submit``
    says when no job needs it)."""

    name: ClassVar[str]
    summary: ClassVar[str]
    keeps_queue: ClassVar[bool] = True
    nothing_to_do: ClassVar[str] = NOTHING_QUEUED

    def __init__(self, root: Path, echo: Callable[[str], None] = print):
        self.root = Path(root)
        self.echo = echo

    # ------------------------------------------------------------ what every scheduler does
    @abstractmethod
    def submit(self, jobs: list[JobDir], run: dict, *, experiment: str | None = None,
               pretend: bool = False, max_parallel: int | None = None,
               ranks: int | None = None) -> Submission:
        """Run or queue ``jobs`` with the experiment's ``run`` table (ranks, checkpoint_every,
        max_parallel, slurm, ...). ``max_parallel`` and ``ranks`` override the table where
        the scheduler uses them. Raises RuntimeError or ValueError with a one-line message
        when the scheduler refuses; then no job is marked."""

    @abstractmethod
    def query(self) -> Queue | None:
        """The scheduler's current view of its queue; None when it cannot be asked."""

    @abstractmethod
    def cancel(self, job: JobDir, queue: Queue | None) -> str | None:
        """Take ``job`` out of the queue; a report line (without the job id), or None when
        the scheduler holds nothing of the job."""

    # ------------------------------------------------------------ shared by queueing ones
    def task_id(self, job: JobDir) -> str | None:
        return job.read_state().get("scheduler_job_id")

    def is_queued(self, job: JobDir, queue: Queue | None) -> bool:
        """The job's task waits or runs in this scheduler, or its runner holds the job. When
        the queue cannot be read, a job with a task is taken as queued unless it is known to
        have stopped (interrupted and not running): never risk a second submission."""
        sid = self.task_id(job)
        if not sid:
            return False
        if queue is None:
            return job.effective_status() != "interrupted" or job.is_locked()
        return sid in queue or job.is_locked()

    def view(self, job: JobDir, queue: Queue | None) -> str | None:
        """"<task> <state>" while queued, "<task> gone" once it left the queue, "unknown"
        when the queue could not be read; None for a job without a task here."""
        sid = self.task_id(job)
        if not sid:
            return None
        if queue is None:
            return "unknown"
        return f"{sid} {queue[sid]}" if sid in queue else f"{sid} gone"

    def mark(self, job: JobDir, task_id: str | None) -> None:
        """Record in state.json that ``task_id`` of this scheduler holds the job."""
        job.update_state(scheduler=self.name, scheduler_job_id=task_id)


# ---------------------------------------------------------------- the registry
SCHEDULERS: dict[str, type[Scheduler]] = {}
_NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")


def register(cls: type[Scheduler]) -> type[Scheduler]:
    """Class decorator: make ``cls`` available as ``--scheduler <cls.name>``."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not _NAME_RE.match(name) or name == "none":
        raise ValueError(f"scheduler name must be a lower-case word other than 'none', "
                         f"got {name!r} ({cls.__qualname__})")
    if name in SCHEDULERS and SCHEDULERS[name] is not cls:
        raise ValueError(f"scheduler {name!r} is registered twice ({SCHEDULERS[name].__qualname__}"
                         f" and {cls.__qualname__})")
    SCHEDULERS[name] = cls
    return cls


def get_scheduler(name: str) -> type[Scheduler]:
    try:
        return SCHEDULERS[name]
    except KeyError:
        raise KeyError(f"no scheduler {name!r} (known: {', '.join(SCHEDULERS)})") from None


def scheduler_name(state: dict) -> str | None:
    """The scheduler holding a job's task, from its state: None when it has no task."""
    if not state.get("scheduler_job_id"):
        return None
    return state.get("scheduler") or LEGACY_SCHEDULER


class Owners:
    """The schedulers that hold the tasks of some jobs, each created and asked for its queue
    at most once (a slow or missing scheduler costs one timeout per command, not one per
    job). What ``dembatch submit``, ``status`` and ``cancel`` use across schedulers."""

    def __init__(self, root: Path, echo: Callable[[str], None] = print):
        self.root = Path(root)
        self.echo = echo
        self._schedulers: dict[str, Scheduler] = {}
        self._queues: dict[str, Queue | None] = {}

    def scheduler(self, name: str) -> Scheduler:
        if name not in self._schedulers:
            self._schedulers[name] = get_scheduler(name)(self.root, echo=self.echo)
        return self._schedulers[name]

    def queue(self, name: str) -> Queue | None:
        if name not in self._queues:
            self._queues[name] = self.scheduler(name).query()
        return self._queues[name]

    def owner(self, job: JobDir, state: dict | None = None) -> Scheduler | None:
        name = scheduler_name(job.read_state() if state is None else state)
        if name is None or name not in SCHEDULERS:
            return None
        return self.scheduler(name)

    def holder(self, job: JobDir) -> Scheduler | None:
        """The scheduler the job is queued or running in (None: nowhere)."""
        s = self.owner(job)
        if s is not None and s.is_queued(job, self.queue(s.name)):
            return s
        return None

    def view(self, job: JobDir, state: dict | None = None) -> tuple[str | None, str | None]:
        """(scheduler name, its view of the job) for ``dembatch status``."""
        state = job.read_state() if state is None else state
        name = scheduler_name(state)
        if name is None:
            return None, None
        if name not in SCHEDULERS:
            return name, "unknown scheduler"
        s = self.scheduler(name)
        return name, s.view(job, self.queue(name))

    def cancel(self, job: JobDir) -> list[str]:
        """Cancel the job's task where it is queued, then stop its runner if it runs on this
        machine (whoever started it); the report lines, empty when there was nothing to do."""
        lines = []
        s = self.owner(job)
        if s is not None:
            msg = s.cancel(job, self.queue(s.name))
            if msg:
                lines.append(msg)
        local = self.scheduler("local")
        if s is not local:
            msg = local.cancel(job, None)
            if msg:
                lines.append(msg)
        return lines
