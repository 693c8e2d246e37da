"""Particle state as a struct of arrays.

One ``Particles`` object holds every particle of a simulation: NRotSphere particles use only the
translational fields; RotSphere particles also use orientation, angular velocity, torque and the
moment of inertia. All arrays are plain numpy arrays indexed by storage slot (not by id); ``id``
maps a slot to the user's particle id.
"""
from __future__ import annotations

import numpy as np

#: ESyS-Particle takes pi as this literal in setParticleDensity.
ESYS_PI = 3.141592654

PARTICLE_TYPES = ("NRotSphere", "RotSphere", "RotThermalSphere")

#: the thermal fields (engine/thermal.py) and the value a new particle has (None: its radius)
THERMAL_DEFAULTS = {"temperature": 0.0, "temperature_ini": 0.0, "heat_capacity": 0.0,
                    "rad_ini": None, "heat_frict": 0.0, "heat_trans": 0.0}


class Particles:
    """Struct-of-arrays particle store.

    Fields (n = number of particles):
      id, tag        int64 (n,)
      rad            float64 (n,)   radius
      mass, inv_mass float64 (n,)   mass (ESyS SimpleSphere default: r^3) and 1/mass
      inertia, inv_inertia float64 (n,)  moment of inertia (ESyS: 0.4 m r^2) and its inverse
      pos, vel, force          float64 (n,3)
      pos0           float64 (n,3)  initial position (ESyS "initial position")
      pos_rebuild    float64 (n,3)  position at the last neighbour rebuild (ESyS "old position")
      circ_shift     float64 (n,3)  accumulated periodic shift (ESyS "circular shift")
      quat           float64 (n,4)  unit quaternion (w, x, y, z)
      angvel, torque float64 (n,3)
      dynamic        bool (n,)     False: position and velocity frozen (ESyS setParticleNonDynamic
                                   / setParticleNonTranslational)
      rotates        bool (n,)     False: orientation and angular velocity frozen
    RotThermalSphere particles (engine/thermal.py) also use:
      temperature, temperature_ini, heat_capacity, rad_ini, heat_frict, heat_trans  float64 (n,)
      expansion      float64 (n,3)  expansion coefficients a0, a1, a2
      angvel_t       float64 (n,3)  angular velocity at the full step (the integrator's w_t)
    """

    int_fields = ("id", "tag")
    scalar_fields = ("rad", "mass", "inv_mass", "inertia", "inv_inertia", *THERMAL_DEFAULTS)
    vector_fields = ("pos", "vel", "force", "pos0", "pos_rebuild", "circ_shift", "angvel", "torque",
                     "expansion", "angvel_t")
    flag_fields = ("dynamic", "rotates")

    def __init__(self, n: int = 0):
        for f in self.int_fields:
            setattr(self, f, np.zeros(n, dtype=np.int64))
        for f in self.scalar_fields:
            setattr(self, f, np.zeros(n, dtype=np.float64))
        for f in self.vector_fields:
            setattr(self, f, np.zeros((n, 3), dtype=np.float64))
        for f in self.flag_fields:
            setattr(self, f, np.ones(n, dtype=np.bool_))
        self.quat = np.zeros((n, 4), dtype=np.float64)
        self.quat[:, 0] = 1.0

    @property
    def n(self) -> int:
        return self.id.shape[0]

    def all_fields(self) -> tuple[str, ...]:
        return (self.int_fields + self.scalar_fields + self.vector_fields + self.flag_fields
                + ("quat",))

    def append(self, ids, pos, rad, mass, tag=None, vel=None, angvel=None, quat=None,
               inertia=None, pos0=None, thermal=None) -> None:
        """Append particles; ``mass`` and ``inertia`` as given (inertia default 0.4 m r^2);
        ``pos0`` (the initial positions) defaults to ``pos``; ``thermal``: {field: values} of
        the thermal fields (THERMAL_DEFAULTS and "expansion"; the rest take their defaults)."""
        ids = np.atleast_1d(np.asarray(ids, dtype=np.int64))
        m = ids.shape[0]
        pos = np.asarray(pos, dtype=np.float64).reshape(m, 3)
        rad = np.broadcast_to(np.asarray(rad, dtype=np.float64), (m,)).copy()
        mass = np.broadcast_to(np.asarray(mass, dtype=np.float64), (m,)).copy()
        if np.any(~(rad > 0)):
            bad = rad[~(rad > 0)][0]
            raise ValueError(f"radius must be > 0, got {bad!r}")
        if np.any(~(mass > 0)):
            bad = mass[~(mass > 0)][0]
            raise ValueError(f"mass must be > 0, got {bad!r}")
        dup = np.intersect1d(ids, self.id)
        if dup.size or np.unique(ids).size != m:
            d = dup[0] if dup.size else ids[np.argmax(np.bincount(ids - ids.min()))]
            raise ValueError(f"particle id {int(d)} is used twice")
        tag = np.zeros(m, np.int64) if tag is None else np.broadcast_to(
            np.asarray(tag, dtype=np.int64), (m,)).copy()
        vel = np.zeros((m, 3)) if vel is None else np.asarray(vel, np.float64).reshape(m, 3)
        angvel = (np.zeros((m, 3)) if angvel is None
                  else np.asarray(angvel, np.float64).reshape(m, 3))
        if quat is None:
            quat = np.zeros((m, 4))
            quat[:, 0] = 1.0
        quat = np.asarray(quat, np.float64).reshape(m, 4)
        inertia = 0.4 * mass * rad * rad if inertia is None else np.broadcast_to(
            np.asarray(inertia, np.float64), (m,)).copy()
        new = {
            "id": ids, "tag": tag, "rad": rad, "mass": mass, "inv_mass": 1.0 / mass,
            "inertia": inertia, "inv_inertia": np.where(inertia > 0, 1.0 / np.where(
                inertia > 0, inertia, 1.0), 0.0),
            "pos": pos, "vel": vel, "force": np.zeros((m, 3)),
            "pos0": pos.copy() if pos0 is None else np.asarray(pos0, np.float64).reshape(m, 3),
            "pos_rebuild": pos.copy(), "circ_shift": np.zeros((m, 3)), "angvel": angvel,
            "torque": np.zeros((m, 3)), "quat": quat,
            "dynamic": np.ones(m, np.bool_), "rotates": np.ones(m, np.bool_),
            "angvel_t": np.zeros((m, 3)), "expansion": np.zeros((m, 3)),
        }
        thermal = dict(thermal or {})
        unknown = set(thermal) - set(THERMAL_DEFAULTS) - {"expansion"}
        if unknown:
            raise ValueError(f"unknown thermal particle field {sorted(unknown)[0]!r} (known: "
                             f"{', '.join([*THERMAL_DEFAULTS, 'expansion'])})")
        for f, default in THERMAL_DEFAULTS.items():
            v = thermal.get(f, rad if default is None else default)
            new[f] = np.broadcast_to(np.asarray(v, np.float64), (m,)).copy()
        if "expansion" in thermal:
            new["expansion"] = np.broadcast_to(np.asarray(thermal["expansion"], np.float64),
                                               (m, 3)).copy()
        for f, v in new.items():
            setattr(self, f, np.ascontiguousarray(np.concatenate([getattr(self, f), v])))

    def keep(self, mask: np.ndarray) -> None:
        """Keep only the slots where ``mask`` is True (used to remove particles); an index
        array instead reorders."""
        for f in self.all_fields():
            setattr(self, f, np.ascontiguousarray(getattr(self, f)[mask]))

    def set_density(self, tag: int, mask: int, density: float, two_d: bool) -> int:
        """ESyS setParticleDensity(tag, mask, Density): particles with (tag & mask) == (tag & mask)
        get m = 4/3 pi rho r^3, I = 0.4 m r^2 (3D) or m = pi rho r^2, I = 0.5 m r^2 (2D).
        Returns the number of particles changed."""
        if not density > 0:
            raise ValueError(f"Density must be > 0, got {density!r}")
        sel = tag_selection(self.tag, tag, mask)
        r = self.rad[sel]
        if two_d:
            m = ESYS_PI * density * r * r
            inertia = 0.5 * m * r * r
        else:
            m = (4.0 / 3.0) * ESYS_PI * density * r ** 3
            inertia = 0.4 * m * r * r
        self.mass[sel] = m
        self.inv_mass[sel] = 1.0 / m
        self.inertia[sel] = inertia
        self.inv_inertia[sel] = 1.0 / inertia
        return int(sel.sum())

    def slot_of_ids(self) -> dict[int, int]:
        return {int(i): k for k, i in enumerate(self.id)}


def tag_selection(tags: np.ndarray, tag: int, mask: int = -1) -> np.ndarray:
    """ESyS tag matching: a particle matches when (its tag & mask) == (tag & mask)."""
    return (tags & mask) == (tag & mask)
