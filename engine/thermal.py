"""The thermal particle of ESyS-Particle 2.3.5 (esys.lsm.RotThermalSphere, its CRotThermParticle):
its integrator and its heat step.

State (engine/particles.py, struct of arrays, in checkpoints and carried by migration):
  temperature      T, the current temperature (ESyS getTemperature; setTemperature(t) sets T and
                   T_ini)
  temperature_ini  T_ini, the equilibrium temperature (ESyS get/setEquilibTemperature)
  heat_capacity    Cp (ESyS get/setCp; ESyS's docstring calls it "thermal conductivity")
  expansion        (n, 3) the expansion coefficients a0, a1, a2 (ESyS get/setExpansionCoeff0..2)
  rad_ini          r_ini, the equilibrium radius (ESyS get/setEquilibRadius; the radius at
                   creation)
  heat_frict, heat_trans   the heat accumulated in a heat step (zeroed at its start)
  angvel_t         the angular velocity "at time t" of the integrator below (the friction laws
                   use it; ESyS's getAngularVelocity returns ``angvel``, its "ang_velocity"
                   particle field ``angvel_t``)
A temperature field saver needs only ``sim.particles.temperature`` (one float per slot, id
order on one process; ``sim.gather_particles(("id", "temperature"))`` on several ranks).

Integrator (CRotParticleVi::integrate, then rescale), per particle, dt the time step:
    in 2D first F_z = 0, M_x = M_y = 0
    w_t   = w + (dt/2) M / I                 (angvel_t)
    dq    = 1/2 (0, w_t) q
    w     = w + dt M / I
    q'    = q + (dt/2) dq;   q = q + dt * 1/2 (0, w) q';   q = q / |q|
    v     = v + F / m dt;    x = x + v dt
I = 0.5 m r^2 whatever the dimension (CRotParticleVi). Measured on ESyS 2.3.5: the particle
ignores setParticleNonDynamic (it moves on; tests/data/esys/n_thermal_elastic), as its source
says; dembatch does the same. A non-rotational particle (rotates False) has 1/I = 0, as ESyS's
setNonRot makes it: w stays, q still turns with it.

Heat step. ESyS 2.3.5's source schedules one after the integration of every step
(TSubLattice::oneStepTherm: zero the heat, frictional heating, heat transfer, T integration,
thermal expansion), but only when the sub-lattice's particle type is "RotTherm", and the
sub-lattice's type is never set: measured on Debian's binary, temperatures never change (no
conduction, no frictional heating, no expansion; tests/data/esys/n_thermal_*). dembatch follows
the binary by default (``Simulation.heat_step = False``); ``heat_step = True`` (a dembatch
extension; from an ESyS script ``sim.simulation.heat_step = True``; kept in checkpoints) runs
the source's step:
    heat_frict, heat_trans = 0
    every pair of a thermal pair law (also those not in contact), h = diffusivity_ij:
        heat_trans_1 += 1.5 h (T2 - T1) / |x1 - x2|^2,  heat_trans_2 -= the same
    every slipping contact of RotThermalFriction: Q = F_s . ds (the last shear force and
        shear increment), particle 1 gets Q r1^3 / (r1^3 + r2^3), particle 2 the rest
        (r^2 instead of r^3 in 2D)
    every RotThermalBond bond: as the pair transfer, with the bond's diffusivity
    T = T + heat_frict / (m Cp) + dt heat_trans      (Cp must be > 0: one-line error otherwise)
    r = r_ini (1 + a1 (T - T_ini))          (linear expansion; a0 and a2 are not used)
with the positions after the integration and the temperatures before the update. Units as the
inputs: heat_trans is a temperature rate, so h is a length^2 per time and a law's diffusivity
per length and time; heat_frict an energy, so Cp an energy per mass and degree; a1 per degree.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from engine.laws.pairwise import separation
from engine.pairs import PairGroup


@njit(cache=True, error_model="numpy")
def integrate_vi(pos, vel, force, inv_mass, quat, angvel, angvel_t, torque, inv_inertia,
                 rotates, dt, two_d):
    """CRotParticleVi::integrate and rescale for every particle (module docstring)."""
    h = 0.5 * dt
    for p in range(pos.shape[0]):
        if two_d:
            force[p, 2] = 0.0
            torque[p, 0] = 0.0
            torque[p, 1] = 0.0
        ii = inv_inertia[p] if rotates[p] else 0.0
        tx = angvel[p, 0] + h * torque[p, 0] * ii
        ty = angvel[p, 1] + h * torque[p, 1] * ii
        tz = angvel[p, 2] + h * torque[p, 2] * ii
        angvel_t[p, 0] = tx
        angvel_t[p, 1] = ty
        angvel_t[p, 2] = tz
        q0 = quat[p, 0]
        q1 = quat[p, 1]
        q2 = quat[p, 2]
        q3 = quat[p, 3]
        # dq = 0.5 (0, w_t) q
        d0 = 0.5 * (-(tx * q1 + ty * q2 + tz * q3))
        d1 = 0.5 * (q0 * tx + (ty * q3 - tz * q2))
        d2 = 0.5 * (q0 * ty + (tz * q1 - tx * q3))
        d3 = 0.5 * (q0 * tz + (tx * q2 - ty * q1))
        wx = angvel[p, 0] + dt * torque[p, 0] * ii
        wy = angvel[p, 1] + dt * torque[p, 1] * ii
        wz = angvel[p, 2] + dt * torque[p, 2] * ii
        angvel[p, 0] = wx
        angvel[p, 1] = wy
        angvel[p, 2] = wz
        a0 = q0 + h * d0
        a1 = q1 + h * d1
        a2 = q2 + h * d2
        a3 = q3 + h * d3
        e0 = 0.5 * (-(wx * a1 + wy * a2 + wz * a3))
        e1 = 0.5 * (a0 * wx + (wy * a3 - wz * a2))
        e2 = 0.5 * (a0 * wy + (wz * a1 - wx * a3))
        e3 = 0.5 * (a0 * wz + (wx * a2 - wy * a1))
        n0 = q0 + dt * e0
        n1 = q1 + dt * e1
        n2 = q2 + dt * e2
        n3 = q3 + dt * e3
        norm = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3)
        if norm != 0.0:
            inv = 1.0 / norm
            n0 *= inv
            n1 *= inv
            n2 *= inv
            n3 *= inv
        quat[p, 0] = n0
        quat[p, 1] = n1
        quat[p, 2] = n2
        quat[p, 3] = n3
        im = inv_mass[p]
        for a in range(3):
            vel[p, a] += force[p, a] * im * dt
            pos[p, a] += vel[p, a] * dt


@njit(cache=True, error_model="numpy")
def zero_heat(heat_frict, heat_trans):
    for p in range(heat_frict.shape[0]):
        heat_frict[p] = 0.0
        heat_trans[p] = 0.0


@njit(cache=True, error_model="numpy")
def pair_heat_transfer(pos, temperature, pi, pj, diffusivity, periodic_x, lx, heat_trans):
    """heat_trans_i += 1.5 h (T_j - T_i) / |x_i - x_j|^2 (and the opposite on j) for every
    pair q = (pi[q], pj[q]) with h = diffusivity[q]."""
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        heat = 1.5 * diffusivity[q] * (temperature[j] - temperature[i]) / d2
        heat_trans[i] += heat
        heat_trans[j] -= heat


@njit(cache=True, error_model="numpy")
def integrate_heat(temperature, temperature_ini, heat_frict, heat_trans, mass, heat_capacity,
                   rad, rad_ini, expansion1, dt):
    """T += Q_frict / (m Cp) + dt Q_trans, then r = r_ini (1 + a1 (T - T_ini))."""
    for p in range(temperature.shape[0]):
        t = temperature[p] + heat_frict[p] / (mass[p] * heat_capacity[p]) + dt * heat_trans[p]
        temperature[p] = t
        rad[p] = rad_ini[p] * (1.0 + expansion1[p] * (t - temperature_ini[p]))


def heat_step(sim) -> None:
    """The source's heat step (module docstring) on the particles this process owns; every
    thermal group contributes through its ``heat(sim)``."""
    p, n = sim.particles, sim.n_owned
    bad = ~(p.heat_capacity[:n] > 0)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"heat step: particle {int(p.id[k])} has heat capacity Cp = "
                         f"{float(p.heat_capacity[k])!r}; the step divides by m Cp, so Cp must be "
                         f"> 0 "
                         f"(RotThermalSphere.setCp)")
    zero_heat(p.heat_frict, p.heat_trans)
    for g in sim.pair_groups + sim.bond_groups:
        fn = getattr(g, "heat", None)
        if fn is not None:
            fn(sim)
    integrate_heat(p.temperature[:n], p.temperature_ini[:n], p.heat_frict[:n], p.heat_trans[:n],
                   p.mass[:n], p.heat_capacity[:n], p.rad[:n], p.rad_ini[:n],
                   np.ascontiguousarray(p.expansion[:n, 1]), sim.dt)


def check_thermal_particles(sim, who: str) -> None:
    """A thermal law needs particleType='RotThermalSphere' (one-line error)."""
    if sim.particle_type != "RotThermalSphere":
        raise ValueError(f"{who} needs particleType='RotThermalSphere', this simulation has "
                         f"{sim.particle_type!r}")


@njit(cache=True, error_model="numpy")
def pair_scale(r1, r2, two_d):
    """ESyS's thermal stiffness and diffusivity factors of a pair (ran_ratio, ran_ratioH):
    3D 2 rmin^2 / (r1 + r2) and 2 rmin^2 (r1 + r2); 2D 2 rmin / (r1 + r2) and
    2 rmin (r1 + r2)."""
    rmin = r1 if r1 <= r2 else r2
    if two_d:
        return 2.0 * rmin / (r1 + r2), 2.0 * rmin * (r1 + r2)
    return 2.0 * rmin * rmin / (r1 + r2), 2.0 * rmin * rmin * (r1 + r2)


@njit(cache=True, error_model="numpy")
def separated_rows(pos, rad, pi, pj, periodic_x, lx):
    """Mask of the pairs with |x_i - x_j| > r_i + r_j (not persistent in ESyS's sense)."""
    out = np.zeros(pi.shape[0], np.bool_)
    for q in range(pi.shape[0]):
        i = pi[q]
        j = pj[q]
        dx, dy, dz, d2 = separation(pos, i, j, periodic_x, lx)
        rs = rad[i] + rad[j]
        out[q] = d2 > rs * rs
    return out


class ThermalPairGroup(PairGroup):
    """The group of a thermal pair law (RotThermalElastic, RotThermalFriction): a PairGroup
    whose history rows also hold the pair's constants, fixed when ESyS makes the interaction
    (the last column, ``made``, is 1 once they are set; the law's kernel sets them from the
    radii then). ESyS remakes interactions at every neighbour rebuild: all of them for
    RotThermalElastic (its storage keeps none), those not in contact (d > r1 + r2) for
    RotThermalFriction; a remade row starts from zero. ``law_dt`` is the time step the law
    uses: ESyS's thermal friction takes it from LsmMpi.setTimeStepSize calls made after the
    group exists, and is 0 without one (measured: tests/data/esys/n_thermal_friction_dt0)."""

    #: "all" (remake every row at a rebuild) or "separated" (only rows not in contact)
    remake = "all"

    def __init__(self, prms, sim):
        check_thermal_particles(sim, type(prms).__name__)
        super().__init__(prms, sim)
        self.law_dt = 0.0

    def on_rebuild(self, sim, old_keys) -> None:
        super().on_rebuild(sim, old_keys)
        if not self.keys.shape[0]:
            return
        if self.remake == "all":
            self.history[:] = 0.0
        else:
            c = sim.ctx
            gone = separated_rows(sim.particles.pos, sim.particles.rad, self.pi, self.pj,
                                  c.periodic_x, c.lx)
            self.history[gone] = 0.0

    def on_dt_changed(self, dt: float) -> None:
        self.law_dt = float(dt)

    def apply(self, sim) -> None:
        self.prms.apply(sim.particles, self.pi, self.pj, self.history, sim.ctx, self.law_dt)

    def heat(self, sim) -> None:
        """This group's part of the heat step (module docstring)."""
        self.prms.heat(sim, self)
