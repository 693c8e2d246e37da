"""UCS validation against ESyS-Particle: replay the tutorial's rot_compress.py from ESyS's own
t=0 snapshot (same particles, same bonds) and compare the stress-strain curves.

    python benchmarks/validate_rot_compress.py ESYS_RUN_DIR [--steps 250000]

ESYS_RUN_DIR holds what `SNAP=50000 mpirun -np 2 esysparticle rot_compress.py` wrote
(snapshot_t=0_1.txt, out_Force.dat, out_Position.dat, nbonds.dat). Prints Young's modulus
(least squares on the pre-peak branch between 10 % and 50 % of the peak stress), the UCS (peak
stress) and the strain at the peak for both engines, the bond counts, and the run time.
Stress and strain as the tutorial's make_stress_strain.py computes them: stress =
(F_bottom - F_top) / 100, strain = 1 - (Y_top - Y_bottom) / 20.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from engine.compat.snapshot import read_snapshot  # noqa: E402
from engine.scenarios.ucs import replay  # noqa: E402


def stress_strain(position: np.ndarray, force: np.ndarray, area=100.0, height=20.0):
    """Rows: bottom wall (x y z), top wall (x y z)."""
    strain = 1.0 - (position[:, 4] - position[:, 1]) / height
    stress = (force[:, 1] - force[:, 4]) / area
    return strain, stress


def modulus_and_ucs(strain, stress):
    k = int(np.argmax(stress))
    peak = float(stress[k])
    pre = slice(0, k + 1)
    sel = (stress[pre] >= 0.1 * peak) & (stress[pre] <= 0.5 * peak)
    e = float(np.polyfit(strain[pre][sel], stress[pre][sel], 1)[0])
    return e, peak, float(strain[k])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("esys_dir")
    ap.add_argument("--steps", type=int, default=250000)
    a = ap.parse_args()
    snap = read_snapshot(os.path.join(a.esys_dir, "snapshot_t=0_1.txt"))
    sim = replay(snap)
    n_bonds0 = sim.bond_groups[0].n
    pos_rows, force_rows, bonds = [], [], []
    t0 = time.perf_counter()
    sim.start()
    for _ in range(a.steps):
        sim.step_once()
        if sim.step % 10 == 0:
            pos_rows.append(np.concatenate([sim.walls["bottom_wall"].origin,
                                            sim.walls["top_wall"].origin]))
            force_rows.append(np.concatenate([sim.walls["bottom_wall"].force,
                                              sim.walls["top_wall"].force]))
            bonds.append(sim.bond_groups[0].n)
    wall = time.perf_counter() - t0
    ours = modulus_and_ucs(*stress_strain(np.array(pos_rows), np.array(force_rows)))
    ep = np.loadtxt(os.path.join(a.esys_dir, "out_Position.dat"))[1:]
    ef = np.loadtxt(os.path.join(a.esys_dir, "out_Force.dat"))[1:]
    n = min(len(ep), len(pos_rows))
    theirs = modulus_and_ucs(*stress_strain(ep[:n], ef[:n]))
    eb = np.loadtxt(os.path.join(a.esys_dir, "nbonds.dat"))
    k_peak = int(np.argmax(stress_strain(np.array(pos_rows), np.array(force_rows))[1]))
    print(f"particles {sim.particles.n}, bonds at start {n_bonds0}, steps {a.steps}, "
          f"run {wall:.1f} s = {sim.particles.n * a.steps / wall / 1e6:.2f} M particle-steps/s")
    print(f"{'':10s} {'E':>12s} {'UCS':>10s} {'strain@peak':>12s} {'bonds@peak':>10s} "
          f"{'bonds@end':>9s}")
    print(f"{'dembatch':10s} {ours[0]:12.1f} {ours[1]:10.3f} {ours[2]:12.5f} "
          f"{bonds[k_peak]:10d} {bonds[-1]:9d}")
    ek = int(np.argmax(stress_strain(ep[:n], ef[:n])[1]))
    print(f"{'ESyS':10s} {theirs[0]:12.1f} {theirs[1]:10.3f} {theirs[2]:12.5f} "
          f"{int(eb[(ek + 1) * 10]):10d} {int(eb[min(len(eb) - 1, a.steps)]):9d}")


if __name__ == "__main__":
    main()
