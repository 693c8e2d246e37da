"""Bad parameters raise ValueError naming the offending parameter."""
from __future__ import annotations

import math

import pytest

from engine import (
    Domain,
    FrictionPrms,
    GravityPrms,
    LinDampingPrms,
    NRotBondedWallPrms,
    NRotElasticPrms,
    NRotElasticWallPrms,
    NRotFrictionPrms,
    RotDampingPrms,
    RotElasticPrms,
    RotFrictionPrms,
    ServoWallLoader,
    Simulation,
    WallLoader,
)

BAD_POSITIVE = [0.0, -1.0, math.nan, math.inf, "1", None, True]
BAD_NONNEG = [-1e-9, -1.0, math.nan, -math.inf, "0", None, False]


# ------------------------------------------------------------------- law parameter records
@pytest.mark.parametrize("bad", BAD_POSITIVE)
@pytest.mark.parametrize("make", [
    lambda k: NRotElasticPrms("e", normalK=k),
    lambda k: RotElasticPrms("e", normalK=k),
    lambda k: NRotFrictionPrms("f", normalK=k, dynamicMu=0.5, shearK=1.0),
    lambda k: RotFrictionPrms("f", normalK=k, dynamicMu=0.5, staticMu=0.6, shearK=1.0),
    lambda k: NRotElasticWallPrms("w", "floor", normalK=k),
    lambda k: NRotBondedWallPrms("w", "floor", normalK=k, particleTag=1),
], ids=["NRotElastic", "RotElastic", "NRotFriction", "RotFriction", "ElasticWall", "BondedWall"])
def test_normalK_must_be_positive(make, bad):
    with pytest.raises(ValueError, match="normalK"):
        make(bad)


@pytest.mark.parametrize("bad", BAD_NONNEG)
@pytest.mark.parametrize("make", [
    lambda v: NRotFrictionPrms("f", normalK=1.0, dynamicMu=0.5, shearK=v),
    lambda v: RotFrictionPrms("f", normalK=1.0, dynamicMu=0.5, staticMu=0.6, shearK=v),
], ids=["NRotFriction", "RotFriction"])
def test_shearK_must_be_nonnegative(make, bad):
    with pytest.raises(ValueError, match="shearK"):
        make(bad)


@pytest.mark.parametrize("bad", BAD_NONNEG)
@pytest.mark.parametrize("make", [
    lambda v: NRotFrictionPrms("f", normalK=1.0, dynamicMu=v, shearK=1.0),
    lambda v: RotFrictionPrms("f", normalK=1.0, dynamicMu=v, staticMu=0.6, shearK=1.0),
    lambda v: FrictionPrms("f", youngsModulus=1.0, poissonsRatio=0.25, dynamicMu=v, staticMu=0.6),
], ids=["NRotFriction", "RotFriction", "Friction"])
def test_dynamicMu_must_be_nonnegative(make, bad):
    with pytest.raises(ValueError, match="dynamicMu"):
        make(bad)


@pytest.mark.parametrize("bad", BAD_NONNEG)
def test_staticMu_must_be_nonnegative(bad):
    with pytest.raises(ValueError, match="staticMu"):
        FrictionPrms("f", youngsModulus=1.0, poissonsRatio=0.25, dynamicMu=0.5, staticMu=bad)


def test_zero_shear_and_friction_are_allowed():
    NRotFrictionPrms("f", normalK=1.0, dynamicMu=0.0, shearK=0.0)
    FrictionPrms("f", youngsModulus=1.0, poissonsRatio=0.0, dynamicMu=0.0, staticMu=0.0)


@pytest.mark.parametrize("bad", BAD_POSITIVE)
def test_youngsModulus_must_be_positive(bad):
    with pytest.raises(ValueError, match="youngsModulus"):
        FrictionPrms("f", youngsModulus=bad, poissonsRatio=0.25, dynamicMu=0.5, staticMu=0.6)


@pytest.mark.parametrize("bad", [-1.0, 0.5, 0.7, math.nan])
def test_poissonsRatio_range(bad):
    with pytest.raises(ValueError, match="poissonsRatio"):
        FrictionPrms("f", youngsModulus=1.0, poissonsRatio=bad, dynamicMu=0.5, staticMu=0.6)


@pytest.mark.parametrize("bad", BAD_POSITIVE)
@pytest.mark.parametrize("cls", [LinDampingPrms, RotDampingPrms])
def test_viscosity_must_be_positive(cls, bad):
    with pytest.raises(ValueError, match="viscosity"):
        cls("d", viscosity=bad)


@pytest.mark.parametrize("bad", [0, -3, 1.5, 2.0, "10", None, True])
@pytest.mark.parametrize("cls", [LinDampingPrms, RotDampingPrms])
def test_maxIterations_must_be_integer_at_least_one(cls, bad):
    with pytest.raises(ValueError, match="maxIterations"):
        cls("d", viscosity=1.0, maxIterations=bad)


