"""Shear cell and hopper against ESyS-Particle: run the tutorial's shearcell.py and
hopper_flow.py models (scenarios shearcell and hopper at their default, tutorial parameters)
and compare with ESyS's own output of the same scripts.

    python benchmarks/validate_shear_hopper.py --shear-esys DIR --hopper-esys DIR

--shear-esys: where `mpirun -np 3 esysparticle shearcell.py` wrote out_Position.dat and
out_Force.dat (RAW_SERIES every step); --hopper-esys: where hopper_flow.py wrote its
flow_data_t=*_1.txt snapshots. Prints, for both engines: the bulk friction mu = mean |Fx| /
mean |Fy| of the two walls over the steady window (shear start + ramp + 10 000 steps to the
end), its sd, and the top wall's position at the shear start and at the end (compaction and
dilation); and the number of particles below the floor at the ESyS snapshot steps.
"""
from __future__ import annotations

import argparse
import glob
import os
import re
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from engine.compat.snapshot import read_snapshot  # noqa: E402
from engine.scenarios import SCENARIOS, resolve  # noqa: E402


def mu_stats(pos, force, start):
    fs = 0.5 * (np.abs(force[:, 0]) + np.abs(force[:, 3]))
    fn = 0.5 * (np.abs(force[:, 1]) + np.abs(force[:, 4]))
    mu = fs[start:] / fn[start:]
    return float(mu.mean()), float(mu.std(ddof=1))


def shear(esys_dir):
    p = resolve("shearcell", {"time.save_every": 1})
    sim = SCENARIOS["shearcell"].build(p)
    rows_p, rows_f = [], []
    t0 = time.perf_counter()
    sim.start()
    rows_p.append(np.concatenate([sim.walls["bottom_wall"].origin, sim.walls["top_wall"].origin]))
    rows_f.append(np.zeros(6))
    for _ in range(p["time.steps"]):
        sim.step_once()
        rows_p.append(np.concatenate([sim.walls["bottom_wall"].origin,
                                      sim.walls["top_wall"].origin]))
        rows_f.append(np.concatenate([sim.walls["bottom_wall"].force,
                                      sim.walls["top_wall"].force]))
    wall = time.perf_counter() - t0
    ours_p, ours_f = np.array(rows_p), np.array(rows_f)
    start = p["shear.start_steps"] + p["shear.ramp_steps"] + 10000
    shear0 = p["shear.start_steps"]
    print(f"shearcell: dembatch {sim.particles.n} particles, {p['time.steps']} steps in "
          f"{wall:.1f} s")
    print(f"{'':10s} {'mu mean':>8s} {'mu sd':>7s} {'top y at shear start':>21s} "
          f"{'top y at end':>13s} {'dilation':>9s}")
    for name, (pp, ff) in (("dembatch", (ours_p, ours_f)),
                           ("ESyS", (np.loadtxt(os.path.join(esys_dir, "out_Position.dat")),
                                     np.loadtxt(os.path.join(esys_dir, "out_Force.dat"))))):
        m, s = mu_stats(pp, ff, start)
        print(f"{name:10s} {m:8.3f} {s:7.3f} {pp[shear0, 4]:21.4f} {pp[-1, 4]:13.4f} "
              f"{pp[-1, 4] - pp[shear0, 4]:9.4f}")


def hopper(esys_dir):
    snaps = sorted(glob.glob(os.path.join(esys_dir, "flow_data_t=*_1.txt")),
                   key=lambda f: int(re.search(r"t=(\d+)_", f).group(1)))
    steps = [int(re.search(r"t=(\d+)_", f).group(1)) for f in snaps]
    esys = {t: int((read_snapshot(f)["pos"][:, 1] < 0).sum()) for t, f in zip(steps, snaps)}
    n = max(steps)
    p = resolve("hopper", {"time.steps": n})
    sim = SCENARIOS["hopper"].build(p)
    ours = {}
    t0 = time.perf_counter()
    sim.start()
    ours[0] = 0
    for t in steps:
        sim.run(t - sim.step)
        ours[t] = int((sim.particles.pos[:, 1] < 0).sum()) + sim.n_removed
    wall = time.perf_counter() - t0
    print(f"hopper: dembatch {sim.particles.n + sim.n_removed} particles, {n} steps in "
          f"{wall:.1f} s; ESyS {len(read_snapshot(snaps[0])['id'])} particles")
    print("step      " + " ".join(f"{t:>6d}" for t in steps[::2]))
    print("dembatch  " + " ".join(f"{ours[t]:>6d}" for t in steps[::2]))
    print("ESyS      " + " ".join(f"{esys[t]:>6d}" for t in steps[::2]))
    k = [t for t in steps if t >= n // 2]
    for name, d in (("dembatch", ours), ("ESyS", esys)):
        rate = np.polyfit(k, [d[t] for t in k], 1)[0] / p["time.dt"]
        print(f"{name}: discharge rate over the second half {rate:.1f} particles per unit time")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shear-esys")
    ap.add_argument("--hopper-esys")
    a = ap.parse_args()
    if a.shear_esys:
        shear(a.shear_esys)
    if a.hopper_esys:
        hopper(a.hopper_esys)


if __name__ == "__main__":
    main()
