"""Physics checks of the DEM engine against closed forms and conservation laws.

Every model here is tiny (1-5 particles) so the whole file runs in a few seconds once numba's
cache is warm.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine import (
    FrictionPrms,
    GravityPrms,
    LinDampingPrms,
    NRotBondedWallPrms,
    NRotElasticPrms,
    NRotElasticWallPrms,
    NRotFrictionPrms,
    RotDampingPrms,
    WallLoader,
)

ESYS_WALL_PI = 3.141592654  # ESyS's literal pi for the elastic wall stiffness


def slot(sim, pid):
    return int(np.flatnonzero(sim.particles.id == pid)[0])


def momentum(sim):
    p = sim.particles
    return (p.mass[:, None] * p.vel).sum(axis=0)


def kinetic(sim):
    p = sim.particles
    return 0.5 * float((p.mass * (p.vel ** 2).sum(axis=1)).sum())


def overlap(sim, a=0, b=1):
    p = sim.particles
    d = np.linalg.norm(p.pos[a] - p.pos[b])
    return p.rad[a] + p.rad[b] - d


# --------------------------------------------------------------------------- (1) momentum
def test_momentum_conserved_nrot_elastic_head_on(head_on):
    sim = head_on(dt=1e-3)
    p0 = momentum(sim).copy()
    touched = 0
    for _ in range(400):
        sim.step_once()
        touched += overlap(sim) > 0
        np.testing.assert_allclose(momentum(sim), p0, rtol=0, atol=1e-12 * np.abs(p0).max())
    assert touched > 50  # the collision really happened
    # they separated again and now fly apart
    p = sim.particles
    assert p.vel[0, 0] < 0 < p.vel[1, 0]


def test_momentum_conserved_nrot_friction_oblique(make_sim):
    sim = make_sim(dt=1e-3)
    # offset in y: an oblique impact, the shear spring acts
    sim.add_particles(pos=[[-1.2, 0.6, 0.0], [1.2, -0.6, 0.1]], rad=[1.0, 1.2], mass=[1.0, 3.0],
                      vel=[[2.0, 0.0, 0.3], [-1.0, 0.2, 0.0]])
    sim.add_interaction(NRotFrictionPrms("f", normalK=2000.0, dynamicMu=0.6, shearK=1500.0))
    p0 = momentum(sim).copy()
    scale = np.abs(p0).max()
    max_shear = 0.0
    for _ in range(600):
        before = sim.particles.pos.copy()
        sim.step_once()
        np.testing.assert_allclose(momentum(sim), p0, rtol=0, atol=1e-12 * scale)
        f = sim.particles.force
        # action = reaction, exactly
        np.testing.assert_array_equal(f[0], -f[1])
        n = before[0] - before[1]
        n /= np.linalg.norm(n)
        max_shear = max(max_shear, np.linalg.norm(f[0] - (f[0] @ n) * n))
    assert max_shear > 1.0  # tangential forces were exercised


# --------------------------------------------------------------------------- (2) energy
def test_energy_conserved_through_elastic_collision(head_on):
    sim = head_on(dt=1e-5, k=1000.0)
    k_eff = 1000.0 * (1.0 + 1.5) / 4.0
    e0 = kinetic(sim)
    worst = 0.0
    in_contact = 0
    for _ in range(30000):
        sim.step_once()
        ov = max(overlap(sim), 0.0)
        in_contact += ov > 0
        e = kinetic(sim) + 0.5 * k_eff * ov * ov
        worst = max(worst, abs(e - e0) / e0)
        if in_contact and ov == 0.0 and sim.particles.vel[0, 0] < 0:
            break
    assert in_contact > 1000
    assert worst < 2e-3, worst
    # after the collision all the energy is kinetic again
    assert abs(kinetic(sim) - e0) / e0 < 1e-3
    # velocities of a perfectly elastic 1D collision: m1=1, m2=2, u1=1, u2=-1
    v = sim.particles.vel[:, 0]
    np.testing.assert_allclose(v, [-5.0 / 3.0, 1.0 / 3.0], rtol=2e-3)


# --------------------------------------------------------------------------- (3) duration
@pytest.mark.parametrize("two_d,scaling", [(False, True), (False, False), (True, True)])
def test_collision_duration_matches_linear_spring(head_on, two_d, scaling):
    dt = 1e-4
    k = 1000.0
    r = (1.0, 1.5)
    m = (1.0, 2.0)
    sim = head_on(dt=dt, k=k, scaling=scaling, two_d=two_d, r=r, m=m)
    rs = r[0] + r[1]
    if not scaling:
        k_eff = k
    elif two_d:
        k_eff = k / rs
    else:
        k_eff = k * rs / 4.0
    m_eff = m[0] * m[1] / (m[0] + m[1])
    t_c = math.pi * math.sqrt(m_eff / k_eff)
    steps_in_contact = 0
    for _ in range(int(5 * t_c / dt) + 3000):
        sim.step_once()
        if overlap(sim) > 0:
            steps_in_contact += 1
        elif steps_in_contact:
            break
    measured = steps_in_contact * dt
    assert measured == pytest.approx(t_c, rel=0.01), (measured, t_c)


# --------------------------------------------------------------------------- (4) friction
def nrot_friction_replica(pos_a, pos_b, vel_a, vel_b, r, kn, ks, mu, s, dt, shear):
    """ESyS NRotFriction for the pair (i=A, j=B), returns (force on B, new shear spring)."""
    D = pos_a - pos_b
    d = np.sqrt(D @ D)
    if d >= 2 * r:
        return np.zeros(3), np.zeros(3)
    n = D / d
    fn = kn * s * (2 * r - d)
    ds = (vel_b - vel_a) * dt
    ds = ds - (ds @ n) * n
    fs = shear + ks * s * ds
    mag = np.linalg.norm(fs)
    if mag > mu * abs(fn):
        fs = fs * (mu * abs(fn) / mag)
    return -(fn * n + fs), fs


@pytest.mark.parametrize("scaling", [False, True])
def test_friction_stick_then_slip(make_sim, scaling):
    """B is pressed onto A (overlap 0.1) and dragged tangentially at constant speed; both are so
    heavy that their velocities do not change. The shear force must grow by ks_eff |v| dt per step
    (stick), then stay at mu |Fn| (slip)."""
    dt = 1e-3
    kn, ks, mu = 1000.0, 800.0, 0.4
    r = 1.5
    v = 1.0
    big = 1e14
    sim = make_sim(dt=dt)
    sim.add_particles(pos=[[0, 0, 0], [0, 2 * r - 0.1, 0]], rad=[r, r], mass=[big, big],
                      vel=[[0, 0, 0], [v, 0, 0]], ids=[5, 9])
    sim.add_interaction(NRotFrictionPrms("f", normalK=kn, dynamicMu=mu, shearK=ks,
                                         scaling=scaling))
    s = (r + r) / 2.0 if scaling else 1.0
    a, b = slot(sim, 5), slot(sim, 9)
    shear = np.zeros(3)
    shear_mags, fn_mags = [], []
    for _ in range(120):
        p = sim.particles
        pos, vel = p.pos.copy(), p.vel.copy()
        sim.step_once()
        f = sim.particles.force[b]
        expect, shear = nrot_friction_replica(pos[a], pos[b], vel[a], vel[b], r, kn, ks, mu, s,
                                              dt, shear)
        np.testing.assert_allclose(f, expect, rtol=1e-10, atol=1e-10)
        n = (pos[b] - pos[a]) / np.linalg.norm(pos[b] - pos[a])
        fn = kn * s * (2 * r - np.linalg.norm(pos[b] - pos[a]))
        fs = f - fn * n  # shear part of the force on B
        assert fs[0] < 0.0  # it opposes B's motion relative to A (+x)
        shear_mags.append(np.linalg.norm(fs))
        fn_mags.append(fn)
    shear_mags = np.array(shear_mags)
    limit = mu * np.array(fn_mags)
    stick = shear_mags < limit * (1 - 1e-9)
    n_stick = int(np.argmin(stick))  # first slipping step
    assert n_stick > 10 and not stick[n_stick:].any(), "a stick phase, then slip for good"
    # stick: linear growth by ks_eff v dt per step (to 1e-3: the tangent turns a little)
    inc = ks * s * v * dt
    np.testing.assert_allclose(shear_mags[:n_stick], inc * np.arange(1, n_stick + 1), rtol=1e-3)
    # slip: capped at mu |Fn|
    np.testing.assert_allclose(shear_mags[n_stick:], limit[n_stick:], rtol=1e-9)
    # the first slipping step is where linear growth crosses the cap
    assert inc * n_stick < limit[n_stick - 1] * (1 + 1e-3)
    assert inc * (n_stick + 1) > limit[n_stick] * (1 - 1e-3)


def test_friction_shear_resets_when_contact_breaks(make_sim):
    dt = 1e-3
    kn = ks = 1000.0
    big = 1e14
    sim = make_sim(dt=dt)
    sim.add_particles(pos=[[0, 0, 0], [0, 1.99, 0]], rad=[1.0, 1.0], mass=[big, big],
                      vel=[[0, 0, 0], [0.5, 0.5, 0]])
    sim.add_interaction(NRotFrictionPrms("f", normalK=kn, dynamicMu=10.0, shearK=ks))
    sim.run(5)
    hist = sim.pair_groups[0].history[:, :3]      # the shear spring (the rest: for savers)
    assert np.linalg.norm(hist) == pytest.approx(5 * ks * 0.5 * dt, rel=1e-2)
    sim.run(30)  # separated now (B moved 0.0175 up), but still in the Verlet list
    assert overlap(sim) < 0 and sim.neighbours.n_pairs == 1
    np.testing.assert_array_equal(sim.particles.force, 0.0)
    np.testing.assert_array_equal(sim.pair_groups[0].history[:, :3], 0.0)
    # coming back into contact starts a fresh spring: one increment only
    sim.particles.vel[1] = [0.5, -0.5, 0.0]
    for _ in range(60):
        sim.step_once()
        if np.any(sim.particles.force[1] != 0):
            break
    shear = np.linalg.norm(sim.pair_groups[0].history[:, :3])
    assert 0 < shear == pytest.approx(ks * 0.5 * dt, rel=2e-2)


# --------------------------------------------------------------------------- (5) rotation
def test_rot_friction_spins_and_conserves_momenta(make_sim):
    sim = make_sim(dt=2e-4, particle_type="RotSphere")
    r = 1.0
    # B slides over A: large tangential (x) relative velocity, small approach speed
    sim.add_particles(pos=[[0, 0, 0], [-0.3, 2.02, 0.05]], rad=[r, r], mass=[1.0, 1.0],
                      vel=[[0, 0, 0], [2.0, -0.3, 0.0]])
    sim.add_interaction(FrictionPrms("fr", youngsModulus=5000.0, poissonsRatio=0.25,
                                     dynamicMu=0.4, staticMu=0.6))
    p = sim.particles

    def ang_mom():
        orbital = np.cross(p.pos, p.mass[:, None] * p.vel).sum(axis=0)
        spin = (p.inertia[:, None] * p.angvel).sum(axis=0)
        return orbital + spin

    P0 = momentum(sim).copy()
    L0 = ang_mom().copy()
    contact_steps = 0
    for _ in range(3000):
        before = p.pos.copy()
        sim.step_once()
        np.testing.assert_allclose(momentum(sim), P0, rtol=0, atol=1e-12 * np.abs(P0).max())
        np.testing.assert_allclose(ang_mom(), L0, rtol=0, atol=1e-11 * np.abs(L0).max())
        t = p.torque
        if np.any(t != 0):
            contact_steps += 1
            # equal radii: the contact point is midway, the shear force acts with opposite
            # signs at the same point, so both spheres get the SAME torque (n x F_s r)
            np.testing.assert_allclose(t[0], t[1], rtol=1e-12, atol=1e-14)
            # torque is perpendicular to the centre line
            n = before[0] - before[1]
            assert abs(t[0] @ n) <= 1e-9 * np.linalg.norm(t[0]) * np.linalg.norm(n) + 1e-15
    assert contact_steps > 20
    # both spheres spin about -z (B slides in +x over A; A's top is dragged +x)
    assert p.angvel[0, 2] < 0 and p.angvel[1, 2] < 0
    assert np.abs(p.angvel[:, 2]).min() > 1e-3


def test_rot_damping_decays_spin_only(make_sim):
    sim = make_sim(dt=1e-3, particle_type="RotSphere")
    sim.add_particles(pos=[[0, 0, 0]], rad=[1.0], angvel=[[0, 0, 5.0]], vel=[[1.0, 0, 0]])
    sim.add_interaction(RotDampingPrms("rd", viscosity=2.0))
    sim.run(200)
    w = sim.particles.angvel[0, 2]
    assert 0 < w < 5.0 * math.exp(-2.0 * 0.2) * 1.01
    assert sim.particles.vel[0, 0] == 1.0  # no linear damping


# --------------------------------------------------------------------------- (6) gravity
def test_gravity_free_fall_is_symplectic_euler(make_sim):
    dt = 1e-3
    g = (0.3, -9.81, 0.0)
    sim = make_sim(dt=dt)
    x0 = np.array([0.5, 3.0, -1.0])
    v0 = np.array([0.2, 1.0, 0.0])
    m = 2.5
    sim.add_particles(pos=[x0], rad=[1.0], mass=[m], vel=[v0])
    sim.add_interaction(GravityPrms("g", g))
    n = 700
    # the same float operations in plain Python (ESyS's order: v += ((F (1/m)) dt)
    x = [float(c) for c in x0]
    v = [float(c) for c in v0]
    im = 1.0 / m
    for _ in range(1, n + 1):
        sim.step_once()
        for a in range(3):
            v[a] += (m * g[a]) * im * dt
            x[a] += v[a] * dt
        np.testing.assert_array_equal(sim.particles.pos[0], x)
        np.testing.assert_array_equal(sim.particles.vel[0], v)
    # closed form of symplectic Euler: x_n = x0 + n dt v0 + g dt^2 n (n + 1) / 2
    ga = np.array(g)
    closed_x = x0 + n * dt * v0 + ga * dt * dt * n * (n + 1) / 2.0
    closed_v = v0 + n * dt * ga
    np.testing.assert_allclose(sim.particles.pos[0], closed_x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sim.particles.vel[0], closed_v, rtol=1e-12, atol=1e-12)
    assert sim.time == pytest.approx(n * dt)


# --------------------------------------------------------------------------- (7) damping
def esys_lin_damping_step(v, f, m, visc, dt, max_iter, tol=1e-3):
    """Damping force of ESyS CDamping for one particle, written out in plain Python."""
    im = 1.0 / m
    mm = 1.0 / im
    vr = [0.0, 0.0, 0.0]
    n = 0
    err = 1.0
    while err * err > tol ** 4 and n < max_iter:
        n += 1
        new = [v[a] + im * dt * (f[a] - visc * mm * vr[a]) for a in range(3)]
        err = sum((new[a] - vr[a]) ** 2 for a in range(3))
        vr = new
    if n < max_iter:
        return [f[a] - visc * mm * vr[a] for a in range(3)]
    return list(f)


@pytest.mark.parametrize("visc,max_iter", [(0.5, 100), (8.0, 100), (8.0, 3)])
def test_lin_damping_matches_esys_iteration(make_sim, visc, max_iter):
    dt = 0.01
    m = 2.0
    sim = make_sim(dt=dt)
    v0 = [3.0, -2.0, 1.0]
    sim.add_particles(pos=[[0, 0, 0]], rad=[1.0], mass=[m], vel=[v0])
    sim.add_interaction(LinDampingPrms("d", viscosity=visc, maxIterations=max_iter))
    v = list(v0)
    x = [0.0, 0.0, 0.0]
    im = (1.0 / m) * dt
    speeds = []
    for _ in range(25):
        sim.step_once()
        f = esys_lin_damping_step(v, [0.0, 0.0, 0.0], m, visc, dt, max_iter)
        for a in range(3):
            v[a] += f[a] * im
            x[a] += v[a] * dt
        np.testing.assert_allclose(sim.particles.force[0], f, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(sim.particles.vel[0], v, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(sim.particles.pos[0], x, rtol=1e-14, atol=1e-14)
        speeds.append(np.linalg.norm(sim.particles.vel[0]))
    speeds = np.array(speeds)
    if max_iter == 100:
        assert np.all(np.diff(speeds) < 0)  # the free particle slows down
        # implicit damping: roughly v_{n+1} = v_n / (1 + visc dt)
        assert speeds[-1] == pytest.approx(np.linalg.norm(v0) / (1 + visc * dt) ** 25, rel=0.02)
    else:
        # iteration cap reached (contraction visc*dt = 0.08 does not converge to 1e-3 in 3
        # iterations): ESyS then applies no damping at all
        np.testing.assert_array_equal(sim.particles.vel[0], v0)


# --------------------------------------------------------------------------- (8) elastic wall
def test_ball_bounces_on_elastic_wall(make_sim):
    dt = 1e-4
    k = 1e4
    sim = make_sim(dt=dt)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_particles(pos=[[0.3, 1.05, -0.2]], rad=[1.0], mass=[1.0], vel=[[0.0, -1.0, 0.0]])
    sim.add_interaction(NRotElasticWallPrms("w", "floor", k))
    wall = sim.walls["floor"]
    contact = 0
    for _ in range(3000):
        y_before = sim.particles.pos[0, 1]
        sim.step_once()
        f = wall.force
        if y_before < 1.0:
            contact += 1
            assert f[1] > 0 and f[0] == 0 and f[2] == 0
            # k_eff = pi r k (ESyS literal pi) times the overlap
            assert f[1] == pytest.approx(ESYS_WALL_PI * 1.0 * k * (1.0 - y_before), rel=1e-12)
            np.testing.assert_array_equal(sim.particles.force[0], f)
        else:
            np.testing.assert_array_equal(f, 0.0)
        if contact and y_before >= 1.0:
            break
    assert contact > 10
    # elastic: it rebounds with (nearly) the impact speed
    assert sim.particles.vel[0, 1] == pytest.approx(1.0, rel=1e-2)
    # contact time of a linear spring: pi sqrt(m / (pi r k))
    t_c = math.pi * math.sqrt(1.0 / (ESYS_WALL_PI * k))
    assert contact * dt == pytest.approx(t_c, rel=0.02)


def test_ball_dropped_with_gravity_rebounds(make_sim):
    dt = 1e-4
    sim = make_sim(dt=dt)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_particles(pos=[[0.0, 1.4, 0.0]], rad=[1.0], mass=[1.0])
    sim.add_interaction(GravityPrms("g", (0, -9.81, 0)))
    sim.add_interaction(NRotElasticWallPrms("w", "floor", 1e4))
    max_wall_force = 0.0
    vy_min = 0.0
    rebounded = False
    for _ in range(6000):
        sim.step_once()
        max_wall_force = max(max_wall_force, sim.walls["floor"].force[1])
        vy = sim.particles.vel[0, 1]
        vy_min = min(vy_min, vy)
        if max_wall_force > 0 and vy > 0 and sim.walls["floor"].force[1] == 0:
            rebounded = True
            break
    assert rebounded
    assert max_wall_force > 9.81  # the impact force exceeds the weight
    # energy conserved: rebound speed ~ impact speed sqrt(2 g h), h = 0.4
    assert vy_min == pytest.approx(-math.sqrt(2 * 9.81 * 0.4), rel=1e-2)
    assert sim.particles.vel[0, 1] == pytest.approx(-vy_min, rel=2e-2)


def test_elastic_wall_stiffness_2d_is_unscaled(make_sim):
    k = 500.0
    sim = make_sim(dt=1e-3, two_d=True)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_particles(pos=[[0.0, 0.9, 0.0]], rad=[1.5], mass=[1.0])
    sim.add_interaction(NRotElasticWallPrms("w", "floor", k))
    sim.step_once()
    assert sim.walls["floor"].force[1] == pytest.approx(k * (1.5 - 0.9), rel=1e-12)


def test_elastic_wall_one_sided_and_tilted(make_sim):
    """Tilted wall: the force is along the wall normal, k_eff (r - dist) n."""
    k = 1e3
    sim = make_sim(dt=1e-3)
    n = np.array([1.0, 2.0, -2.0]) / 3.0
    sim.add_wall("w", (1.0, 1.0, 1.0), (1.0, 2.0, -2.0))
    x = np.array([1.0, 1.0, 1.0]) + 0.7 * n + np.array([2.0, -1.0, 0.0])  # (2,-1,0) is in-plane
    far = np.array([1.0, 1.0, 1.0]) + 1.2 * n
    sim.add_particles(pos=[x, far], rad=[1.0, 1.0])
    sim.add_interaction(NRotElasticWallPrms("wg", "w", k))
    sim.step_once()
    f = sim.particles.force
    np.testing.assert_allclose(f[0], ESYS_WALL_PI * k * 0.3 * n, rtol=1e-9)
    np.testing.assert_array_equal(f[1], 0.0)  # dist 1.2 > r: no contact
    np.testing.assert_allclose(sim.walls["w"].force, f[0], rtol=1e-12)


# --------------------------------------------------------------------------- (9) bonded wall
def test_bonded_wall_spring_constant(make_sim):
    k = 2e3
    r = 0.8
    sim = make_sim(dt=1e-3)
    sim.add_wall("plate", (0, 0, 0), (0, 1, 0))
    sim.add_particles(pos=[[0, 1.0, 0]], rad=[r], mass=[1.0], tags=[3])
    sim.add_interaction(NRotBondedWallPrms("bw", "plate", k, 3))
    sim.move_wall_by("plate", (0.02, -0.01, 0.0))
    sim.step_once()
    # F = -k_b (u_p - u_w), k_b = pi r k (ESyS takes pi = 3.1415926536 for the bond)
    kb = 3.1415926536 * r * k
    np.testing.assert_allclose(sim.particles.force[0], [kb * 0.02, -kb * 0.01, 0.0], rtol=1e-12)
    np.testing.assert_allclose(sim.walls["plate"].force, sim.particles.force[0], rtol=1e-12)



def test_bonded_particle_follows_wall_loader(make_sim):
    dt = 1e-3
    sim = make_sim(dt=dt)
    sim.add_wall("plate", (0, 5.0, 0), (0, -1, 0))
    # tag 1 is bonded; tag 0 is far from the plate and should not feel it
    sim.add_particles(pos=[[0, 4.0, 0], [0, -5.0, 0]], rad=[1.0, 1.0], mass=[1.0, 1.0],
                      tags=[1, 0], ids=[1, 2])
    sim.add_interaction(NRotBondedWallPrms("bw", "plate", 1e4, 1))
    sim.add_interaction(LinDampingPrms("damp", viscosity=20.0))
    v_plate = np.array([1.0, 0.5, 0.0])
    loader = WallLoader(sim, "plate", v_plate, start_time=0, ramp_time=20)
    sim.pre_step.append(loader)
    sim.run(600)
    wall = sim.walls["plate"]
    u_w = wall.origin - wall.origin0
    bonded, free = slot(sim, 1), slot(sim, 2)
    u_p = sim.particles.pos[bonded] - sim.particles.pos0[bonded]
    # the wall moved as the loader says: ramp over 20 calls, then v dt per call
    f = np.array([min(nt / 20.0, 1.0) for nt in range(600)])
    np.testing.assert_allclose(u_w, v_plate * dt * f.sum(), rtol=1e-9)
    # the bonded particle follows (lag of a damped spring, a few 1e-3)
    assert np.linalg.norm(u_p - u_w) < 0.01 * np.linalg.norm(u_w)
    # stop the wall; the particle comes to rest at the wall's displacement
    sim.pre_step.remove(loader)
    sim.run(1500)
    u_p = sim.particles.pos[bonded] - sim.particles.pos0[bonded]
    np.testing.assert_allclose(u_p, u_w, atol=1e-4)
    np.testing.assert_array_equal(sim.particles.pos[free], [0, -5.0, 0])


# --------------------------------------------------------------------------- (10) servo
def test_servo_wall_force_reaches_target(make_sim):
    dt = 1e-3
    sim = make_sim(dt=dt)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top", (0, 2.02, 0), (0, -1, 0))
    xs = [-1.05, 1.05]
    pos = [[x, 1.0, z] for x in xs for z in xs]
    sim.add_particles(pos=pos, rad=1.0, mass=1.0)
    sim.add_interaction(NRotElasticPrms("pp", 1e4))
    sim.add_interaction(NRotElasticWallPrms("floor_w", "floor", 1e4))
    sim.add_interaction(NRotElasticWallPrms("top_w", "top", 1e4))
    sim.add_interaction(LinDampingPrms("damp", viscosity=300.0))
    target = np.array([0.0, -100.0, 0.0])
    for _ in range(400):
        sim.apply_force_to_wall("top_w", target)
        sim.step_once()
    top = sim.walls["top"].force
    floor = sim.walls["floor"].force
    np.testing.assert_allclose(top, target, rtol=0, atol=0.5)  # servo tolerance 1e-3 of |F|
    # the packing carries the load down to the floor: equilibrium
    np.testing.assert_allclose(floor, -target, rtol=0, atol=1.0)
    assert sim.walls["top"].origin[1] < 2.0  # the wall moved down into contact
    assert np.abs(sim.particles.vel).max() < 1e-3


def test_servo_wall_loader_ramps_to_target(make_sim):
    from engine import ServoWallLoader
    dt = 1e-3
    sim = make_sim(dt=dt)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_wall("top", (0, 2.0, 0), (0, -1, 0))
    sim.add_particles(pos=[[0, 1.0, 0]], rad=1.0, mass=1.0)
    sim.add_interaction(NRotElasticWallPrms("floor_w", "floor", 1e4))
    sim.add_interaction(NRotElasticWallPrms("top_w", "top", 1e4))
    sim.add_interaction(LinDampingPrms("damp", viscosity=300.0))
    target = np.array([0.0, -50.0, 0.0])
    servo = ServoWallLoader(sim, "top_w", target, start_time=0, ramp_time=100)
    sim.pre_step.append(servo)
    forces = []
    for _ in range(400):
        sim.step_once()
        forces.append(sim.walls["top"].force[1])
    forces = np.array(forces)
    # ramp: at call nt (from 0) the servo asks for nt/100 of the target, from call 1 on
    np.testing.assert_allclose(forces[10:100], -50.0 * np.arange(10, 100) / 100.0, rtol=2e-3)
    np.testing.assert_allclose(forces[100:], -50.0, rtol=2e-3)
    np.testing.assert_allclose(sim.walls["floor"].force, -target, atol=0.1)


# --------------------------------------------------------------------------- (11) 2D
def test_two_d_stays_in_plane(make_sim):
    from engine.geometry import random_box_pack
    pos, rad = random_box_pack((-4, -4, 0), (4, 4, 0), 0.3, 0.6, max_insert_fails=200, seed=3)
    assert np.all(pos[:, 2] == 0)
    sim = make_sim(dt=1e-3, two_d=True, lo=(-6, -6, 0), hi=(6, 6, 0))
    rng = np.random.default_rng(0)
    vel = np.zeros_like(pos)
    vel[:, :2] = rng.normal(size=(len(pos), 2))
    sim.add_particles(pos=pos, rad=rad, vel=vel)
    sim.add_interaction(NRotFrictionPrms("f", normalK=500.0, dynamicMu=0.5, shearK=400.0))
    sim.add_interaction(GravityPrms("g", (0.0, -2.0, 5.0)))  # a z component that must vanish
    touched = False
    for _ in range(300):
        sim.step_once()
        p = sim.particles
        assert np.all(p.pos[:, 2] == 0.0)
        assert np.all(p.vel[:, 2] == 0.0)
        assert np.all(p.force[:, 2] == 0.0)
        touched |= bool(np.any(np.abs(p.force[:, :2]) > 3 * p.mass[:, None].max()))
    assert touched


def test_two_d_rot_friction_torque_only_about_z(make_sim):
    sim = make_sim(dt=1e-3, two_d=True, particle_type="RotSphere")
    sim.add_particles(pos=[[0, 0, 0], [-0.5, 1.9, 0]], rad=[1.0, 1.0],
                      vel=[[0, 0, 0], [1.0, -0.1, 0]])
    sim.add_interaction(FrictionPrms("fr", 1000.0, 0.3, 0.5, 0.5))
    sim.run(100)
    p = sim.particles
    assert np.all(p.angvel[:, :2] == 0.0) and np.all(p.torque[:, :2] == 0.0)
    assert np.all(p.angvel[:, 2] != 0.0)


# --------------------------------------------------------------------------- (12) periodic x
def test_periodic_particle_wraps_round(make_sim):
    dt = 0.01
    sim = make_sim(dt=dt, periodic_x=True, lo=(-5, -5, -5), hi=(5, 5, 5), grid_spacing=1.0)
    sim.add_particles(pos=[[4.5, 0.0, 0.0]], rad=[0.5], vel=[[2.0, 0.0, 0.0]])
    sim.add_interaction(NRotElasticPrms("e", 1000.0))
    xs = []
    for _ in range(100):
        sim.step_once()
        xs.append(sim.particles.pos[0, 0])
    xs = np.array(xs)
    assert sim.particles.n == 1 and sim.n_removed == 0
    # unwrapped path: 4.5 + 0.02 k; it has wrapped once, ending near lo
    assert xs[-1] == pytest.approx(4.5 + 2.0 - 10.0, abs=1e-9)
    assert -5.0 <= xs[-1] < 5.0
    assert np.any(np.diff(xs) < -5)  # exactly one jump back by the period
    assert np.sum(np.diff(xs) < -5) == 1
    # between wraps a particle may overshoot hi by at most verletDist/2 (wrapping is done at
    # rebuilds)
    assert xs.max() < 5.0 + 0.25 + 2 * dt * 2.0


def test_periodic_pair_across_boundary_repels(make_sim):
    sim = make_sim(dt=1e-3, periodic_x=True, lo=(-5, -5, -5), hi=(5, 5, 5), grid_spacing=1.0)
    sim.add_particles(pos=[[4.6, 0.0, 0.0], [-4.6, 0.0, 0.0]], rad=[0.5, 0.5], ids=[0, 1])
    sim.add_interaction(NRotElasticPrms("e", 1000.0))
    sim.step_once()
    assert sim.neighbours.n_pairs == 1
    f = sim.particles.force
    k_eff = 1000.0 * 1.0 / 4.0
    # across the boundary, particle 1 (x=-4.6 == 5.4) is to the right of particle 0
    assert f[0, 0] == pytest.approx(-k_eff * 0.2, rel=1e-9)
    assert f[1, 0] == pytest.approx(k_eff * 0.2, rel=1e-9)
    np.testing.assert_array_equal(f[:, 1:], 0.0)
    sim.run(300)
    # they pushed apart through the boundary: 0 moved left, 1 moved right
    assert sim.particles.pos[slot(sim, 0), 0] < 4.6
    assert sim.particles.pos[slot(sim, 1), 0] > -4.6
    assert sim.n_removed == 0


def test_non_periodic_pair_far_apart_does_not_interact(make_sim):
    sim = make_sim(dt=1e-3, periodic_x=False, lo=(-5, -5, -5), hi=(5, 5, 5), grid_spacing=1.0)
    sim.add_particles(pos=[[4.6, 0.0, 0.0], [-4.6, 0.0, 0.0]], rad=[0.5, 0.5])
    sim.add_interaction(NRotElasticPrms("e", 1000.0))
    sim.step_once()
    assert sim.neighbours.n_pairs == 0
    np.testing.assert_array_equal(sim.particles.force, 0.0)


# --------------------------------------------------------------------------- (13) removal
@pytest.mark.parametrize("axis,sign", [(0, 1), (1, -1), (2, 1)])
def test_particle_leaving_domain_is_removed(make_sim, axis, sign):
    dt = 0.01
    gs = 1.0
    sim = make_sim(dt=dt, lo=(-5, -5, -5), hi=(5, 5, 5), grid_spacing=gs, verlet_dist=0.5)
    pos = np.zeros((3, 3))
    pos[0, axis] = 4.0 * sign
    pos[2, (axis + 1) % 3] = 3.0
    vel = np.zeros((3, 3))
    vel[0, axis] = 10.0 * sign
    sim.add_particles(pos=pos, rad=[0.4, 0.4, 0.4], vel=vel, ids=[7, 3, 4])
    sim.add_interaction(NRotElasticPrms("e", 1000.0))
    limit = 5.0 + gs  # the domain is already a whole number of cells
    last = None
    for _ in range(100):
        before = sim.particles.pos.copy()
        ids_before = sim.particles.id.copy()
        sim.step_once()
        if sim.particles.n == 2:
            last = before[int(np.flatnonzero(ids_before == 7)[0]), axis] * sign
            break
        assert sim.n_removed == 0
    assert last is not None, "the particle was never removed"
    # it was removed at the first rebuild after it passed domain + one gridSpacing
    assert last >= limit
    assert last <= limit + 0.25 + 0.1 + 1e-9
    assert sim.n_removed == 1
    assert sorted(sim.particles.id.tolist()) == [3, 4]
    # the rest keep running
    sim.run(10)
    assert sim.particles.n == 2


def test_particle_inside_padding_is_kept(make_sim):
    sim = make_sim(dt=0.01, lo=(-5, -5, -5), hi=(5, 5, 5), grid_spacing=1.0, verlet_dist=0.5)
    sim.add_particles(pos=[[4.0, 0, 0]], rad=[0.4], vel=[[1.0, 0, 0]])
    sim.run(190)  # x = 5.9: outside the domain but inside the padding cell
    assert sim.particles.pos[0, 0] == pytest.approx(5.9)
    assert sim.particles.n == 1 and sim.n_removed == 0
