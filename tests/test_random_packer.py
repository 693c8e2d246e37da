"""Tests for engine.geometry.random_packer (ESyS RandomBoxPacker equivalent)."""

import numpy as np
import pytest

from engine.geometry.random_packer import packing_porosity, random_box_pack

TOL = 1e-5


def _max_overlap(pos, rad, periodic_lx=None):
    """Brute force: largest pairwise overlap (r_i + r_j - |x_i - x_j|), minimum image in x."""
    n = len(rad)
    worst = -np.inf
    for i in range(n - 1):
        d = pos[i + 1:] - pos[i]
        if periodic_lx is not None:
            d[:, 0] -= periodic_lx * np.round(d[:, 0] / periodic_lx)
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        ov = rad[i] + rad[i + 1:] - dist
        if ov.size:
            worst = max(worst, float(ov.max()))
    return worst


def _check_inside(pos, rad, lo, hi, periodic_x=False, two_d=False, tol=TOL):
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    axes = [1] + ([] if two_d else [2]) + ([] if periodic_x else [0])
    for ax in axes:
        assert np.all(pos[:, ax] - rad >= lo[ax] - tol - 1e-12), ax
        assert np.all(pos[:, ax] + rad <= hi[ax] + tol + 1e-12), ax
    if periodic_x:
        assert np.all(pos[:, 0] >= lo[0]) and np.all(pos[:, 0] < hi[0])


def test_3d_no_overlap_inside_radii():
    lo, hi = (-2.0, 0.0, -2.0), (2.0, 4.0, 2.0)
    pos, rad = random_box_pack(lo, hi, 0.2, 0.5, max_insert_fails=500, seed=3)
    assert pos.shape == (len(rad), 3) and pos.dtype == np.float64 and rad.dtype == np.float64
    assert len(rad) > 100
    assert np.all(rad >= 0.2) and np.all(rad <= 0.5)
    _check_inside(pos, rad, lo, hi)
    assert _max_overlap(pos, rad) <= TOL + 1e-9
    # a fitted packing has many (near) contacts with the walls
    assert np.sum(np.isclose(pos[:, 1] - rad, 0.0, atol=1e-6)) >= 5
    assert packing_porosity(lo, hi, rad) < 0.55


def test_2d_z_constant_and_valid():
    lo, hi = (0.0, 0.0, 1.5), (6.0, 4.0, 1.5)
    pos, rad = random_box_pack(lo, hi, 0.1, 0.4, max_insert_fails=500, seed=1)
    assert len(rad) > 50
    assert np.all(pos[:, 2] == 1.5)
    assert np.all(rad >= 0.1) and np.all(rad <= 0.4)
    _check_inside(pos, rad, lo, hi, two_d=True)
    assert _max_overlap(pos, rad) <= TOL + 1e-9
    assert packing_porosity(lo, hi, rad) < 0.3


def test_two_d_forced_on_3d_box():
    pos, rad = random_box_pack((0, 0, 0), (4, 4, 2), 0.2, 0.4, 200, seed=0, two_d=True)
    assert np.all(pos[:, 2] == 0.0)
    assert _max_overlap(pos, rad) <= TOL + 1e-9


@pytest.mark.parametrize("two_d", [True, False])
def test_periodic_x_wraps(two_d):
    if two_d:
        lo, hi = (0.0, 0.0, 0.0), (10.0, 10.0, 0.0)
        args = (0.1, 0.5)
    else:
        lo, hi = (0.0, 0.0, 0.0), (4.0, 3.0, 3.0)
        args = (0.2, 0.5)
    pos, rad = random_box_pack(lo, hi, *args, max_insert_fails=500, seed=7, periodic_x=True)
    lx = hi[0] - lo[0]
    _check_inside(pos, rad, lo, hi, periodic_x=True, two_d=two_d)
    assert _max_overlap(pos, rad, periodic_lx=lx) <= TOL + 1e-9
    # particles straddle the periodic x boundary (not walls there)
    assert np.any(pos[:, 0] - rad < lo[0] - 1e-3) and np.any(pos[:, 0] + rad > hi[0] + 1e-3)
    if two_d:
        assert np.all(pos[:, 2] == 0.0)


def test_determinism_and_seed_dependence():
    args = ((0, 0, 0), (3, 3, 3), 0.2, 0.5, 300)
    p1, r1 = random_box_pack(*args, seed=11)
    p2, r2 = random_box_pack(*args, seed=11)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(r1, r2)
    p3, r3 = random_box_pack(*args, seed=12)
    assert len(r3) != len(r1) or not np.array_equal(p1, p3)


def test_literal_two_phase_variant_valid():
    lo, hi = (0, 0, 0), (3, 3, 3)
    pos, rad = random_box_pack(lo, hi, 0.2, 0.5, 300, seed=2, seed_insert_fails=300)
    assert _max_overlap(pos, rad) <= TOL + 1e-9
    _check_inside(pos, rad, lo, hi)


def test_tutorial_slope_box_count_close_to_esys():
    # slope_fail.py / hopper_flow.py: ESyS-Particle 2.3.5 gives about 5167 particles
    lo, hi = (-5.0, 0.0, -5.0), (5.0, 10.0, 5.0)
    pos, rad = random_box_pack(lo, hi, 0.2, 0.5, 1000, seed=0)
    assert 0.85 * 5167 < len(rad) < 1.15 * 5167
    assert 0.40 < packing_porosity(lo, hi, rad) < 0.48


def test_tutorial_rot_compress_count_close_to_esys():
    # rot_compress.py: ESyS-Particle 2.3.5 gives 805 particles
    lo, hi = (-5.0, 0.0, -5.0), (5.0, 20.0, 5.0)
    pos, rad = random_box_pack(lo, hi, 0.4, 2.0, 5000, seed=0)
    assert 0.8 * 805 < len(rad) < 1.25 * 805
    assert np.all(rad >= 0.4) and np.all(rad <= 2.0)
    _check_inside(pos, rad, lo, hi)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(min_radius=0.0), "min_radius"),
        (dict(min_radius=-1.0), "min_radius"),
        (dict(max_radius=0.1), "max_radius"),
        (dict(max_insert_fails=0), "max_insert_fails"),
        (dict(max_insert_fails=2.5), "max_insert_fails"),
        (dict(min_corner=(0, 0, 0), max_corner=(0, 1, 1)), "max_corner"),
        (dict(min_corner=(0, 0, 0), max_corner=(1, -1, 1)), "max_corner"),
        (dict(min_corner=(0, 0, 0, 0)), "min_corner"),
        (dict(max_corner=(1, 1, float("nan"))), "max_corner"),
        (dict(min_corner=(0, 0, 0), max_corner=(5, 0.3, 5)), "smaller than a particle"),
        (dict(min_corner=(0, 0, 0), max_corner=(0.3, 5, 5)), "smaller than a particle"),
        (dict(periodic_x=True, min_corner=(0, 0, 0), max_corner=(1.0, 5, 5)), "periodic_x"),
        (dict(two_d=False, min_corner=(0, 0, 0), max_corner=(5, 5, 0)), "two_d"),
        (dict(tolerance=-1e-3), "tolerance"),
        (dict(tolerance=0.5), "tolerance"),
        (dict(seed=-1), "seed"),
        (dict(seed_insert_fails=-1), "seed_insert_fails"),
    ],
)
def test_validation_errors(kwargs, name):
    base = dict(min_corner=(0, 0, 0), max_corner=(5, 5, 5), min_radius=0.2, max_radius=0.5,
                max_insert_fails=10)
    base.update(kwargs)
    with pytest.raises(ValueError, match=name):
        random_box_pack(**base)
