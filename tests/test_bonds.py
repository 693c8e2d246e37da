"""Bonded laws: NRotBond and BrittleBeam forces against the analytic beam values for small
displacements, the Mohr-Coulomb breaking criterion in tension, shear, bending and twist, and
exclusions (a pair is in the bonded group or the unbonded one, never both)."""
import numpy as np
import pytest

from engine import Domain, FrictionPrms, NRotFrictionPrms, Simulation
from engine.laws.brittle_beam import BrittleBeamPrms
from engine.laws.nrot_bond import NRotBondPrms

E, NU = 1e5, 0.25
G = E / (2 * (1 + NU))
R = 1.0                       # beam radius = half the centre distance (two unit spheres)
L = 2.0
KR, KS = np.pi * E * R * R / L, np.pi * G * R * R / L
KB, KT = np.pi * E * (R ** 4 / 4) / L, np.pi * G * (R ** 4 / 2) / L


def beam_pair(cohesion=1e9, tan_angle=1.0, two_d=False):
    dom = Domain((-20, -20, -20 if not two_d else 0), (20, 20, 20 if not two_d else 0),
                 two_d=two_d)
    sim = Simulation(dom, 5.0, 0.1, 1e-4, "RotSphere")
    sim.add_particles([[0, 0, 0], [2, 0, 0]], [1.0, 1.0], mass=[1.0, 1.0])
    sim.add_connections([0], [1], 1)
    g = sim.add_interaction(BrittleBeamPrms("beam", E, NU, cohesion, tan_angle, 1))
    return sim, g


