"""Tests for engine.geometry.blocks (ESyS CubicBlock/HexagBlock/SimpleBlock, rotate, translate)
and engine.geometry.connections (ESyS ConnectionFinder)."""

import math
import time

import numpy as np
import pytest

from engine.geometry.blocks import cubic_block, hexag_block, rotate, simple_block, translate
from engine.geometry.connections import find_connections

SQ3 = math.sqrt(3.0)
SQ83 = math.sqrt(8.0 / 3.0)


def _dist(pos):
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    return d


def _brute(pos, rad, ids, max_dist, lx=None):
    dx = pos[:, None, :] - pos[None, :, :]
    if lx is not None:
        dx[..., 0] -= lx * np.floor(dx[..., 0] / lx + 0.5)
    d2 = np.einsum("ijk,ijk->ij", dx, dx)
    s = max_dist + rad[:, None] + rad[None, :]
    i, j = np.nonzero(np.triu(d2 <= s * s, k=1))
    a, b = ids[i], ids[j]
    pairs = sorted(zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist()))
    return pairs


# ----------------------------------------------------------------------------------------------
# CubicBlock (FCC)
# ----------------------------------------------------------------------------------------------
def test_cubic_block_tutorial_cube_count_and_first_particles():
    pos, rad = cubic_block([6, 6, 6], 0.5)
    assert pos.shape == (216, 3) and rad.shape == (216,)
    assert np.all(rad == 0.5)
    r = 0.5
    # ESyS ClosePackIterator: i (x) fastest, then j (z rows), then k (y layers); id = row index
    np.testing.assert_allclose(pos[0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(pos[1], [2 * r, 0.0, 0.0])
    np.testing.assert_allclose(pos[6], [r, 0.0, r * SQ3])  # (i,j,k) = (0,1,0)
    np.testing.assert_allclose(pos[36], [0.0, r * SQ83, 2 * r / SQ3])  # (0,0,1)
    np.testing.assert_allclose(pos[72], [r, 2 * r * SQ83, r / SQ3])  # (0,0,2)
    np.testing.assert_allclose(pos[108], [0.0, 3 * r * SQ83, 0.0])  # (0,0,3): layer A again
    np.testing.assert_allclose(pos.min(axis=0), [0.0, 0.0, 0.0])
    np.testing.assert_allclose(pos.max(axis=0), [5.5, 5 * r * SQ83, 5 * r * SQ3 + 2 * r / SQ3])


def test_cubic_block_fcc_neighbours():
    pos, rad = cubic_block([7, 7, 7], 0.5)
    d = _dist(pos)
    assert d.min() == pytest.approx(1.0, abs=1e-12)  # nearest-neighbour distance 2r
    touching = (np.abs(d - 1.0) < 1e-9).sum(axis=1)
    assert touching.max() == 12
    # interior particles (well away from the block surface) have exactly 12 touching neighbours
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    interior = np.all((pos > lo + 1.01) & (pos < hi - 1.01), axis=1)
    assert interior.sum() > 10
    assert np.all(touching[interior] == 12)


def test_cubic_block_is_fcc_not_hcp():
    # ABC stacking: layer k has the same in-plane offsets as layer k+3 but not as k+1 / k+2
    pos, _ = cubic_block([4, 4, 7], 0.5)
    layer = pos.reshape(7, 16, 3)
    ip = layer[:, :, [0, 2]]
    np.testing.assert_allclose(ip[0], ip[3], atol=1e-12)
    np.testing.assert_allclose(ip[1], ip[4], atol=1e-12)
    assert not np.allclose(ip[0], ip[1]) and not np.allclose(ip[0], ip[2])
    assert not np.allclose(ip[1], ip[2])


def test_cubic_block_2d_layer_and_origin():
    pos, rad = cubic_block([5, 4, 1], 0.25, origin=(1.0, 2.0, 3.0))
    assert pos.shape == (20, 3)
    np.testing.assert_allclose(pos[:, 2], 3.0)  # single layer in the xy plane (orientation XYZ)
    np.testing.assert_allclose(pos[0], [1.0, 2.0, 3.0])
    np.testing.assert_allclose(pos[5], [1.25, 2.0 + 0.25 * SQ3, 3.0])
    d = _dist(pos)
    assert d.min() == pytest.approx(0.5)
    assert ((np.abs(d - 0.5) < 1e-9).sum(axis=1)).max() == 6


def test_hexag_block_hcp():
    pos, rad = hexag_block([6, 6, 6], 0.5)
    assert pos.shape == (216, 3)
    np.testing.assert_allclose(pos[0], 0.0, atol=0)
    np.testing.assert_allclose(pos[36], [0.5, SQ83 / 2, 0.5 / SQ3])  # (0,0,1): B layer
    layer = pos.reshape(6, 36, 3)[:, :, [0, 2]]
    np.testing.assert_allclose(layer[0], layer[2], atol=1e-12)  # ABAB stacking
    np.testing.assert_allclose(layer[1], layer[3], atol=1e-12)
    assert not np.allclose(layer[0], layer[1])
    d = _dist(pos)
    assert d.min() == pytest.approx(1.0, abs=1e-12)
    touching = (np.abs(d - 1.0) < 1e-9).sum(axis=1)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    interior = np.all((pos > lo + 1.01) & (pos < hi - 1.01), axis=1)
    assert interior.sum() > 0 and np.all(touching[interior] == 12)
    assert touching.max() == 12


def test_simple_block():
    pos, rad = simple_block([3, 4, 5], 0.5, origin=(0.0, 0.0, 0.0))
    assert pos.shape == (60, 3)
    np.testing.assert_allclose(pos[0], [0.5, 0.5, 0.5])
    # id = i + j*nx + k*nx*ny
    np.testing.assert_allclose(pos[1 + 2 * 3 + 3 * 12], [1.5, 2.5, 3.5])
    d = _dist(pos)
    assert d.min() == pytest.approx(1.0)
    assert ((np.abs(d - 1.0) < 1e-9).sum(axis=1)).max() == 6
    pos2d, _ = simple_block([3, 3, 1], 1.0, origin=(10.0, 0.0, 0.0))
    np.testing.assert_allclose(pos2d[:, 2], 0.0)  # no +r offset in z for a single layer
    np.testing.assert_allclose(pos2d[4], [13.0, 3.0, 0.0])


@pytest.mark.parametrize("fn", [cubic_block, hexag_block, simple_block])
@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(dim_count=[0, 2, 2], radius=0.5), "dim_count"),
        (dict(dim_count=[2, 2], radius=0.5), "dim_count"),
        (dict(dim_count=[2, 2.5, 2], radius=0.5), "dim_count"),
        (dict(dim_count=5, radius=0.5), "dim_count"),
        (dict(dim_count=[2, 2, 2], radius=0.0), "radius"),
        (dict(dim_count=[2, 2, 2], radius=float("nan")), "radius"),
        (dict(dim_count=[2, 2, 2], radius="1"), "radius"),
        (dict(dim_count=[2, 2, 2], radius=0.5, origin=(0, 0)), "origin"),
    ],
)
def test_block_validation(fn, kwargs, word):
    with pytest.raises(ValueError, match=word):
        fn(**kwargs)


