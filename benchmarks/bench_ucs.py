"""Speed on the UCS model: the tutorial's rot_compress.py (RandomBoxPacker block of ~800
RotSpheres, ~2400 BrittleBeam bonds, FrictionPrms with exclusion, two WallLoader-driven walls,
Lin/RotDamping, five field savers), run unchanged through `dembatch esys` and, with --esys,
through ESyS-Particle (`mpirun -np 2 esysparticle`).

Each engine runs the script with NSTEPS = N1 and N2; the cost per step is
(t(N2) - t(N1)) / (N2 - N1), so start-up, packing and JIT are excluded. Prints particle-steps
per second (median over --repeats) for each engine and their ratio.

    python benchmarks/bench_ucs.py [--n1 2000] [--n2 52000] [--repeats 3] [--esys]
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TUTORIAL = os.path.join(HERE, "..", "..", "shared", "reference", "esys-tutorial")


def run_once(cmd, nsteps: int, workdir: str) -> tuple[float, int]:
    env = dict(os.environ, NSTEPS=str(nsteps))
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if out.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed: {out.stderr.strip().splitlines()[-1:]}")
    n = [int(line.split()[1]) for line in out.stdout.splitlines() if line.startswith("particles")]
    return wall, n[0]


def per_step(cmd, n1, n2, script_dir) -> tuple[float, int]:
    with tempfile.TemporaryDirectory() as tmp:
        for f in ("rot_compress.py", "WallLoader.py"):
            shutil.copy(os.path.join(script_dir, f), tmp)
        t1, n = run_once(cmd, n1, tmp)
        t2, _ = run_once(cmd, n2, tmp)
    return (t2 - t1) / (n2 - n1), n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n1", type=int, default=2000)
    ap.add_argument("--n2", type=int, default=52000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--esys", action="store_true")
    ap.add_argument("--script-dir", default=TUTORIAL)
    a = ap.parse_args()
    if not os.path.exists(os.path.join(a.script_dir, "rot_compress.py")):
        raise SystemExit(f"rot_compress.py not found in {a.script_dir} (--script-dir)")
    ours = [per_step([sys.executable, "-m", "dembatch.cli", "esys", "rot_compress.py"],
                     a.n1, a.n2, a.script_dir) for _ in range(a.repeats)]
    n = ours[0][1]
    psps = [n / s for s, _ in ours]
    med = statistics.median(psps)
    print(f"dembatch: {n} particles: {med / 1e6:.2f} M particle-steps/s (median of "
          + ", ".join(f"{v / 1e6:.2f}" for v in psps) + ")")
    if a.esys:
        mpirun = shutil.which("mpirun.openmpi") or shutil.which("mpirun")
        if not (mpirun and shutil.which("esysparticle")):
            print("ESyS-Particle not found (apt-get install esys-particle openmpi-bin)")
            return
        s, ne = per_step([mpirun, "--allow-run-as-root", "-np", "2", "esysparticle",
                          "rot_compress.py"], a.n1, a.n2, a.script_dir)
        print(f"ESyS-Particle: {ne} particles: {ne / s / 1e6:.2f} M particle-steps/s; "
              f"dembatch / ESyS = {med / (ne / s):.2f}")


if __name__ == "__main__":
    main()
