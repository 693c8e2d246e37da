"""MPI domain decomposition with real ranks: ``mpiexec -n 2`` (the mpich wheel's launcher) runs
tests/mpi_driver.py, which builds a model, splits it over the ranks and gathers the whole state
at the end. Checked: 1 rank and 2 ranks agree (bonds breaking, friction histories across rank
boundaries, servo walls, periodic x, mesh walls, particles leaving the domain), 2 ranks twice
give the same bits, a checkpoint resumes bit for bit on the same rank count and correctly on
another one, and the decomposition refuses impossible splits with one line."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dembatch.schedulers import mpiexec
from engine import Domain
from engine.parallel import Decomposition, DecompositionError
from engine.parallel.comm import launched_size

HERE = Path(__file__).parent
DRIVER = HERE / "mpi_driver.py"


def run(model, steps, out, ranks=1, *extra):
    cmd = [sys.executable, str(DRIVER), model, str(steps), str(out), *extra]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return dict(np.load(out))


def rel(a, b, field):
    return np.abs(a[field] - b[field]).max() / max(np.abs(a[field]).max(), 1e-300)


def assert_same_bits(a, b):
    for f in ("id", "pos", "vel", "angvel", "quat", "force", "pos_rebuild"):
        assert np.array_equal(a[f], b[f]), f
    for k in a:
        if k.startswith("series_"):
            assert np.array_equal(a[k], b[k]), k


# ---------------------------------------------------------------- 1 rank against 2 ranks
CASES = {
    # model: steps (before chaotic growth makes 1e-9 meaningless), what it exercises
    "ucs": 2000,            # BrittleBeam bonds breaking, RotSphere friction, wall loaders
    "shear2d": 2000,        # 2D, periodic x, bonded walls, servo wall, sheared wall
    "hopper": 1500,         # tri-mesh floor, particles removed below it, elastic walls
    "mixed_rot": 2000,      # RotSphere: NRotBond, RotFriction with exclusion, both dampings
    "elastic2d": 1000,      # 2D NRotElastic discs poured onto a floor, not periodic
    "scenario-ucs": 1500,
    "scenario-shearcell": 1500,
    "scenario-hopper": 1500,
}


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model", sorted(CASES))
def test_one_and_two_ranks_agree(model, tmp_path):
    steps = CASES[model]
    one = run(model, steps, tmp_path / "one.npz")
    two = run(model, steps, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    assert int(one["n_removed"]) == int(two["n_removed"])
    assert rel(one, two, "pos") < 1e-9, rel(one, two, "pos")
    assert rel(one, two, "vel") < 1e-6, rel(one, two, "vel")    # fracture amplifies faster
    assert np.array_equal(one["bonds"], two["bonds"])
    for k in one:
        if k.startswith("series_"):
            assert one[k].shape == two[k].shape, k
            assert np.array_equal(one[k][:, 0], two[k][:, 0]), k           # same steps
            scale = max(np.abs(one[k][:, 1:]).max(), 1e-300)
            assert np.abs(one[k][:, 1:] - two[k][:, 1:]).max() / scale < 1e-8, k


@pytest.mark.mpi
@pytest.mark.slow
def test_removal_and_bond_breaking_really_happen_in_the_compared_runs(tmp_path):
    """The comparisons above are not vacuous: bonds break and particles leave."""
    ucs = run("ucs", CASES["ucs"], tmp_path / "u.npz", 2)
    assert ucs["bonds"][0] > ucs["bonds"][-1] > 0
    hop = run("hopper", CASES["hopper"], tmp_path / "h.npz", 2)
    assert int(hop["n_removed"]) > 0


@pytest.mark.mpi
@pytest.mark.slow
def test_periodic_x_inside_one_rank_and_three_ranks(tmp_path):
    """Slabs along y: each rank spans the whole periodic x range; and an odd rank count."""
    one = run("shear2d", 1500, tmp_path / "one.npz")
    ylabs = run("shear2d", 1500, tmp_path / "y.npz", 2, "--dims", "1,2,1")
    assert rel(one, ylabs, "pos") < 1e-9
    three = run("ucs", 1500, tmp_path / "three.npz", 3)
    ref = run("ucs", 1500, tmp_path / "ref.npz")
    assert rel(ref, three, "pos") < 1e-9


# ---------------------------------------------------------------- determinism and resume
@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model", ["ucs", "shear2d", "hopper"])
def test_checkpoint_resumes_bit_exact_on_same_ranks_and_correct_on_others(model, tmp_path):
    steps, at = 1200, 500
    ck2 = tmp_path / "ck2.h5"
    full2 = run(model, steps, tmp_path / "full2.npz", 2, "--checkpoint", str(at), str(ck2))
    again2 = run(model, steps, tmp_path / "again2.npz", 2)
    assert_same_bits(full2, again2)                       # same rank count, same bits
    res22 = run(model, steps, tmp_path / "res22.npz", 2, "--resume", str(ck2))
    for f in ("id", "pos", "vel", "angvel", "quat", "force", "pos_rebuild"):
        assert np.array_equal(full2[f], res22[f]), f     # 2 -> checkpoint -> 2: bit for bit
    res21 = run(model, steps, tmp_path / "res21.npz", 1, "--resume", str(ck2))
    assert np.array_equal(full2["id"], res21["id"])
    assert rel(full2, res21, "pos") < 1e-9              # 2 -> checkpoint -> 1
    ck1 = tmp_path / "ck1.h5"
    full1 = run(model, steps, tmp_path / "full1.npz", 1, "--checkpoint", str(at), str(ck1))
    res12 = run(model, steps, tmp_path / "res12.npz", 2, "--resume", str(ck1))
    assert rel(full1, res12, "pos") < 1e-9              # 1 -> checkpoint -> 2


# ---------------------------------------------------------------- decomposition
def test_decomposition_balances_counts():
    rng = np.random.default_rng(1)
    pos = np.column_stack([rng.uniform(0, 10, 4000) ** 2 / 10, rng.uniform(0, 40, 4000),
                           rng.uniform(0, 10, 4000)])          # dense at low x, long in y
    dom = Domain((0, 0, 0), (10, 40, 10))
    dec = Decomposition.build(pos, dom, 1.0, 4)
    assert dec.dims == (1, 4, 1)                                  # cuts across the long axis
    counts = np.bincount(dec.owner(pos), minlength=4)
    assert list(counts) == [1000] * 4
    cuts = dec.hi[:-1, 1]
    assert np.all(np.diff(cuts) >= 1.0)                           # at least a cell apart
    # crowded particles: the planes keep a cell apart, the counts follow as far as they can
    crowd = np.column_stack([np.full(100, 5.0), rng.uniform(20, 20.5, 100), np.full(100, 5.0)])
    dec = Decomposition.build(crowd, dom, 1.0, 4, [1, 4, 1])
    assert np.all(np.diff(dec.hi[:-1, 1]) >= 1.0 - 1e-12)
    dec = Decomposition.build(pos, dom, 1.0, 4, [2, 2, 0])
    assert dec.dims == (2, 2, 1)
    counts = np.bincount(dec.owner(pos), minlength=4)
    assert counts.min() > 0.95 * counts.mean()
    again = Decomposition.from_json(dec.to_json())
    assert np.array_equal(again.owner(pos), dec.owner(pos))


def test_periodic_halo_wraps_round():
    dom = Domain((0, 0, 0), (8, 6, 0), periodic_x=True, two_d=True)
    x = np.array([0.5, 1.5, 3.5, 4.5, 6.5, 7.6])
    pos = np.column_stack([x, np.full(6, 3.0), np.zeros(6)])
    dec = Decomposition.build(pos, dom, 1.0, 2, [2, 1, 1])
    assert dec.hi[0, 0] == 4.0
    assert list(dec.owner(pos)) == [0, 0, 0, 1, 1, 1]
    # within 1.0 of [0, 4): 4.5 (0.5 past the cut) and 7.6 (0.4 from x = 0, round the back)
    assert list(dec.near(0, pos, 1.0)) == [True, True, True, True, False, True]
    assert list(dec.near(1, pos, 1.0)) == [True, False, True, True, True, True]
    assert list(dec.owner(np.array([[8.2, 3, 0], [-0.1, 3, 0]]))) == [1, 0]


@pytest.mark.parametrize("ranks,dims,match", [
    (2, [3, 1, 1], "product must equal the number of ranks"),
    (4, [3, 0, 0], "cannot be split"),
    (64, None, "cannot split a domain of"),
    (2, [1, 1, 2], "cannot split a domain of"),                 # 2D: one cell in z
    (2, [1, -1, 2], "3 integers >= 0"),
])
def test_impossible_decompositions_are_one_line_errors(ranks, dims, match):
    dom = Domain((0, 0, 0), (8, 6, 0), two_d=True)
    pos = np.random.default_rng(2).uniform((0, 0, 0), (8, 6, 0), (100, 3))
    with pytest.raises(DecompositionError, match=match) as err:
        Decomposition.build(pos, dom, 1.0, ranks, dims)
    assert "\n" not in str(err.value)


def test_serial_runs_never_start_mpi():
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_", "SLURM_"))}
    code = ("import sys; from engine.parallel import world; assert world() is None; "
            "assert 'mpi4py' not in sys.modules")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert launched_size() >= 1


# ---------------------------------------------------------------- ESyS scripts on N ranks
TUTORIAL = Path(__file__).resolve().parents[2] / "shared" / "reference" / "esys-tutorial"


def esys(script_dir: Path, script: str, ranks: int, env: dict):
    cmd = [sys.executable, "-m", "dembatch.cli", "esys", script]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    full = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    return subprocess.run(cmd, cwd=script_dir, env=dict(full, **env), capture_output=True,
                          text=True, timeout=600)


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("script, helpers, outputs", [
    ("rot_compress.py", ["WallLoader.py"], ["nbonds.dat", "ekin.dat", "out_Force.dat"]),
    ("shearcell.py", ["WallLoader.py", "ServoWallLoader.py"], ["ekin.dat", "out_Force.dat",
                                                               "out_Position.dat"]),
])
def test_esys_tutorial_script_on_two_ranks_matches_one(script, helpers, outputs, tmp_path):
    """rot_compress.py (mpiDimList [1, NW, 1]) and shearcell.py ([2, 1, 1], periodic x, servo)
    unchanged under mpiexec -n 2: the same files as on one process, printed once."""
    if not (TUTORIAL / script).exists():
        pytest.skip(f"{script} not found in {TUTORIAL}")
    runs = {}
    for ranks in (1, 2):
        d = tmp_path / f"r{ranks}"
        d.mkdir()
        for f in [script, *helpers]:
            shutil.copy(TUTORIAL / f, d)
        r = esys(d, script, ranks, {"NSTEPS": "1500", "NW": "2"})
        assert r.returncode == 0, r.stdout + r.stderr
        runs[ranks] = (d, r.stdout)
    assert runs[1][1] == runs[2][1]                         # rank 0 alone prints
    for f in outputs:
        a = np.loadtxt(runs[1][0] / f)
        b = np.loadtxt(runs[2][0] / f)
        assert a.shape == b.shape, f
        assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max(), f


@pytest.mark.mpi
def test_esys_mpidimlist_that_does_not_fit_the_ranks_is_one_line_error(tmp_path):
    src = TUTORIAL / "bingle_output.py"
    if not src.exists():
        pytest.skip(f"{src} not found")
    shutil.copy(src, tmp_path)                   # mpiDimList=[1,1,1]
    r = esys(tmp_path, "bingle_output.py", 2, {})
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "mpiDimList [1, 1, 1]" in lines[0] and "2 ranks" in lines[0]
