"""Shared fixtures and markers of the test suite.

Markers (registered in pyproject.toml): ``slow`` (more than a few seconds: whole runs, real
signals, SLURM allocations; ``pytest -m "not slow"`` is the fast subset, under two minutes),
``mpi`` (starts real MPI ranks; skipped where there is no launcher) and ``slurm`` (needs a
running SLURM; those tests skip themselves, saying why, where it cannot come up).

Fixtures:
  make_sim      factory of an empty Simulation (a box, gridSpacing, verletDist, dt, type)
  small_sim     the same in the box (-10, 10)^3
  head_on       two spheres colliding head-on under NRotElastic
  cli           runs ``python -m dembatch.cli ...`` in a subprocess (``root=`` adds --root)
  read_series   a job's series.h5 as {name: (steps, values)}
  mpiexec       the launcher the workflow uses (skips the test where there is none)
Plain helpers for module-level code are in helpers.py. This directory is on sys.path while the
tests run (pytest's default import mode), so the shared modules (helpers.py,
resume_scenarios.py, plugin_law.py, analysis_jobs.py) import plainly.
"""
from __future__ import annotations

import helpers
import pytest

from engine import Domain, Simulation


def _launcher() -> str | None:
    from dembatch.schedulers import mpiexec
    try:
        return mpiexec()
    except RuntimeError:
        return None


def pytest_collection_modifyitems(config, items):
    """Tests marked ``mpi`` skip, saying why, where there is no MPI launcher."""
    if _launcher() is not None:
        return
    skip = pytest.mark.skip(reason="no mpiexec (pip install mpich, the project's dependency)")
    for item in items:
        if "mpi" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def make_sim():
    """``make_sim(dt=1e-3, particle_type="NRotSphere", two_d=False, periodic_x=False,
    lo=(-20,)*3, hi=(20,)*3, grid_spacing=2.5, verlet_dist=0.5)``: an empty Simulation (a
    flat z extent when two_d)."""
    def make(dt=1e-3, particle_type="NRotSphere", two_d=False, periodic_x=False,
             lo=(-20.0, -20.0, -20.0), hi=(20.0, 20.0, 20.0), grid_spacing=2.5,
             verlet_dist=0.5):
        if two_d:
            lo, hi = (lo[0], lo[1], 0.0), (hi[0], hi[1], 0.0)
        return Simulation(Domain(lo, hi, periodic_x=periodic_x, two_d=two_d),
                          grid_spacing=grid_spacing, verlet_dist=verlet_dist, dt=dt,
                          particle_type=particle_type)
    return make


@pytest.fixture
def small_sim(make_sim):
    """``small_sim(particle_type="NRotSphere")``: make_sim in the box (-10, 10)^3."""
    def make(particle_type="NRotSphere"):
        return make_sim(particle_type=particle_type, lo=(-10.0, -10.0, -10.0),
                        hi=(10.0, 10.0, 10.0))
    return make


@pytest.fixture
def head_on(make_sim):
    """``head_on(dt=1e-4, k=1000.0, scaling=True, two_d=False, r=(1.0, 1.5), m=(1.0, 2.0),
    gap=0.2, speed=1.0)``: two NRotSpheres on the x axis, ``gap`` apart, moving towards each
    other at ``speed``, under NRotElasticPrms("e", k, scaling)."""
    from engine import NRotElasticPrms

    def make(dt=1e-4, k=1000.0, scaling=True, two_d=False, r=(1.0, 1.5), m=(1.0, 2.0),
             gap=0.2, speed=1.0):
        sim = make_sim(dt=dt, two_d=two_d)
        half = 0.5 * (r[0] + r[1] + gap)
        sim.add_particles(pos=[[-half, 0, 0], [half, 0, 0]], rad=list(r), mass=list(m),
                          vel=[[speed, 0, 0], [-speed, 0, 0]])
        sim.add_interaction(NRotElasticPrms(name="e", normalK=k, scaling=scaling))
        return sim
    return make


@pytest.fixture
def cli():
    """``cli(*args, root=None, timeout=600, env=None)``: helpers.cli."""
    return helpers.cli


@pytest.fixture
def read_series():
    """``read_series(path)``: helpers.series (a series.h5 or a job directory)."""
    return helpers.series


@pytest.fixture
def mpiexec():
    exe = _launcher()
    if exe is None:
        pytest.skip("no mpiexec (pip install mpich, the project's dependency)")
    return exe
