"""MPI domain decomposition (mpi4py, SPMD): see simulation.py for the scheme,
decomposition.py for how space is split, comm.py for the launcher detection and exchanges."""
from engine.parallel.comm import launched_size, world
from engine.parallel.decomposition import Decomposition, DecompositionError
from engine.parallel.simulation import ParallelSimulation, make_parallel

__all__ = ["Decomposition", "DecompositionError", "ParallelSimulation", "launched_size",
           "make_parallel", "world"]
