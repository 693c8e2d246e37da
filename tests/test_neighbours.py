"""Verlet list against brute force, rebuild policy, and pair histories across rebuilds."""
from __future__ import annotations

import numpy as np
import pytest

from engine import Domain, NRotElasticPrms, NRotFrictionPrms, Simulation
from engine.geometry import random_box_pack
from engine.neighbours import NeighbourList


def brute_pairs(pos, rad, ids, skin, periodic_x=False, lx=0.0):
    """All id pairs (a < b) with |x_a - x_b| <= r_a + r_b + skin, O(N^2)."""
    d = pos[:, None, :] - pos[None, :, :]
    if periodic_x:
        d[..., 0] -= lx * np.floor(d[..., 0] / lx + 0.5)
    d2 = (d ** 2).sum(axis=-1)
    cut = rad[:, None] + rad[None, :] + skin
    i, j = np.nonzero(np.triu(d2 <= cut * cut, k=1))
    return {(min(ids[a], ids[b]), max(ids[a], ids[b])) for a, b in zip(i, j)}


def list_pairs(nb, ids):
    out = {(min(ids[a], ids[b]), max(ids[a], ids[b])) for a, b in zip(nb.pair_i, nb.pair_j)}
    assert len(out) == nb.n_pairs, "duplicate pairs in the Verlet list"
    assert np.all(nb.pair_i != nb.pair_j)
    return out


def shuffled_ids(n, seed):
    rng = np.random.default_rng(seed)
    return rng.permutation(np.arange(1000, 1000 + 3 * n))[:n]


CASES = [
    # name, lo, hi, rmin, rmax, periodic, grid_spacing, verlet
    ("3d", (-4, -4, -4), (4, 4, 4), 0.3, 0.7, False, 2.0, 0.3),
    ("3d_fine_grid", (-4, -4, -4), (4, 4, 4), 0.3, 0.7, False, 0.5, 0.4),
    ("2d", (-8, -8, 0), (8, 8, 0), 0.2, 0.6, False, 1.5, 0.2),
    ("periodic", (-6, -3, -3), (6, 3, 3), 0.3, 0.6, True, 1.5, 0.25),
    ("periodic_2cells", (-2.5, -3, -3), (2.5, 3, 3), 0.3, 0.6, True, 2.5, 0.25),
    ("periodic_2d", (-6, -6, 0), (6, 6, 0), 0.3, 0.6, True, 1.5, 0.25),
]


@pytest.mark.parametrize("name,lo,hi,rmin,rmax,periodic,gs,vd", CASES, ids=[c[0] for c in CASES])
def test_verlet_list_equals_brute_force_on_packing(name, lo, hi, rmin, rmax, periodic, gs, vd):
    pos, rad = random_box_pack(lo, hi, rmin, rmax, max_insert_fails=300, seed=11,
                               periodic_x=periodic)
    dom = Domain(lo, hi, periodic_x=periodic, two_d=(lo[2] == hi[2]))
    ids = shuffled_ids(len(pos), 1)
    nb = NeighbourList(gs, vd)
    nb.build(pos, rad, ids, dom)
    expect = brute_pairs(pos, rad, ids, vd, periodic, dom.length_x)
    assert len(expect) > len(pos)  # a dense packing: many pairs
    assert list_pairs(nb, ids) == expect
    if periodic:  # pairs across the periodic boundary were found
        dx = np.abs(pos[nb.pair_i, 0] - pos[nb.pair_j, 0])
        assert np.any(dx > 0.5 * dom.length_x)


@pytest.mark.parametrize("periodic,two_d", [(False, False), (True, False), (False, True)])
@pytest.mark.parametrize("seed", [0, 1])
def test_verlet_list_equals_brute_force_random_overlapping(periodic, two_d, seed):
    """Uniform random centres (deep overlaps, empty cells, clusters) and mixed radii."""
    rng = np.random.default_rng(seed)
    n = 400
    lo = np.array([-5.0, -5.0, -5.0])
    hi = np.array([5.0, 5.0, 5.0])
    if two_d:
        lo[2] = hi[2] = 0.0
    pos = rng.uniform(lo, hi, size=(n, 3))
    pos[: n // 4] = rng.normal(0.0, 0.7, size=(n // 4, 3))  # a dense cluster
    if two_d:
        pos[:, 2] = 0.0
    pos = np.clip(pos, lo, np.nextafter(hi, lo))
    rad = rng.uniform(0.05, 0.6, size=n)
    ids = shuffled_ids(n, seed + 7)
    vd = 0.3
    for gs in (0.4, 1.0, 3.3):
        dom = Domain(tuple(lo), tuple(hi), periodic_x=periodic, two_d=two_d)
        nb = NeighbourList(gs, vd)
        nb.build(pos, rad, ids, dom)
        assert list_pairs(nb, ids) == brute_pairs(pos, rad, ids, vd, periodic, dom.length_x)


def test_simulation_pair_list_matches_brute_force_after_motion():
    """The list the simulation keeps stays a superset of the touching pairs between rebuilds
    and equals the brute-force list right after each rebuild."""
    lo, hi = (-2.5, -2.5, -2.5), (2.5, 2.5, 2.5)
    pos, rad = random_box_pack(lo, hi, 0.3, 0.6, max_insert_fails=200, seed=5)
    assert 100 < len(pos) < 600
    sim = Simulation(Domain((-6, -6, -6), (6, 6, 6)), grid_spacing=1.5, verlet_dist=0.3,
                     dt=2e-3)
    rng = np.random.default_rng(2)
    sim.add_particles(pos=pos, rad=rad, vel=rng.normal(0, 1.0, size=pos.shape))
    sim.add_interaction(NRotElasticPrms("e", 200.0))
    builds = 0
    for _ in range(150):
        sim.step_once()
        p = sim.particles
        nb = sim.neighbours
        ids = p.id
        have = list_pairs(nb, ids)
        # no touching pair is ever missing from the list
        assert brute_pairs(p.pos, p.rad, ids, 0.0) <= have
        if nb.n_builds != builds:
            builds = nb.n_builds
            assert have == brute_pairs(p.pos_rebuild, p.rad, ids, sim.neighbours.verlet_dist)
    assert builds >= 3


def test_rebuild_skipped_until_half_verlet_dist():
    dt = 0.01
    vd = 0.55  # threshold 0.275: rebuild when a particle has moved 0.28
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), grid_spacing=2.0, verlet_dist=vd,
                     dt=dt)
    sim.add_particles(pos=[[0, 0, 0], [5, 0, 0], [0, 5, 0]], rad=0.5,
                      vel=[[1.0, 0, 0], [0, 0, 0], [0, 0, 0]])
    sim.add_interaction(NRotElasticPrms("e", 100.0))
    assert sim.neighbours.n_builds == 0
    sim.step_once()
    assert sim.neighbours.n_builds == 1  # the forced first build
    # at the start of step s the particle has moved (s - 1) * 0.01 since the last build
    for s in range(2, 29):
        sim.step_once()
        assert sim.neighbours.n_builds == 1, s
    sim.step_once()  # step 29: moved 0.28 > 0.275
    assert sim.neighbours.n_builds == 2
    np.testing.assert_allclose(sim.particles.pos_rebuild[0], sim.particles.pos[0] - [0.01, 0, 0],
                               atol=1e-12)
    for _ in range(27):
        sim.step_once()
    assert sim.neighbours.n_builds == 2
    sim.step_once()
    assert sim.neighbours.n_builds == 3


