"""LocalDamping and RotLocalDamping: force-proportional ("local", non-viscous) damping (ESyS
LocalDampingPrms(name, viscosity) and RotLocalDampingPrms(name, viscosity)).

LocalDamping, after every other force F of the step is known (gravity, walls, pairs, bonds and
the dampings that come before it), adds to each particle, component by component,
    F_d,k = -viscosity |F_k| sign(v_k)        (k = x, y, z; F_d,k = 0 where v_k == 0)
with v the particle's velocity at the start of the step: the damping opposes the motion with a
fraction `viscosity` of the force that drives it (Cundall's local damping). RotLocalDamping does
the same with the torque M and the angular velocity w:
    M_d,k = -viscosity |M_k| sign(w_k).
Units: viscosity is dimensionless (a fraction of the force, 0.7 and below being usual).

Order among the dampings: ESyS runs its damping groups in the ASCII order of a key that is
"Damping" for LinDamping, "RotDamping", "RotLocalDamping" and the group's name for LocalDamping.
Here LinDamping comes first, then RotDamping, LocalDamping and RotLocalDamping; this is ESyS's
order unless a LocalDamping group, used together with LinDamping, has a name that sorts before
"Damping" (an upper-case name from "A" to "Damping").
"""
from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from engine.laws.base import Context, check_finite, check_name
from engine.laws.registry import law


@njit(cache=True, error_model="numpy")
def local_damping_forces(vel, force, visc):
    """Adds -visc |F_k| sign(v_k) to each component k of force (or of torque, with the angular
    velocity as vel); nothing where v_k is 0."""
    for p in range(vel.shape[0]):
        for k in range(3):
            v = vel[p, k]
            f = abs(force[p, k])
            if v > 0.0:
                force[p, k] -= visc * f
            elif v < 0.0:
                force[p, k] += visc * f


def _validate(law: str, obj) -> None:
    check_name(law, obj.name)
    visc = check_finite(law, "viscosity", obj.viscosity)
    if visc < 0.0:
        raise ValueError(f"{law}: viscosity must be >= 0, got {obj.viscosity!r}")
    object.__setattr__(obj, "viscosity", visc)


@law("damping", order=2)
@dataclass(frozen=True)
class LocalDampingPrms:
    """LocalDampingPrms(name, viscosity); see the module docstring."""

    name: str
    viscosity: float

    def __post_init__(self):
        _validate("LocalDampingPrms", self)

    def apply(self, p, ctx: Context) -> None:
        local_damping_forces(p.vel, p.force, self.viscosity)


@law("damping", rotational_only=True, single=True, order=3)
@dataclass(frozen=True)
class RotLocalDampingPrms:
    """RotLocalDampingPrms(name, viscosity); see the module docstring. At most one group, as in
    ESyS (which keeps it under the fixed key "RotLocalDamping")."""

    name: str
    viscosity: float

    def __post_init__(self):
        _validate("RotLocalDampingPrms", self)

    def apply(self, p, ctx: Context) -> None:
        local_damping_forces(p.angvel, p.torque, self.viscosity)