def rotate_second(sim, axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    sim.particles.quat[1] = [np.cos(angle / 2), *(np.sin(angle / 2) * a)]


def test_beam_constants():
    sim, g = beam_pair()
    assert np.allclose(g.const[0, :4], [KR, KS, KB, KT])


def test_beam_tension_force():
    sim, _ = beam_pair()
    sim.particles.pos[1, 0] += 1e-5
    sim.compute_forces()
    assert sim.particles.force[0] == pytest.approx([KR * 1e-5, 0, 0], rel=1e-9)
    assert np.allclose(sim.particles.force[0], -sim.particles.force[1])
    assert np.allclose(sim.particles.torque, 0)


def test_beam_shear_force_and_moment():
    d = 1e-5
    sim, _ = beam_pair()
    sim.particles.pos[1, 1] += d
    sim.compute_forces()
    f = sim.particles.force
    # shear: ks * (r1 + r2) * gamma with gamma = d / L
    assert f[0, 1] == pytest.approx(KS * L * d / L, rel=1e-6)
    assert np.allclose(f[0], -f[1])
    # the shear couple is shared by the two spheres in proportion to their radii
    assert sim.particles.torque[0, 2] == pytest.approx(sim.particles.torque[1, 2], rel=1e-9)
    assert sim.particles.torque[0, 2] == pytest.approx(0.5 * f[0, 1] * L, rel=1e-6)


# the twist and bend angles come from acos, which resolves small angles to ~1e-8: use 1e-3 rad
def test_beam_twist_moment():
    a = 1e-3
    sim, _ = beam_pair()
    rotate_second(sim, (1, 0, 0), a)
    sim.compute_forces()
    assert sim.particles.torque[0] == pytest.approx([KT * a, 0, 0], rel=1e-5)
    assert sim.particles.torque[1] == pytest.approx([-KT * a, 0, 0], rel=1e-5)
    assert np.allclose(sim.particles.force, 0)


def test_beam_bending_moment():
    a = 1e-3
    sim, _ = beam_pair()
    rotate_second(sim, (0, 0, 1), a)
    sim.compute_forces()
    t = sim.particles.torque
    fs = 0.5 * KS * L * a          # shear force that comes with the bending
    assert sim.particles.force[0, 1] == pytest.approx(-fs, rel=1e-5)
    # bending moment kb a / 2 on each sphere, opposite; the shear moment on both
    bend = 0.5 * (t[0, 2] - t[1, 2])
    assert bend == pytest.approx(KB * a / 2, rel=1e-5)
    assert 0.5 * (t[0, 2] + t[1, 2]) == pytest.approx(-fs * 1.0, rel=1e-5)


def test_beam_2d_constants_unscaled():
    sim, g = beam_pair(two_d=True)
    assert np.allclose(g.const[0, :4], [np.pi * E, np.pi * G, np.pi * E, np.pi * G])


C = 10.0
FN_MAX = np.pi * C * R * R            # tanAngle = 1
FS_MAX = np.pi * C * R * R
MB_MAX = np.pi * C * (R ** 4 / 4) / R
MT_MAX = np.pi * C * (R ** 4 / 2) / R


def _breaks(setup) -> bool:
    sim, g = beam_pair(cohesion=C)
    setup(sim)
    sim.start()
    v0 = (sim.particles.pos.copy(), sim.particles.quat.copy())
    sim.step_once()                   # forces measured in this step ...
    sim.particles.pos[:] = v0[0]
    sim.particles.quat[:] = v0[1]
    sim.particles.vel[:] = 0
    sim.particles.angvel[:] = 0
    sim.step_once()                   # ... and the bond is tested at the start of the next
    return g.n == 0


@pytest.mark.parametrize("factor, broken", [(0.98, False), (1.02, True)])
def test_break_in_tension(factor, broken):
    dx = factor * FN_MAX / KR
    assert _breaks(lambda s: s.particles.pos.__setitem__((1, 0), 2 + dx)) is broken


@pytest.mark.parametrize("factor, broken", [(0.98, False), (1.02, True)])
def test_break_in_shear(factor, broken):
    dy = factor * FS_MAX / KS          # |Fs| = ks * L * (dy / L)
    assert _breaks(lambda s: s.particles.pos.__setitem__((1, 1), dy)) is broken


@pytest.mark.parametrize("factor, broken", [(0.98, False), (1.02, True)])
def test_break_in_twist(factor, broken):
    a = factor * MT_MAX / KT
    assert _breaks(lambda s: rotate_second(s, (1, 0, 0), a)) is broken


def test_break_in_bending():
    # bending alone: sigma = Mb/Mb_max, tau = Fs/Fs_max from the accompanying shear; the bond
    # breaks when tau > 1 - sigma. Find the angle where that happens and test either side.
    def crit(a):
        mb = 0.5 * KB * a
        fs = 0.5 * KS * L * a
        return fs / FS_MAX - (1 - mb / MB_MAX)
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if crit(mid) < 0 else (lo, mid)
    assert not _breaks(lambda s: rotate_second(s, (0, 0, 1), 0.98 * lo))
    assert _breaks(lambda s: rotate_second(s, (0, 0, 1), 1.02 * lo))


def test_compression_does_not_break():
    assert not _breaks(lambda s: s.particles.pos.__setitem__((1, 0), 2 - 3 * FN_MAX / KR))


def nrot_pair(scaling=True, break_distance=0.1):
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 5.0, 0.1, 1e-3)
    sim.add_particles([[0, 0, 0], [2.5, 0, 0]], [1.0, 1.5], mass=[1.0, 1.0])
    sim.add_connections([0], [1], 1)
    g = sim.add_interaction(NRotBondPrms("b", 1000.0, break_distance, 1, scaling))
    return sim, g


@pytest.mark.parametrize("scaling, k", [(True, 1000.0 * 2.5 / 4), (False, 1000.0)])
def test_nrot_bond_force(scaling, k):
    sim, _ = nrot_pair(scaling)
    sim.particles.pos[1, 0] = 2.5 + 0.01
    sim.compute_forces()
    assert sim.particles.force[0, 0] == pytest.approx(k * 0.01, rel=1e-9)
    sim.particles.pos[1, 0] = 2.5 - 0.01          # compression pushes apart
    sim.compute_forces()
    assert sim.particles.force[0, 0] == pytest.approx(-k * 0.01, rel=1e-9)


def test_nrot_bond_breaks_beyond_relative_distance():
    sim, g = nrot_pair(break_distance=0.1)
    sim.particles.vel[1, 0] = 10.0
    sim.particles.vel[0, 0] = -10.0
    sim.start()
    for _ in range(400):
        sim.step_once()
        if g.n == 0:
            break
    assert g.n == 0 and g.n_broken == 1
    d = np.linalg.norm(sim.particles.pos[1] - sim.particles.pos[0])
    assert d - 2.5 > 0.1 * 2.5