@pytest.mark.parametrize("bad", ["yes", 2, None, 0.5])
def test_scaling_must_be_boolean(bad):
    with pytest.raises(ValueError, match="scaling"):
        NRotElasticPrms("e", normalK=1.0, scaling=bad)


@pytest.mark.parametrize("bad", [(0, 1), (0, math.nan, 0), (0, 0, math.inf), (0, "a", 0)])
def test_gravity_acceleration(bad):
    with pytest.raises(ValueError, match="acceleration"):
        GravityPrms("g", bad)


@pytest.mark.parametrize("bad", ["", None, 3])
def test_group_name_must_be_nonempty_string(bad):
    with pytest.raises(ValueError, match="name"):
        NRotElasticPrms(bad, normalK=1.0)


def test_bonded_wall_particleTag_integer():
    with pytest.raises(ValueError, match="particleTag"):
        NRotBondedWallPrms("bw", "floor", 1.0, particleTag=1.5)


# ------------------------------------------------------------------- simulation set-up
@pytest.mark.parametrize("bad", [0.0, -0.001, math.nan, "0.1", None])
def test_dt_must_be_positive(small_sim, bad):
    with pytest.raises(ValueError, match="dt"):
        Simulation(Domain((-1, -1, -1), (1, 1, 1)), 1.0, 0.1, dt=bad)
    s = small_sim()
    with pytest.raises(ValueError, match="dt"):
        s.set_dt(bad)
    assert s.dt == 0.001


@pytest.mark.parametrize("bad", ["Sphere", "nrotsphere", "", None])
def test_unknown_particle_type(small_sim, bad):
    with pytest.raises(ValueError, match="particleType"):
        small_sim(particle_type=bad)


@pytest.mark.parametrize("kw,name", [({"grid_spacing": 0.0}, "gridSpacing"),
                                     ({"verlet_dist": -1.0}, "verletDist")])
def test_neighbour_search_parameters(kw, name):
    args = {"grid_spacing": 2.5, "verlet_dist": 0.5}
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        Simulation(Domain((-1, -1, -1), (1, 1, 1)), dt=0.1, **args)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_radius_must_be_positive(small_sim, bad):
    s = small_sim()
    with pytest.raises(ValueError, match="radius"):
        s.add_particles(pos=[[0, 0, 0], [3, 0, 0]], rad=[1.0, bad], mass=[1.0, 1.0])
    assert s.particles.n == 0  # nothing half-added


@pytest.mark.parametrize("bad", [0.0, -2.0, math.nan])
def test_mass_must_be_positive(small_sim, bad):
    s = small_sim()
    with pytest.raises(ValueError, match="mass"):
        s.add_particles(pos=[[0, 0, 0], [3, 0, 0]], rad=1.0, mass=[bad, 1.0])
    assert s.particles.n == 0


@pytest.mark.parametrize("where", [[10.5, 0, 0], [0, -11, 0], [0, 0, 10.001]])
def test_particle_outside_domain(small_sim, where):
    s = small_sim()
    with pytest.raises(ValueError, match="outside the spatial domain"):
        s.add_particles(pos=[[0, 0, 0], where], rad=0.5)
    assert s.particles.n == 0


def test_particle_outside_non_periodic_y_of_periodic_domain():
    s = Simulation(Domain((-10, -10, -10), (10, 10, 10), periodic_x=True), 2.5, 0.5, 0.001)
    s.add_particles(pos=[[10.5, 0, 0]], rad=0.5)  # x is periodic: fine
    with pytest.raises(ValueError, match="outside the spatial domain"):
        s.add_particles(pos=[[0, 10.5, 0]], rad=0.5)


def test_non_finite_position(small_sim):
    with pytest.raises(ValueError, match="position"):
        small_sim().add_particles(pos=[[0, math.nan, 0]], rad=0.5)


def test_duplicate_particle_id(small_sim):
    s = small_sim()
    s.add_particles(pos=[[0, 0, 0]], rad=0.5, ids=[7])
    with pytest.raises(ValueError, match="particle id 7"):
        s.add_particles(pos=[[3, 0, 0]], rad=0.5, ids=[7])
    with pytest.raises(ValueError, match="particle id 4"):
        s.add_particles(pos=[[3, 0, 0], [5, 0, 0]], rad=0.5, ids=[4, 4])
    assert s.particles.n == 1


def test_negative_particle_id(small_sim):
    with pytest.raises(ValueError, match="particle id"):
        small_sim().add_particles(pos=[[0, 0, 0]], rad=0.5, ids=[-1])


