"""Cost of checkpoints and saver series.

    python benchmarks/bench_checkpoint.py [--side 27] [--steps 2000]

1. Builds a ~100 000-particle frictional block (RandomBoxPacker-style packing of a side^3 box,
   radii 0.2..0.5, NRotFriction, gravity, damping, a floor), runs 20 steps so every pair has a
   shear history, then times save_checkpoint and load_checkpoint (median of 3) and reports the
   file size.
2. Times the 5300-particle granular block of bench_granular.py for --steps steps without savers
   and with four HDF5 series (kinetic energies, floor force, wall positions) saved every step
   and every 10 steps, and reports the slowdown (medians of 3).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from engine import (  # noqa: E402
    Domain,
    GravityPrms,
    LinDampingPrms,
    NRotElasticWallPrms,
    NRotFrictionPrms,
    Simulation,
)
from engine.checkpoint import load_checkpoint, save_checkpoint  # noqa: E402
from engine.geometry import random_box_pack  # noqa: E402
from engine.savers import Saver, Schedule  # noqa: E402
from engine.series import SeriesFile, attach  # noqa: E402


def big_block(side: float) -> Simulation:
    pos, rad = random_box_pack((0, 0, 0), (side, side, side), 0.2, 0.5, max_insert_fails=1000,
                               seed=0)
    sim = Simulation(Domain((-5, -5, -5), (side + 5, side + 5, side + 5)), 1.25, 0.1, 1e-4)
    sim.add_particles(pos, rad)
    sim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    sim.add_interaction(NRotFrictionPrms("friction", 1000.0, 0.6, 100.0, True))
    sim.add_interaction(NRotElasticWallPrms("floor_repel", "floor", 1e4))
    sim.add_interaction(GravityPrms("gravity", (0, -9.81, 0)))
    sim.add_interaction(LinDampingPrms("damping", 0.1, 100))
    return sim


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=float, default=27.0)
    ap.add_argument("--steps", type=int, default=2000)
    a = ap.parse_args()
    sim = big_block(a.side)
    sim.run(20)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "ckpt.h5")
        saves, loads = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            save_checkpoint(sim, path)
            saves.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            load_checkpoint(path)
            loads.append(time.perf_counter() - t0)
        size = os.path.getsize(path)
    print(f"checkpoint of {sim.particles.n} particles, {sim.neighbours.n_pairs} pairs: "
          f"save {statistics.median(saves):.3f} s, load {statistics.median(loads):.3f} s "
          f"(medians of 3), {size / 1e6:.1f} MB")

    from bench_granular import build_block
    rates = {}
    for with_series in (0, 1, 10, 0, 1, 10, 0, 1, 10):
        blk = build_block()
        if with_series:
            for name, spec in (("ekin", {"kind": "particle_scalar", "field": "e_kin"}),
                               ("floor_force", {"kind": "wall_vector", "walls": ["floor"],
                                                "field": "Force"}),
                               ("walls", {"kind": "wall_vector", "walls": ["left", "right"],
                                          "field": "Position"}),
                               ("ekin_lin", {"kind": "particle_scalar",
                                             "field": "e_kin_linear"})):
                blk.savers.append(Saver(name, spec, Schedule(0, 10 ** 9, with_series), None))
        with tempfile.TemporaryDirectory() as tmp:
            series = SeriesFile(os.path.join(tmp, "series.h5"))
            attach(blk, series)
            blk.run(100)
            t0 = time.perf_counter()
            blk.run(a.steps)
            rates.setdefault(with_series, []).append(
                blk.particles.n * a.steps / (time.perf_counter() - t0))
            series.close()
    plain = statistics.median(rates[0])
    for incr in (1, 10):
        saved = statistics.median(rates[incr])
        print(f"granular block, {a.steps} steps: {plain / 1e6:.2f} M particle-steps/s without "
              f"savers, {saved / 1e6:.2f} M with 4 HDF5 series every {incr} step(s) "
              f"({100 * (1 - saved / plain):+.1f} % slower; medians of 3)")


if __name__ == "__main__":
    main()
