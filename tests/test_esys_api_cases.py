"""ESyS-Particle 2.3.5's API methods against what ESyS itself printed for the same script.

tests/data/esys_api/cases/<case>/script.py uses a group of API methods (LsmMpi's particle
methods and setters, walls and dampings on RotSpheres, meshes made and moved from a script,
every particle accessor and setter, interaction groups created and removed during run(),
particles created by a Runnable during run()) and prints lines starting with "@";
esys_stdout.txt.gz beside it is what Debian's esys-particle printed
(`mpirun.openmpi -np 2 esysparticle script.py`). Here the script runs through dembatch's
compatibility layer and every "@" line must match: the same words, numbers within round-off.
ESyS is not needed.
"""
from __future__ import annotations

import gzip
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import run_esys_script

DATA = Path(__file__).parent / "data" / "esys_api" / "cases"
CASES = sorted(p.name for p in DATA.iterdir() if (p / "esys_stdout.txt.gz").exists())
REL, ABS = 1e-9, 1e-12


def _at_lines(text: str) -> list[list[str]]:
    return [line.split() for line in text.splitlines() if line.startswith("@")]


def _num(tok: str):
    try:
        return float(tok.strip("(),[]'"))
    except ValueError:
        return None


def assert_same_lines(ref: list[list[str]], ours: list[list[str]], case: str) -> None:
    assert len(ours) == len(ref), f"{case}: {len(ours)} '@' lines, ESyS printed {len(ref)}"
    for k, (a, b) in enumerate(zip(ref, ours)):
        assert len(a) == len(b), f"{case} line {k}: {' '.join(b)!r}, ESyS {' '.join(a)!r}"
        for x, y in zip(a, b):
            if x == y:
                continue
            fx, fy = _num(x), _num(y)
            assert fx is not None and fy is not None and \
                abs(fx - fy) <= REL * abs(fx) + ABS, \
                f"{case} line {k}: {' '.join(b)!r}, ESyS {' '.join(a)!r}"


def _ref(case: str) -> list[list[str]]:
    return _at_lines(gzip.open(DATA / case / "esys_stdout.txt.gz", "rt").read())


def test_cases_are_there():
    assert {"group_mid_run", "lsmmpi_particles", "lsmmpi_rot_walls", "mesh_api",
            "particle_objects", "particles_mid_run"} <= set(CASES)


@pytest.mark.parametrize("case", CASES)
def test_case_prints_what_esys_printed(case, tmp_path):
    ours = run_esys_script(DATA / case / "script.py", tmp_path)
    assert_same_lines(_ref(case), _at_lines(ours), case)


@pytest.mark.mpi
@pytest.mark.slow
def test_particles_made_during_the_run_on_two_ranks(mpiexec, tmp_path):
    """A Runnable's createParticle during run() on 2 ranks (the balls land on both sides of the
    boundary): ESyS's particle count at every step and its trajectories (ESyS printed the same
    on 1 and 2 workers)."""
    case = "particles_mid_run"
    shutil.copy(DATA / case / "script.py", tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run([mpiexec, "-n", "2", sys.executable, "-m", "dembatch.cli", "esys",
                        "script.py"], cwd=tmp_path, env=dict(env, NW="2"), capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    ours = _at_lines(r.stdout)
    counts = [int(line[3]) for line in ours if line[1] == "n"]
    assert counts[:4] == [1, 1, 1, 2] and counts[-1] == 25
    assert_same_lines(_ref(case), ours, case)