@pytest.mark.parametrize("second", [
    NRotElasticPrms("g", normalK=2.0),
    NRotFrictionPrms("g", normalK=1.0, dynamicMu=0.5, shearK=1.0),
    GravityPrms("g", (0, -1, 0)),
    LinDampingPrms("g", viscosity=1.0),
    NRotElasticWallPrms("g", "floor", 1.0),
])
def test_duplicate_group_name(small_sim, second):
    s = small_sim()
    s.add_wall("floor", (0, -5, 0), (0, 1, 0))
    s.add_interaction(NRotElasticPrms("g", normalK=1.0))
    with pytest.raises(ValueError, match="'g'"):
        s.add_interaction(second)


def test_only_one_damping_of_a_kind(small_sim):
    s = small_sim()
    s.add_interaction(LinDampingPrms("d1", 1.0))
    with pytest.raises(ValueError, match="LinDampingPrms"):
        s.add_interaction(LinDampingPrms("d2", 1.0))


def test_duplicate_wall_name(small_sim):
    s = small_sim()
    s.add_wall("floor", (0, 0, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="floor"):
        s.add_wall("floor", (0, 1, 0), (0, 1, 0))


@pytest.mark.parametrize("normal", [(0, 0, 0), (0.0, -0.0, 0.0)])
def test_zero_wall_normal(small_sim, normal):
    with pytest.raises(ValueError, match="normal"):
        small_sim().add_wall("w", (0, 0, 0), normal)


@pytest.mark.parametrize("normal", [(0, 1), (0, math.nan, 1)])
def test_bad_wall_normal(small_sim, normal):
    with pytest.raises(ValueError, match="normal"):
        small_sim().add_wall("w", (0, 0, 0), normal)


def test_wall_normal_is_normalised(small_sim):
    w = small_sim().add_wall("w", (0, 0, 0), (0, 3, 4))
    assert w.normal.tolist() == pytest.approx([0, 0.6, 0.8])


@pytest.mark.parametrize("prms", [NRotElasticWallPrms("w", "nowall", 1.0),
                                  NRotBondedWallPrms("w", "nowall", 1.0, 2)])
def test_wall_group_with_unknown_wall(small_sim, prms):
    s = small_sim()
    s.add_wall("floor", (0, 0, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="nowall"):
        s.add_interaction(prms)
    assert s.wall_groups == []


def test_wall_operations_with_unknown_names(small_sim):
    s = small_sim()
    s.add_wall("floor", (0, 0, 0), (0, 1, 0))
    with pytest.raises(ValueError, match="nowall"):
        s.move_wall_by("nowall", (0, 1, 0))
    with pytest.raises(ValueError, match="nogroup"):
        s.apply_force_to_wall("nogroup", (0, 1, 0))
    with pytest.raises(ValueError, match="nowall"):
        WallLoader(s, "nowall", (0, 1, 0))
    with pytest.raises(ValueError, match="nogroup"):
        ServoWallLoader(s, "nogroup", (0, 1, 0))


@pytest.mark.parametrize("kw,name", [({"start_time": -1}, "startTime"),
                                     ({"start_time": 1.5}, "startTime"),
                                     ({"ramp_time": 0}, "rampTime"),
                                     ({"ramp_time": -2}, "rampTime")])
def test_loader_steps(small_sim, kw, name):
    s = small_sim()
    s.add_wall("floor", (0, 0, 0), (0, 1, 0))
    s.add_interaction(NRotElasticWallPrms("fw", "floor", 1.0))
    with pytest.raises(ValueError, match=name):
        WallLoader(s, "floor", (0, 1, 0), **kw)
    with pytest.raises(ValueError, match=name):
        ServoWallLoader(s, "fw", (0, 1, 0), **kw)


@pytest.mark.parametrize("prms", [
    RotDampingPrms("rd", viscosity=1.0),
    RotElasticPrms("re", normalK=1.0),
    FrictionPrms("fr", 1.0, 0.25, 0.5, 0.6),
    RotFrictionPrms("rf", 1.0, 0.5, 0.6, 1.0),
], ids=["RotDamping", "RotElastic", "Friction", "RotFriction"])
def test_rotational_laws_need_rotsphere(small_sim, prms):
    s = small_sim()
    with pytest.raises(ValueError, match="RotSphere"):
        s.add_interaction(prms)
    with pytest.raises(ValueError, match=type(prms).__name__):
        s.add_interaction(prms)
    small_sim("RotSphere").add_interaction(prms)  # fine there


@pytest.mark.parametrize("lo,hi,axis", [((0, -1, -1), (-1, 1, 1), "x"),
                                        ((-1, -1, -1), (1, 1, -1), "z"),
                                        ((-1, -1, -1), (1, math.inf, 1), "y")])
def test_domain_bounds(lo, hi, axis):
    with pytest.raises(ValueError, match=rf"(in|domain) {axis}\b"):
        Domain(lo, hi)


def test_periodic_length_too_short():
    s = Simulation(Domain((-1, -5, -5), (1, 5, 5), periodic_x=True), 1.0, 0.5, 0.001)
    s.add_particles(pos=[[0, 0, 0]], rad=0.5)
    with pytest.raises(ValueError, match="periodic x length"):
        s.step_once()