def test_slow_particles_never_rebuild():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), grid_spacing=2.0, verlet_dist=0.5,
                     dt=0.01)
    sim.add_particles(pos=[[0, 0, 0], [3, 0, 0]], rad=1.0,
                      vel=[[0.1, 0, 0], [-0.08, 0.08, 0]])
    sim.run(200)  # each moved < 0.25 in total
    assert sim.neighbours.n_builds == 1


def test_adding_particles_forces_a_rebuild():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), grid_spacing=2.0, verlet_dist=0.5,
                     dt=0.01)
    sim.add_particles(pos=[[0, 0, 0]], rad=1.0)
    sim.add_interaction(NRotElasticPrms("e", 100.0))
    sim.run(3)
    assert sim.neighbours.n_builds == 1 and sim.neighbours.n_pairs == 0
    sim.add_particles(pos=[[1.9, 0, 0]], rad=1.0)
    sim.step_once()
    assert sim.neighbours.n_builds == 2 and sim.neighbours.n_pairs == 1
    assert sim.particles.force[0, 0] < 0


# --------------------------------------------------------------------------- histories
def pressed_pair_sim(with_runner: bool):
    """A (id 20) and B (id 30) pressed together and sheared; optionally a fast particle (id 10,
    stored in slot 0) that flies out of the domain, forcing rebuilds and a removal that shifts
    the storage slots of A and B."""
    big = 1e14
    sim = Simulation(Domain((-10, -10, -10), (10, 10, 10)), grid_spacing=2.5, verlet_dist=0.5,
                     dt=1e-3)
    if with_runner:
        sim.add_particles(pos=[[5.0, -6.0, 3.0]], rad=0.5, vel=[[400.0, 0, 0]], ids=[10])
    sim.add_particles(pos=[[0, 0, 0], [0, 1.95, 0]], rad=1.0, mass=big,
                      vel=[[0, 0, 0], [0.2, 0, 0.1]], ids=[20, 30])
    sim.add_interaction(NRotFrictionPrms("f", normalK=1000.0, dynamicMu=10.0, shearK=900.0))
    return sim


def force_on(sim, pid):
    return sim.particles.force[int(np.flatnonzero(sim.particles.id == pid)[0])].copy()


def test_friction_history_survives_rebuilds_and_slot_changes():
    ref = pressed_pair_sim(False)
    run = pressed_pair_sim(True)
    for step in range(40):
        ref.step_once()
        run.step_once()
        np.testing.assert_array_equal(force_on(run, 30), force_on(ref, 30), err_msg=str(step))
        np.testing.assert_array_equal(force_on(run, 20), force_on(ref, 20), err_msg=str(step))
    assert ref.neighbours.n_builds == 1
    assert run.neighbours.n_builds > 5  # the runner forced rebuilds
    assert run.n_removed == 1 and run.particles.id.tolist() == [20, 30]  # slots shifted
    # the shear spring kept growing through all of that
    fs = force_on(ref, 30)
    assert abs(fs[0]) > 30 * 900.0 * 0.2 * 1e-3 * 0.9


def test_friction_history_survives_forced_rebuild():
    sim = pressed_pair_sim(False)
    sim.run(20)
    hist_before = sim.pair_groups[0].history.copy()
    assert np.linalg.norm(hist_before) > 0
    builds = sim.neighbours.n_builds
    # a far-away particle with a lower id than both: forces a rebuild
    sim.add_particles(pos=[[-8, -8, -8]], rad=0.5, ids=[1])
    ref = pressed_pair_sim(False)
    ref.run(20)
    sim.step_once()
    ref.step_once()
    assert sim.neighbours.n_builds == builds + 1
    np.testing.assert_array_equal(force_on(sim, 30), force_on(ref, 30))
    np.testing.assert_array_equal(sim.pair_groups[0].history, ref.pair_groups[0].history)
