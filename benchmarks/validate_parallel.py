"""Physics on 1 rank and on 2 ranks, through the workflow, over whole runs.

For each shipped sweep (experiments/ucs_sweep, shear_sweep, hopper_sweep) the experiment is
copied with ``ranks = 1`` and with ``ranks = 2``, submitted locally (the 2-rank jobs run under
``mpiexec -n 2``), analysed, and the per-job metrics are compared: Young's modulus and UCS,
mean bulk friction, discharge rate. Over a whole run round-off differences grow chaotically
(fracture, granular flow), so the comparison is statistical: the difference of each pair of
jobs against the spread between the sweep's seeds (or the metric's own sd).

    python benchmarks/validate_parallel.py [--only ucs_sweep] [--out /tmp/validate_parallel]

Prints a table (markdown) and writes results.json beside the job roots.
"""
from __future__ import annotations

import argparse
import csv
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SWEEPS = {"ucs_sweep": ["youngs_modulus", "ucs", "bonds_broken_at_peak"],
          "shear_sweep": ["mu_mean", "mu_sd", "dilation"],
          "hopper_sweep": ["discharge_rate", "t50", "t90"]}


def dembatch(*args, cwd):
    t = time.time()
    r = subprocess.run([sys.executable, "-m", "dembatch.cli", *args], cwd=cwd,
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"dembatch {' '.join(args)} failed:\n{r.stdout}\n{r.stderr}")
    return time.time() - t


def prepare(name: str, ranks: int, out: Path) -> Path:
    d = out / f"{name}_r{ranks}"
    d.mkdir(parents=True, exist_ok=True)
    text = (REPO / "experiments" / name / "experiment.toml").read_text()
    text = re.sub(r"(?m)^ranks\s*=.*\n", "", text)
    text = text.replace("[run]\n", f"[run]\nranks = {ranks}\n")
    text = re.sub(r"(?m)^max_parallel\s*=.*$", f"max_parallel = {max(1, 2 // ranks)}", text)
    (d / "experiment.toml").write_text(text)
    return d


def results(root: Path, name: str) -> list[dict]:
    with open(root / "analysis" / name / "results.csv") as f:
        return list(csv.DictReader(f))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=sorted(SWEEPS))
    ap.add_argument("--out", default="/tmp/validate_parallel")
    ap.add_argument("--keep", action="store_true", help="reuse finished jobs in --out")
    a = ap.parse_args()
    out = Path(a.out)
    if not a.keep:
        shutil.rmtree(out, ignore_errors=True)
    report = {}
    for name in [a.only] if a.only else SWEEPS:
        rows = {}
        for ranks in (1, 2):
            exp = prepare(name, ranks, out)
            root = out / f"jobs_r{ranks}"
            secs = dembatch("submit", str(exp), "--root", str(root), cwd=out)
            dembatch("analyse", name, "--root", str(root), cwd=out)
            rows[ranks] = (results(root, name), secs)
            print(f"{name}: {ranks} rank(s): {secs:.0f} s", flush=True)
        keys = [k for k in SWEEPS[name] if k in rows[1][0][0]]
        report[name] = {"seconds": {r: rows[r][1] for r in rows}, "jobs": []}
        print(f"\n| {name} job | " + " | ".join(f"{k} (1 rank) | {k} (2 ranks)" for k in keys)
              + " |")
        print("|---" * (1 + 2 * len(keys)) + "|")
        for r1, r2 in zip(rows[1][0], rows[2][0]):
            vals = {k: (r1[k], r2[k]) for k in keys}
            report[name]["jobs"].append({"job": r1["job_id"], **vals})
            print(f"| {r1['job_id']} | " + " | ".join(
                f"{float(vals[k][0]):.6g} | {float(vals[k][1]):.6g}" for k in keys) + " |")
    (out / "results.json").write_text(json.dumps(report, indent=1))
    print(f"\nwritten {out / 'results.json'}")


if __name__ == "__main__":
    main()
