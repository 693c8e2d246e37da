"""Compare two rot_compress.py runs (any engine) from their ESyS-format output files.

    python benchmarks/compare_ucs_runs.py RUN_DIR [RUN_DIR ...]

Each RUN_DIR holds out_Position.dat, out_Force.dat and nbonds.dat (RAW_SERIES and SUM, as
rot_compress.py writes them). Prints Young's modulus (least squares on the pre-peak branch
between 10 % and 50 % of the peak), the UCS (peak stress), the strain at the peak, and the bond
counts at the start, at the peak and at the end. Stress and strain as the tutorial's
make_stress_strain.py: stress = (F_bottom - F_top)/100, strain = 1 - (Y_top - Y_bottom)/20.
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from validate_rot_compress import modulus_and_ucs, stress_strain  # noqa: E402


def summarise(run_dir: str, incr: int = 10) -> dict:
    pos = np.loadtxt(os.path.join(run_dir, "out_Position.dat"))
    force = np.loadtxt(os.path.join(run_dir, "out_Force.dat"))
    bonds = np.loadtxt(os.path.join(run_dir, "nbonds.dat"))
    strain, stress = stress_strain(pos, force)
    e, ucs, eps = modulus_and_ucs(strain[1:], stress[1:])
    k = int(np.argmax(stress))
    at_peak = int(bonds[min(k * incr, len(bonds) - 1)])
    return {"E": e, "UCS": ucs, "strain_at_peak": eps, "peak_step": k * incr,
            "bonds_start": int(bonds[1]), "bonds_at_peak": at_peak,
            "bonds_end": int(bonds[-1]), "steps": len(bonds) - 1}


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    print(f"{'run':30s} {'E':>10s} {'UCS':>8s} {'strain@pk':>9s} {'peak step':>9s} "
          f"{'bonds 1':>7s} {'@peak':>6s} {'end':>6s}")
    for d in sys.argv[1:]:
        s = summarise(d)
        print(f"{d[-30:]:30s} {s['E']:10.1f} {s['UCS']:8.2f} {s['strain_at_peak']:9.5f} "
              f"{s['peak_step']:9d} {s['bonds_start']:7d} {s['bonds_at_peak']:6d} "
              f"{s['bonds_end']:6d}")


if __name__ == "__main__":
    main()
