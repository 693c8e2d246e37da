"""MPI helpers: the world communicator when launched under an MPI launcher, deterministic sums,
and the per-step ghost (halo) exchange kernels.

A serial run never imports mpi4py: ``world()`` returns None unless the environment shows an MPI
launcher (mpiexec/mpirun of MPICH or Open MPI, or srun) started this process with more than one
rank, or ``DEMBATCH_MPI=1`` asks for it.
"""
from __future__ import annotations

import os
import time

import numpy as np
from numba import njit

_SIZE_VARS = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS", "PMIX_SIZE")


def launched_size() -> int:
    """Number of ranks the launcher started, from its environment (1 when not launched)."""
    for var in _SIZE_VARS:
        v = os.environ.get(var)
        if v and v.isdigit():
            return int(v)
    if os.environ.get("SLURM_STEP_ID") is not None and os.environ.get("SLURM_NTASKS"):
        if os.environ.get("SLURM_PROCID") is not None:
            return int(os.environ["SLURM_NTASKS"])
    return 1


def world():
    """MPI.COMM_WORLD when this process is one of several ranks, else None."""
    if launched_size() <= 1 and os.environ.get("DEMBATCH_MPI") != "1":
        return None
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    if comm.Get_size() == 1 and launched_size() > 1:
        raise RuntimeError(f"launched as one of {launched_size()} tasks but MPI sees a single "
                           f"rank: the launcher and mpi4py's MPI do not match (under SLURM use "
                           f"srun --mpi=pmi2 with the mpich wheel)")
    return comm if comm.Get_size() > 1 else None


def world_rank() -> int:
    """This process's rank in the launcher's world (0 when not launched under MPI)."""
    comm = world()
    return 0 if comm is None else comm.Get_rank()


class Team:
    """The processes that do one piece of work together: this process alone (``comm`` None) or
    the ranks of an MPI launch. What a driver such as the job runner needs, the same on one
    process and on many: ``root`` (rank 0), ``size``, ``bcast`` (rank 0's value on every
    rank), ``any`` (a flag set on any rank), ``abort``."""

    def __init__(self, comm=None):
        self.comm = comm
        self.rank = 0 if comm is None else comm.Get_rank()
        self.size = 1 if comm is None else comm.Get_size()
        self.root = self.rank == 0

    def bcast(self, value):
        return value if self.comm is None else self.comm.bcast(value, root=0)

    def any(self, flag) -> bool:
        return bool(flag) if self.comm is None else any_rank(self.comm, bool(flag))

    def abort(self, code: int) -> None:
        """End every rank (the others may wait in a collective for this one); nothing on one
        process."""
        if self.comm is not None:
            self.comm.Abort(code)


class CommTimer:
    """Wall time spent in communication (halo exchange, reductions, migration)."""

    def __init__(self):
        self.seconds = 0.0
        self.calls = 0

    def __enter__(self):
        self._t = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.seconds += time.perf_counter() - self._t
        self.calls += 1


def allsum(comm, value):
    """Sum over the ranks, added in rank order so that every rank gets the same bits."""
    scalar = np.ndim(value) == 0
    integer = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
    arr = np.ascontiguousarray(np.atleast_1d(np.asarray(value, np.float64)))
    buf = np.empty((comm.Get_size(), arr.shape[0]))
    comm.Allgather(arr, buf)
    total = buf[0].copy()
    for r in range(1, buf.shape[0]):
        total += buf[r]
    if scalar:
        return int(round(total[0])) if integer else float(total[0])
    return total.reshape(np.shape(value))


def any_rank(comm, flag: bool) -> bool:
    from mpi4py import MPI
    buf = np.array([1 if flag else 0], np.int32)
    out = np.empty(1, np.int32)
    comm.Allreduce(buf, out, op=MPI.MAX)
    return bool(out[0])


def allmax(comm, value):
    """Largest value over the ranks (elementwise for an array)."""
    from mpi4py import MPI
    buf = np.ascontiguousarray(np.atleast_1d(np.asarray(value, np.float64)))
    out = np.empty_like(buf)
    comm.Allreduce(buf, out, op=MPI.MAX)
    return float(out[0]) if np.ndim(value) == 0 else out


@njit(cache=True, error_model="numpy")
def pack_ghosts(slots, pos, vel, angvel, quat, rotational, buf):
    """Rows of the state a neighbour's contacts need: x, v (and w, q for RotSphere)."""
    for k in range(slots.shape[0]):
        s = slots[k]
        for a in range(3):
            buf[k, a] = pos[s, a]
            buf[k, 3 + a] = vel[s, a]
        if rotational:
            for a in range(3):
                buf[k, 6 + a] = angvel[s, a]
            for a in range(4):
                buf[k, 9 + a] = quat[s, a]


@njit(cache=True, error_model="numpy")
def unpack_ghosts(slots, buf, pos, vel, angvel, quat, rotational):
    for k in range(slots.shape[0]):
        s = slots[k]
        for a in range(3):
            pos[s, a] = buf[k, a]
            vel[s, a] = buf[k, 3 + a]
        if rotational:
            for a in range(3):
                angvel[s, a] = buf[k, 6 + a]
            for a in range(4):
                quat[s, a] = buf[k, 9 + a]
