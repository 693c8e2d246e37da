"""ESyS 2.3.5's bond laws RotBondPrms, NRotShortBondPrms and CappedNRotBondPrms
(engine/laws/rot_bond.py, short_bond.py, capped_bond.py) beyond the trajectory cases
(tests/data/esys/m_rotbond_*, m_shortbond_*, m_cappedbond_*): the potential energy and bond count
ESyS's field savers wrote, the parameter checks and ESyS's constructor overloads, the constants
and forces from their formulas, and a squeezed bonded block (tests/bond_models.py) resumed from a
checkpoint in a new process (bit for bit) and run on two MPI ranks."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import bond_models
import numpy as np
import pytest
from helpers import rel_dev as _rel
from helpers import run_esys_script, run_model

from engine import Domain, Simulation
from engine.checkpoint import save_checkpoint
from engine.laws.capped_bond import CappedNRotBondPrms
from engine.laws.rot_bond import RotBondPrms
from engine.laws.short_bond import NRotShortBondPrms

HERE = Path(__file__).parent
DATA = HERE / "data" / "esys"
SAVER_CASES = sorted(p.name for p in DATA.glob("m_*") if (p / "esys_epot.dat").exists())
#: one case per law in the fast subset, the others slow
FAST_SAVER_CASES = {"m_rotbond_cluster4_break", "m_shortbond_gap_oblique",
                    "m_cappedbond_pull_capped_break"}
FIELDS = ("id", "pos", "vel", "angvel", "force", "torque", "pos_rebuild")
LAWS = sorted(bond_models.LAWS)


@pytest.mark.parametrize("case", [c if c in FAST_SAVER_CASES else
                                  pytest.param(c, marks=pytest.mark.slow) for c in SAVER_CASES])
def test_energy_and_count_match_esys_field_savers(case, tmp_path):
    run_esys_script(DATA / case / "script.py", tmp_path)
    for ours, theirs in (("epot.dat", "esys_epot.dat"), ("count.dat", "esys_count.dat")):
        a = np.loadtxt(DATA / case / theirs)
        b = np.loadtxt(tmp_path / ours)
        assert a.shape == b.shape, ours
        # ESyS writes %.10e: agreement to its printed digits
        assert np.abs(a - b).max() <= 1e-9 * max(np.abs(a).max(), 1e-300), ours


def _pair(ptype="NRotSphere", x1=1.2, r=(1.0, 0.5), two_d=False):
    lo, hi = (-10, -10, 0 if two_d else -10), (10, 10, 0 if two_d else 10)
    sim = Simulation(Domain(lo, hi, two_d=two_d), 3.0, 0.1, 1e-4, ptype)
    sim.add_particles([[0, 0, 0], [x1, 0, 0]], list(r), mass=[1.0, 0.125])
    sim.add_connections([0], [1], 1)
    return sim


def test_rot_bond_constants_follow_esys_scaling():
    def const(two_d=False, **kw):
        sim = _pair("RotSphere", 1.6, (1.0, 0.6), two_d)
        g = sim.add_interaction(RotBondPrms("b", 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 1, **kw))
        return g.const[0]
    # kr ks kb kt Fn_max Fs_max Mt_max Mb_max; R = d0/2 = 0.8 (or min radius 0.6), L = d0
    for c, rr in ((const(), 0.8), (const(meanR_scaling=False), 0.6)):
        a, j = rr * rr, 0.5 * rr ** 4
        np.testing.assert_allclose(c, [a / 1.6, 2 * a / 1.6, 4 * j / 2 / 1.6, 3 * j / 1.6,
                                       5 * a, 6 * a, 7 * j / rr, 8 * j / 2 / rr], rtol=1e-14)
    np.testing.assert_array_equal(const(scaling=False), [1, 2, 4, 3, 5, 6, 7, 8])
    np.testing.assert_array_equal(const(two_d=True), [1, 2, 4, 3, 5, 6, 7, 8])


def test_rot_bond_overloads_and_checks():
    ten = ("b", 1e5, 4e4, 4e4, 1e5, 1.0, 1.0, 1.0, 1.0, 1)
    p = RotBondPrms(*ten, False, False, 0.5)                    # ESyS's 13-argument overload
    assert (p.scaling, p.meanR_scaling, p.truncated) == (False, False, 0.5)
    assert RotBondPrms(*ten).scaling and RotBondPrms(*ten).meanR_scaling
    with pytest.raises(TypeError):                              # ESyS has no beta1/beta2 here
        RotBondPrms(*ten, True, True, 1.0, 1.0)
    with pytest.raises(ValueError, match="RotBondPrms: shearBrkForce must be > 0"):
        RotBondPrms("b", 1e5, 4e4, 4e4, 1e5, 1.0, 0.0, 1.0, 1.0, 1)
    with pytest.raises(ValueError, match="RotBondPrms: torsionK must be >= 0"):
        RotBondPrms("b", 1e5, 4e4, -1.0, 1e5, 1.0, 1.0, 1.0, 1.0, 1)
    with pytest.raises(ValueError, match="RotBondPrms: tag must be an integer"):
        RotBondPrms("b", 1e5, 4e4, 4e4, 1e5, 1.0, 1.0, 1.0, 1.0, 1.5)
    with pytest.raises(ValueError, match="RotBondPrms: meanR_scaling must be True or False"):
        RotBondPrms(*ten, True, "no")
    with pytest.raises(ValueError, match="RotSphere"):
        _pair("NRotSphere").add_interaction(RotBondPrms(*ten))


def test_rot_bond_energy_skips_zero_stiffness():
    sim = _pair("RotSphere", 1.6, (1.0, 0.6))
    g = sim.add_interaction(RotBondPrms("b", 1e3, 0.0, 0.0, 0.0, 1e6, 1e6, 1e6, 1e6, 1))
    sim.particles.vel[1] = [0.1, 0.2, 0.0]
    sim.run(20)
    kr = g.const[0, 0]
    assert g.potential_energy() == pytest.approx(0.5 * g.state[0, 0] ** 2 / kr, rel=1e-12)


def test_short_bond_rests_at_its_initial_distance():
    sim = _pair(x1=1.2)                                          # overlapping: r1 + r2 = 1.5
    g = sim.add_interaction(NRotShortBondPrms("b", 1000.0, 0.5, 1))
    sim.run(5)
    assert np.all(sim.particles.vel == 0.0) and g.potential_energy() == 0.0
    sim.particles.pos[1, 0] = 1.3                                # stretched by 0.1
    sim.run(1)
    assert sim.particles.force[0, 0] == pytest.approx(1000.0 * 0.1, rel=1e-12)
    assert g.potential_energy() == pytest.approx(0.5 * 100.0 ** 2 / 1000.0, rel=1e-12)
    sim.particles.pos[1, 0] = 1.2 + 0.5 * 1.2 + 1e-3              # beyond breakDistance * d0
    sim.run(2)
    assert g.n == 0


def test_short_and_capped_bond_checks():
    with pytest.raises(ValueError, match="NRotShortBondPrms: normalK must be > 0"):
        NRotShortBondPrms("b", 0.0, 0.5, 1)
    with pytest.raises(ValueError, match="NRotShortBondPrms: breakDistance must be > 0"):
        NRotShortBondPrms("b", 1.0, -0.5, 1)
    with pytest.raises(ValueError, match="CappedNRotBondPrms: maxForce must be > 0"):
        CappedNRotBondPrms("b", 1.0, 0.5, 0.0, 1)
    with pytest.raises(ValueError, match="CappedNRotBondPrms: tag must be an integer"):
        CappedNRotBondPrms("b", 1.0, 0.5, 0.1, "1")
    sim = _pair(x1=0.0)
    with pytest.raises(ValueError, match="same position"):
        sim.add_interaction(NRotShortBondPrms("b", 1.0, 0.5, 1))


def test_capped_bond_caps_the_relative_deformation():
    sim = _pair(x1=1.6)                                  # r0 = 1.5: e = 0.1 / 1.6 = 0.0625
    g = sim.add_interaction(CappedNRotBondPrms("b", 1000.0, 1.0, 0.02, 1))
    sim.run(1)
    assert sim.particles.force[0, 0] == pytest.approx(1000.0 * 0.02 * 1.6, rel=1e-12)
    sim = _pair(x1=1.51)
    g = sim.add_interaction(CappedNRotBondPrms("b", 1000.0, 1.0, 0.02, 1))
    sim.run(1)                                           # under the cap: the NRotBond force
    assert sim.particles.force[0, 0] == pytest.approx(1000.0 * 0.01, rel=1e-9)
    assert g.potential_energy() == pytest.approx(0.5 * 10.0 ** 2 / 1000.0, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_bond_law_resumes_bit_for_bit_in_a_new_process(law, tmp_path):
    sim = bond_models.build(law)
    sim.run(350)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(350)
    g = sim.group("bonds")
    assert 0 < g.n < g.n + g.n_broken                   # some bonds broke after the checkpoint
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(350); g = s.group('bonds')\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {FIELDS!r}}}, "
            f"state=g.state, const=g.const, id1=g.id1, id2=g.id2, n_broken=g.n_broken)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in FIELDS:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f
    for f in ("state", "const", "id1", "id2", "n_broken"):
        assert np.array_equal(got[f], getattr(g, f)), f


def _run(model, steps, out, ranks=1):
    return run_model(HERE / "bond_models.py", model, steps, out, ranks)



@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_bond_law_on_two_ranks(law, tmp_path):
    one = _run("bond-" + law, 700, tmp_path / "one.npz")
    two = _run("bond-" + law, 700, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    for f in ("pos", "vel", "angvel"):
        assert _rel(one, two, f) < 1e-9, f
    assert np.array_equal(one["bonds"], two["bonds"])           # the same bonds break
    assert one["bonds"][-1] < one["bonds"][0]
    assert np.array_equal(one["series_nbonds"], two["series_nbonds"])
    assert _rel(one, two, "series_epot") < 1e-9


def test_esys_id_pair_containers_and_group_handles():
    """As measured with ESyS 2.3.5's esys.lsm (Debian's /usr/bin/python3)."""
    import pickle

    from engine.compat.idpairs import (
        BondInteractionGroup,
        InteractionGroup,
        ParticleIdPair,
        ParticleIdPairSet,
        ParticleIdPairVector,
    )
    P = ParticleIdPair
    p = P(5, 2)
    assert (p[0], p[1], p[-1], len(p), hash(p)) == (2, 5, 5, 2, 10)
    assert tuple(p) == (2, 5) and p == P(2, 5) and not p < P(2, 5) and P(1, 9) < p
    assert tuple(pickle.loads(pickle.dumps(p))) == (2, 5)
    with pytest.raises(IndexError, match="Index 2 out of range"):
        p[2]
    with pytest.raises(TypeError):
        P(1.5, 2)
    f = lambda s: [tuple(q) for q in s]                         # noqa: E731
    a = ParticleIdPairSet([P(3, 1), P(2, 5), P(1, 3)])
    b = ParticleIdPairSet([P(5, 2), P(7, 0)])
    assert len(a) == 2 and f(a) == [(1, 3), (2, 5)]
    assert f(a.union(b)) == [(0, 7), (1, 3), (2, 5)]
    assert f(a.intersection(b)) == [(2, 5)] and f(a.difference(b)) == [(1, 3)]
    assert a == ParticleIdPairSet([P(1, 3), P(2, 5)]) and f(pickle.loads(pickle.dumps(a))) == f(a)
    v = ParticleIdPairVector([P(4, 1), P(0, 2)])
    assert len(v) == 2 and f(v) == [(1, 4), (0, 2)] and tuple(v[-2]) == (1, 4)
    v[0] = P(9, 8)
    v.append(P(3, 3))
    assert f(pickle.loads(pickle.dumps(v))) == [(8, 9), (0, 2), (3, 3)]
    with pytest.raises(IndexError, match="Index out of range"):
        v[3]
    with pytest.raises(TypeError, match="ParticleIdPair"):
        ParticleIdPairSet([(1, 2)])
    v.clear()
    assert len(v) == 0
    assert issubclass(BondInteractionGroup, InteractionGroup)
    for cls in (InteractionGroup, BondInteractionGroup):
        with pytest.raises(RuntimeError, match="cannot be instantiated from Python"):
            cls()


def test_checkpointer_snapshot_writes_esys_bond_types(tmp_path):
    """createCheckPointer's data file names each bonded group by ESyS's interaction type and
    gives a short bond's rest length, as ESyS 2.3.5 wrote it (identical file)."""
    snaps = HERE / "data" / "esys_snapshots"
    run_esys_script(snaps / "bond_types.py", tmp_path)
    assert ((tmp_path / "snap_t=10_1.txt").read_text()
            == (snaps / "bond_types_t=10_1.txt").read_text())


def test_bonds_run_from_lower_to_higher_id_once():
    """ESyS's tryInsert: a connection (2, 0) is the bond 0-2; a pair connected twice is one bond."""
    sim = Simulation(Domain((-10, -10, -10), (10, 10, 10)), 3.0, 0.1, 1e-4, "RotSphere")
    sim.add_particles([[0, 0, 0], [1.6, 0, 0], [0, 1.5, 0]], [1.0, 0.6, 0.5])
    sim.add_connections([2, 0, 1, 0], [0, 1, 0, 2], 1)
    g = sim.add_interaction(RotBondPrms("b", 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1))
    assert g.id1.tolist() == [0, 0] and g.id2.tolist() == [2, 1]
