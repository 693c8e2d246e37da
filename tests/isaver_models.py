"""mpi_driver's mixed_rot model (NRotBond below, RotFriction elsewhere, excluded where bonded)
with interaction field savers (tests/test_interaction_savers.py): summed fields and per-
interaction records (flattened by ESyS pair, sorted by ids, padded with NaN to a fixed length so
mpi_driver's recorder keeps them). Run as a script it is tests/mpi_driver.py with the model
"isavers" added (``isaver_models.py isavers STEPS OUT.npz``)."""
from __future__ import annotations

import numpy as np

#: records kept per saved step (rows), enough for the model's bonds and contacts
ROWS = 1500


def flatten(quantity, vector: bool):
    """sim -> records (engine.savers.interaction_records) as one fixed-length array of rows
    (id1, id2, value...) sorted by (id1, id2), NaN-padded to ROWS rows."""
    width = 5 if vector else 3

    def flat(sim):
        rec = quantity(sim)
        values = rec["value"].reshape(len(rec["id1"]), width - 2)
        rows = np.column_stack([rec["id1"], rec["id2"], values]).astype(float)
        rows = rows[np.lexsort((rows[:, 1], rows[:, 0]))]
        out = np.full((ROWS, width), np.nan)
        out[:rows.shape[0]] = rows
        return out.ravel()
    return flat


def build():
    import mpi_driver

    from engine.savers import Saver, Schedule
    sim = mpi_driver.mixed_rot()
    sim.savers = [s for s in sim.savers if s.name in ("nbonds", "epot", "touching")]
    for name, spec in (
            ("fric_epot", {"kind": "interaction_scalar", "group": "fric",
                           "field": "potential_energy"}),
            ("fric_force", {"kind": "interaction_vector", "group": "fric", "field": "force"}),
            ("bond_strain", {"kind": "interaction_scalar", "group": "bonds", "field": "strain"}),
            ("fric_slipping_tagged", {"kind": "interaction_scalar", "group": "fric",
                                      "field": "slipping", "tag": [0, -1]})):
        sim.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, 5), None))
    for name, spec in (
            ("bond_force_raw", {"kind": "interaction_raw", "group": "bonds", "field": "force",
                                "value": "vector"}),
            ("fric_slipping_raw", {"kind": "interaction_raw", "group": "fric",
                                   "field": "sticking", "value": "scalar"})):
        s = Saver(name, spec, Schedule(0, 10 ** 9, 25), None)
        s.quantity = flatten(s.quantity, spec["value"] == "vector")
        sim.savers.append(s)
    return sim


if __name__ == "__main__":
    import mpi_driver
    mpi_driver.EXTRA["isavers"] = build
    mpi_driver.main()
