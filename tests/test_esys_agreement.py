"""Trajectories agree with ESyS-Particle 2.3.5 itself.

tests/data/esys/<case>/ holds a small ESyS script (two-particle collisions, bouncing balls,
damping, friction, 2D, a servo wall, periodic x, rotational friction, NRotBond and BrittleBeam
pairs in tension/shear/bending/twist with and without breaking, the tutorial's gravity_cube.py)
and what ESyS printed when we ran it (Debian's
esys-particle, `mpirun -np 2 esysparticle script.py`), every 10th step kept, 17 significant
digits. Here the same script runs through dembatch's ESyS compatibility layer; ESyS is not needed.
The tutorial's own bingle_output.py and gravity_output.py (in ../shared/reference when present)
must print exactly what ESyS printed.
"""
from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest
from helpers import run_esys_script

DATA = Path(__file__).parent / "data" / "esys"
CASES = sorted(p.name for p in DATA.iterdir() if (p / "script.py").exists())
TUTORIAL = Path(__file__).resolve().parents[2] / "shared" / "reference" / "esys-tutorial"


def _rows(text: str) -> dict[tuple[int, int], np.ndarray]:
    rows = {}
    for line in text.splitlines():
        parts = line.split()
        if not parts or not parts[0].lstrip("-").isdigit():
            continue
        vals = [float(v) for v in parts]
        rows[(int(vals[0]), int(vals[1]))] = np.array(vals[2:])
    return rows


@pytest.mark.parametrize("case", CASES)
def test_trajectory_matches_esys(case, tmp_path):
    ref = _rows(gzip.open(DATA / case / "esys_stdout.txt.gz", "rt").read())
    ours = _rows(run_esys_script(DATA / case / "script.py", tmp_path))
    assert ref, "reference data is empty"
    keys = sorted(ref)
    missing = [k for k in keys if k not in ours]
    assert not missing, f"steps/ids ESyS printed but we did not: {missing[:5]}"
    a = np.array([ref[k] for k in keys])
    b = np.array([ours[k] for k in keys])
    # deviation relative to the scale of each vector (position, velocity, angular velocity)
    scale = np.concatenate([np.repeat(max(np.abs(a[:, c:c + 3]).max(), 1e-300), 3)
                            for c in range(0, a.shape[1], 3)])[:a.shape[1]]
    err = (np.abs(a - b) / scale).max()
    # the engines do the same floating-point operations up to summation order; a case may
    # record a looser tolerance with the reason (tolerance.txt)
    tol_file = DATA / case / "tolerance.txt"
    tol = float(tol_file.read_text().split()[0]) if tol_file.exists() else 1e-9
    assert err < tol, f"{case}: max deviation {err:.3e} of the vector scale (tolerance {tol})"


@pytest.mark.parametrize("script", ["bingle_output.py", "gravity_output.py"])
def test_tutorial_output_identical(script, tmp_path):
    if not (TUTORIAL / script).exists():
        pytest.skip(f"tutorial script {script} not found beside the checkout")
    expected = (Path(__file__).parent / "data" / "esys_tutorial" / f"{script}.stdout").read_text()
    assert run_esys_script(TUTORIAL / script, tmp_path) == expected
