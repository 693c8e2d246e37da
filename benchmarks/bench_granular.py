"""Speed of the engine on a frictional granular block (the slope_friction_walls / hopper_flow
workload): ~5300 NRotSpheres packed in (-5,0,-5)..(5,10,5), radii 0.2..0.5, NRotFriction
(normalK=1000, shearK=100, dynamicMu=0.6, scaling), gravity, LinDamping(0.1), a bonded floor and
four elastic side walls, dt = 1e-4, gridSpacing 2.5, verletDist 0.1.

Prints particle-steps per second (median of --repeats runs), the first-call JIT time (fresh numba
cache) and the warm start time (cached JIT: import + build + first step in a new process).
With --esys it also times ESyS-Particle on the tutorial's slope_friction_walls.py (same
workload) if `esysparticle` and `mpirun` are installed: (t(N2) - t(N1)) / (N2 - N1) per step, so
start-up and packing are excluded.

    python benchmarks/bench_granular.py [--steps 20000] [--repeats 3] [--esys] [--json]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def build_block(seed: int = 0, half_width: float = 5.0, height: float = 10.0,
                domain_half: float = 20.0, pack=None):
    """The slope_friction_walls.py workload: a frictional block of radii 0.2..0.5 in a box of
    side 2 half_width and the given height, its bottom layer bonded to the floor, elastic
    side walls, gravity and damping. ``pack``: random_box_pack or a cached stand-in."""
    import numpy as np

    from engine import (
        Domain,
        GravityPrms,
        LinDampingPrms,
        NRotBondedWallPrms,
        NRotElasticWallPrms,
        NRotFrictionPrms,
        Simulation,
    )
    from engine.geometry import random_box_pack

    w = half_width
    pos, rad = (pack or random_box_pack)((-w, 0, -w), (w, height, w), 0.2, 0.5,
                                         max_insert_fails=1000, seed=seed)
    sim = Simulation(Domain((-domain_half,) * 3, (domain_half,) * 3), 2.5, 0.1, 1e-4)
    tags = np.where(pos[:, 1] < 1.1 * rad, 12321, 0)
    sim.add_particles(pos, rad, tags=tags)
    for name, o, n in (("floor", (0, 0, 0), (0, 1, 0)), ("left", (-w, 0, 0), (1, 0, 0)),
                       ("right", (w, 0, 0), (-1, 0, 0)), ("back", (0, 0, -w), (0, 0, 1)),
                       ("front", (0, 0, w), (0, 0, -1))):
        sim.add_wall(name, o, n)
    sim.add_interaction(NRotFrictionPrms("friction", 1000.0, 0.6, 100.0, True))
    sim.add_interaction(NRotBondedWallPrms("floor_bonds", "floor", 10000.0, 12321))
    for wall in ("left", "right", "back", "front"):
        sim.add_interaction(NRotElasticWallPrms(wall + "_repell", wall, 10000.0))
    sim.add_interaction(GravityPrms("gravity", (0.0, -9.81, 0.0)))
    sim.add_interaction(LinDampingPrms("viscosity", 0.1, 100))
    return sim


def timed_run(steps: int) -> dict:
    sim = build_block()
    sim.run(200)  # settle start-up effects out of the timing
    t0 = time.perf_counter()
    sim.run(steps)
    dt = time.perf_counter() - t0
    n = sim.particles.n
    return {"particles": n, "steps": steps, "seconds": dt, "psps": n * steps / dt,
            "rebuilds": sim.neighbours.n_builds, "pairs": sim.neighbours.n_pairs}


def start_time_child() -> None:
    """Child process: import, build the block, run one step; print the seconds."""
    t0 = time.perf_counter()
    sim = build_block()
    sim.run(1)
    print(json.dumps({"start_seconds": time.perf_counter() - t0}))


def _child(cache_dir: str) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, __file__, "--start-child"], env=env, cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    wall = time.perf_counter() - t0
    json.loads(out.strip().splitlines()[-1])
    return wall


def esys_per_step(n1: int, n2: int) -> dict | None:
    # Debian's Open MPI launcher; a pip-installed MPICH `mpirun` may shadow it on PATH
    mpirun = shutil.which("mpirun.openmpi") or shutil.which("mpirun")
    if not (shutil.which("esysparticle") and mpirun):
        return None
    script = os.path.join(ROOT, "..", "shared", "reference", "esys-tutorial",
                          "slope_friction_walls.py")
    if not os.path.exists(script):
        return None
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (n1, n2):
            env = dict(os.environ, NSTEPS=str(n), OMPI_ALLOW_RUN_AS_ROOT="1",
                       OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
            t0 = time.perf_counter()
            out = subprocess.run([mpirun, "--allow-run-as-root", "-np", "2", "esysparticle",
                                  os.path.abspath(script)], cwd=tmp, env=env,
                                 capture_output=True, text=True).stdout
            times[n] = time.perf_counter() - t0
            count = [int(line.split()[1]) for line in out.splitlines()
                     if line.startswith("particles")]
    per_step = (times[n2] - times[n1]) / (n2 - n1)
    n = count[0] if count else 5167
    return {"particles": n, "seconds_per_step": per_step, "psps": n / per_step}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--esys", action="store_true", help="also time ESyS-Particle")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--start-child", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.start_child:
        start_time_child()
        return
    sys.path.insert(0, ROOT)
    with tempfile.TemporaryDirectory() as cache:
        cold = _child(cache)
        warm = statistics.median(_child(cache) for _ in range(3))
    runs = [timed_run(a.steps) for _ in range(a.repeats)]
    res = {"particles": runs[0]["particles"], "steps": a.steps,
           "psps_median": statistics.median(r["psps"] for r in runs),
           "psps_runs": [r["psps"] for r in runs], "rebuilds": runs[0]["rebuilds"],
           "first_call_jit_seconds": cold, "warm_start_seconds": warm}
    if a.esys:
        res["esys"] = esys_per_step(2000, 2000 + a.steps)
    if a.json:
        print(json.dumps(res, indent=2))
        return
    print(f"dembatch: {res['particles']} particles, {a.steps} steps: "
          f"{res['psps_median'] / 1e6:.2f} M particle-steps/s (median of {a.repeats}: "
          + ", ".join(f"{v / 1e6:.2f}" for v in res["psps_runs"]) + ")")
    print(f"first call with an empty JIT cache: {cold:.1f} s; warm start (cached): {warm:.2f} s")
    if a.esys:
        e = res["esys"]
        if e is None:
            print("ESyS-Particle not found (apt-get install esys-particle openmpi-bin)")
        else:
            print(f"ESyS-Particle: {e['particles']} particles: {e['psps'] / 1e6:.2f} M "
                  f"particle-steps/s; dembatch / ESyS = {res['psps_median'] / e['psps']:.2f}")


if __name__ == "__main__":
    main()