def test_exclusion_then_admission_after_break():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 5.0, 0.1, 1e-4, "RotSphere")
    sim.add_particles([[0, 0, 0], [1.99, 0, 0]], [1.0, 1.0], mass=[1.0, 1.0],
                      vel=[[-0.5, 0, 0], [0.5, 0, 0]])
    sim.add_connections([0], [1], 1)
    beam = sim.add_interaction(BrittleBeamPrms("beam", E, NU, 1.0, 1.0, 1))
    fric = sim.add_interaction(FrictionPrms("friction", E, NU, 0.4, 0.6))
    sim.create_exclusion("beam", "friction")
    sim.start()
    assert beam.n == 1 and fric.keys.shape[0] == 0      # bonded, so not in the friction group
    sim.particles.vel[:] = [[0.5, 0, 0], [-0.5, 0, 0]]   # compress hard: the bond fails
    for _ in range(3000):
        sim.step_once()
        if beam.n == 0:
            break
    assert beam.n == 0
    sim.step_once()
    assert fric.keys.shape[0] == 1                       # now an unbonded contact


def test_bond_momentum_conserved():
    sim, _ = beam_pair(cohesion=1e9)
    sim.particles.vel[:] = [[0.1, 0.2, -0.1], [-0.3, 0.0, 0.2]]
    sim.particles.angvel[:] = [[0.5, -0.2, 0.1], [0.0, 0.3, -0.4]]
    p0 = (sim.particles.mass[:, None] * sim.particles.vel).sum(0)
    sim.run(500)
    p1 = (sim.particles.mass[:, None] * sim.particles.vel).sum(0)
    assert np.allclose(p0, p1, atol=1e-12)


def test_bond_to_missing_particle_is_an_error():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 5.0, 0.1, 1e-4, "RotSphere")
    sim.add_particles([[0, 0, 0], [2, 0, 0]], [1.0, 1.0])
    with pytest.raises(ValueError, match="particle id"):
        sim.add_connections([0], [7], 1)


def test_brittle_beam_validation():
    with pytest.raises(ValueError, match="cohesion"):
        BrittleBeamPrms("b", E, NU, -1.0, 1.0, 1)
    with pytest.raises(ValueError, match="poissonsRatio"):
        BrittleBeamPrms("b", E, 0.7, 1.0, 1.0, 1)
    with pytest.raises(ValueError, match="breakDistance"):
        NRotBondPrms("b", 1.0, 0.0, 1)


def test_brittle_beam_needs_rotspheres():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 5.0, 0.1, 1e-4)
    with pytest.raises(ValueError, match="RotSphere"):
        sim.add_interaction(BrittleBeamPrms("b", E, NU, 1.0, 1.0, 1))


def test_unbonded_friction_unaffected_without_exclusion():
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 5.0, 0.1, 1e-4)
    sim.add_particles([[0, 0, 0], [1.99, 0, 0]], [1.0, 1.0])
    g = sim.add_interaction(NRotFrictionPrms("f", 1000.0, 0.6, 100.0))
    sim.run(1)
    assert g.keys.shape[0] == 1


def test_an_unbonded_group_can_exclude_another(make_sim):
    """createExclusion with a pair group as the excluder: the second group skips every pair of
    the first (it used to fail: a pair group's keys were taken for a method)."""
    from engine import NRotElasticPrms
    sim = make_sim(dt=1e-3)
    sim.add_particles(pos=[[-0.9, 0, 0], [0.9, 0, 0], [3.0, 0, 0]], rad=1.0)
    sim.add_interaction(NRotElasticPrms("elastic", 1000.0))
    sim.add_interaction(NRotFrictionPrms("friction", 1000.0, 0.5, 100.0))
    sim.create_exclusion("elastic", "friction")
    sim.run(10)
    assert sim.group("elastic").keys.shape[0] == 2            # 0-1 and 1-2 in the Verlet list
    assert sim.group("friction").keys.shape[0] == 0           # both excluded
    assert sim.particles.vel[0, 0] < 0 < sim.particles.vel[1, 0]   # the elastic one acts