# ----------------------------------------------------------------------------------------------
# rotate / translate
# ----------------------------------------------------------------------------------------------
def test_rotate_known_points_esys_sign():
    # ESyS SimpleParticle::rotate uses (r x n) sin(phi): clockwise about n
    p = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]])
    out = rotate(p, (0.0, 0.0, math.pi / 2), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(out, [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]],
                               atol=1e-15)
    # through a point off the origin
    out = rotate(np.array([[2.0, 1.0, 5.0]]), (0.0, 0.0, math.pi / 2), (1.0, 1.0, 0.0))
    np.testing.assert_allclose(out, [[1.0, 0.0, 5.0]], atol=1e-15)
    # about x: y -> -z
    out = rotate(np.array([[0.0, 1.0, 0.0]]), (math.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(out, [[0.0, 0.0, -1.0]], atol=1e-15)
    # zero axis: unchanged copy
    out = rotate(p, (0.0, 0.0, 0.0), (1.0, 2.0, 3.0))
    np.testing.assert_array_equal(out, p)
    assert out is not p


def test_rotate_gravity_cube_pi_over_6():
    pos, _ = cubic_block([6, 6, 6], 0.5)
    phi = math.pi / 6
    out = rotate(pos, (0.0, 0.0, phi), (0.0, 0.0, 0.0))
    np.testing.assert_allclose(_dist(out)[~np.eye(216, dtype=bool)],
                               _dist(pos)[~np.eye(216, dtype=bool)], rtol=0, atol=1e-12)
    np.testing.assert_allclose(out[:, 2], pos[:, 2], rtol=0, atol=1e-14)  # z kept
    c, s = math.cos(phi), math.sin(phi)
    expected = pos @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # R_z(-phi) applied
    np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_array_equal(pos[1], [1.0, 0.0, 0.0])  # input untouched
    np.testing.assert_allclose(out[1], [c, -s, 0.0], atol=1e-15)


def test_rotate_arbitrary_axis_is_rigid():
    rng = np.random.default_rng(3)
    pos = rng.uniform(-3, 3, size=(50, 3))
    axis = np.array([0.3, -1.1, 0.7])
    pt = np.array([0.5, 0.2, -1.0])
    out = rotate(pos, axis, pt)
    np.testing.assert_allclose(_dist(out)[~np.eye(50, dtype=bool)],
                               _dist(pos)[~np.eye(50, dtype=bool)], atol=1e-12)
    # points on the axis are fixed; rotating back with -axis restores positions
    on_axis = pt + np.outer([0.0, 1.0, -2.5], axis)
    np.testing.assert_allclose(rotate(on_axis, axis, pt), on_axis, atol=1e-12)
    np.testing.assert_allclose(rotate(out, -axis, pt), pos, atol=1e-12)


def test_translate_and_transform_validation():
    pos = np.zeros((2, 3))
    np.testing.assert_array_equal(translate(pos, (1, 2, 3)), [[1, 2, 3], [1, 2, 3]])
    np.testing.assert_array_equal(pos, 0.0)
    with pytest.raises(ValueError, match="translation"):
        translate(pos, (1, 2))
    with pytest.raises(ValueError, match="pos"):
        translate(np.zeros((2, 2)), (1, 2, 3))
    with pytest.raises(ValueError, match="axis"):
        rotate(pos, (0.0, float("inf"), 0.0), (0, 0, 0))
    with pytest.raises(ValueError, match="axis_point"):
        rotate(pos, (0.0, 0.0, 1.0), (0, 0))


# ----------------------------------------------------------------------------------------------
# ConnectionFinder
# ----------------------------------------------------------------------------------------------
def _as_pairs(id1, id2):
    assert id1.dtype == np.int64 and id2.dtype == np.int64
    assert np.all(id1 < id2)
    pairs = list(zip(id1.tolist(), id2.tolist()))
    assert pairs == sorted(set(pairs))  # sorted, each pair once
    return pairs


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("max_dist", [0.0, 0.005, 0.2])
def test_connections_match_brute_force_random(seed, max_dist):
    rng = np.random.default_rng(seed)
    n = 400
    pos = rng.uniform(0.0, 8.0, size=(n, 3))
    rad = rng.uniform(0.2, 0.5, size=n)
    ids = rng.permutation(10 * n)[:n] + 7  # non-contiguous, unordered ids
    got = _as_pairs(*find_connections(pos, rad, ids, max_dist))
    assert got == _brute(pos, rad, ids, max_dist)
    assert len(got) > 0


def test_connections_2d_and_degenerate_extents():
    rng = np.random.default_rng(5)
    pos = np.c_[rng.uniform(0, 10, 300), rng.uniform(0, 0.5, 300), np.zeros(300)]
    rad = rng.uniform(0.1, 0.3, 300)
    ids = np.arange(300)
    assert _as_pairs(*find_connections(pos, rad, ids, 0.01)) == _brute(pos, rad, ids, 0.01)


@pytest.mark.parametrize("seed", [0, 1])
def test_connections_periodic_x_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, lx = 300, 6.0
    pos = np.c_[rng.uniform(-1.0, -1.0 + lx, n), rng.uniform(0, 6, n), rng.uniform(0, 6, n)]
    pos[:5, 0] += lx  # some centres outside the primary cell
    rad = rng.uniform(0.2, 0.4, n)
    ids = np.arange(n) * 3
    got = _as_pairs(*find_connections(pos, rad, ids, 0.05, periodic_x=True, lx=lx))
    ref = _brute(pos, rad, ids, 0.05, lx=lx)
    assert got == ref
    nonper = _as_pairs(*find_connections(pos, rad, ids, 0.05))
    assert set(nonper) < set(got)  # wrap-around pairs added


def test_connections_cubic_block_12_bonds():
    pos, rad = cubic_block([6, 6, 6], 0.5)
    ids = np.arange(216)
    id1, id2 = find_connections(pos, rad, ids, 0.005)  # gravity_cube.py settings
    pairs = _as_pairs(id1, id2)
    assert pairs == _brute(pos, rad, ids, 0.005)
    deg = np.bincount(np.r_[id1, id2], minlength=216)
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    interior = np.all((pos > lo + 1.01) & (pos < hi - 1.01), axis=1)
    assert np.all(deg[interior] == 12)
    assert deg.max() == 12 and deg.min() >= 3


def test_connections_gap_boundary_is_inclusive():
    pos = np.array([[0.0, 0.0, 0.0], [1.25, 0.0, 0.0]])
    rad = np.array([0.5, 0.5])
    ids = np.array([5, 2])
    id1, id2 = find_connections(pos, rad, ids, 0.25)  # gap == max_dist exactly
    assert id1.tolist() == [2] and id2.tolist() == [5]
    pos[1, 0] = np.nextafter(1.25, 2.0)
    assert find_connections(pos, rad, ids, 0.25)[0].size == 0
    # overlapping particles are connected as well (ESyS: |d|^2 <= (maxDist + r1 + r2)^2)
    pos[1, 0] = 0.3
    assert find_connections(pos, rad, ids, 0.0)[0].tolist() == [2]


def test_connections_empty_inputs():
    for n in (0, 1):
        id1, id2 = find_connections(np.zeros((n, 3)), np.full(n, 0.5), np.arange(n), 0.1)
        assert id1.size == 0 and id2.size == 0 and id1.dtype == np.int64


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(max_dist=-0.1), "max_dist"),
        (dict(max_dist=float("nan")), "max_dist"),
        (dict(max_dist="0.1"), "max_dist"),
        (dict(ids=np.array([0, 0, 1])), "ids"),
        (dict(ids=np.array([0.0, 1.0, 2.0])), "ids"),
        (dict(ids=np.arange(4)), "ids"),
        (dict(rad=np.array([0.5, -0.5, 0.5])), "rad"),
        (dict(pos=np.zeros((3, 2))), "pos"),
        (dict(pos=np.array([[0, 0, np.nan], [1, 0, 0], [2, 0, 0]])), "pos"),
        (dict(periodic_x=True, lx=0.0), "lx"),
        (dict(periodic_x=True, lx=2.0), "lx"),
        (dict(periodic_x="yes", lx=10.0), "periodic_x"),
    ],
)
def test_connections_validation(kwargs, word):
    args = dict(pos=np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), rad=np.full(3, 0.5),
                ids=np.arange(3), max_dist=0.01)
    args.update(kwargs)
    with pytest.raises(ValueError, match=word):
        find_connections(**args)


def test_connections_100k_particles_fast():
    pos, rad = cubic_block([50, 40, 50], 0.5)
    assert pos.shape[0] == 100_000
    ids = np.arange(pos.shape[0])
    find_connections(pos[:10], rad[:10], ids[:10], 0.005)  # JIT warm-up (cached)
    t0 = time.perf_counter()
    id1, id2 = find_connections(pos, rad, ids, 0.005)
    elapsed = time.perf_counter() - t0
    assert elapsed < 5.0
    deg = np.bincount(np.r_[id1, id2], minlength=pos.shape[0])
    assert deg.max() == 12
    d = np.linalg.norm(pos[id1] - pos[id2], axis=1)  # ids == row index here
    assert np.all(np.abs(d - 1.0) < 1e-9)
    # each of the 12 FCC neighbour directions of an interior site is found
    assert np.sum(deg == 12) > 50_000
