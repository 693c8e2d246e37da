"""dembatch.analysis.hopper on synthetic hopper jobs with known answers (no engine run):
discharge metrics and Beverloo's law."""
from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_jobs import (
    HP_DT,
    HP_EVERY,
    HP_STEPS,
    T0,
    T1,
    hopper_params,
    hopper_series,
    make_job,
    png,
    read_csv,
)

from dembatch import analysis


def test_hopper_metrics_known_answers(tmp_path):
    rate = 3.0
    d = make_job(tmp_path, "h1", "hopper", hopper_params(**{"packing.bulk_density": 1500.0}),
                 {"packing.seed": 1}, hopper_series(rate))
    row = analysis.analyse_job(d)
    m = row["metrics"]
    assert row["status"] == "done" and row["note"] is None
    assert m["discharge_rate"] == pytest.approx(rate, rel=1e-9)
    assert m["t50"] == pytest.approx(T0 + 0.5 * (T1 - T0), rel=1e-9)
    assert m["t90"] == pytest.approx(T0 + 0.9 * (T1 - T0), rel=1e-9)
    assert m["discharged_mass"] == pytest.approx(rate * (T1 - T0))
    assert m["reference"] == "final discharged mass"
    assert m["window"] == (0.2, 0.8) and row["provenance"]["window"] == (0.2, 0.8)
    assert m["fit_t_start"] == pytest.approx(T0 + 0.2 * (T1 - T0), abs=HP_EVERY * HP_DT)
    assert m["fit_t_end"] == pytest.approx(T0 + 0.8 * (T1 - T0), abs=HP_EVERY * HP_DT)
    assert m["fit_points"] >= 290
    assert m["bulk_density"] == 1500.0 and m["symmetry"] == 4
    assert m["mean_diameter"] == pytest.approx(0.5) and m["gravity"] == 9.81
    # a different fit window, as a setting
    d2 = make_job(tmp_path, "h2", "hopper", hopper_params(), {}, hopper_series(rate))
    m2 = analysis.analyse_job(d2, fit_window=(0.1, 0.5))["metrics"]
    assert m2["window"] == (0.1, 0.5)
    assert m2["fit_t_end"] == pytest.approx(T0 + 0.5 * (T1 - T0), abs=HP_EVERY * HP_DT)
    assert m2["discharge_rate"] == pytest.approx(rate, rel=1e-9)
    assert math.isnan(m2["bulk_density"]) and m2["bulk_density_source"] is None


def test_hopper_initial_mass_from_attrs(tmp_path):
    rate = 2.0
    final = rate * (T1 - T0)
    attrs = {"discharge": {"initial_mass": 1.25 * final, "initial_volume": 0.01}}
    d = make_job(tmp_path, "h1", "hopper", hopper_params(), {}, hopper_series(rate), attrs)
    row = analysis.analyse_job(d)
    m = row["metrics"]
    assert m["reference"] == "initial mass"
    assert m["bulk_density"] == pytest.approx(1.25 * final / 0.01)
    assert m["t50"] == pytest.approx(T0 + 0.5 * 1.25 * (T1 - T0), rel=1e-9)
    assert math.isnan(m["t90"])                       # only 80 % of the initial mass left
    assert "t90: 90% of the initial mass" in row["note"] and "not reached" in row["note"]
    assert m["discharge_rate"] == pytest.approx(rate, rel=1e-9)   # fit: fractions of final


def test_hopper_not_done_and_too_few_rows(tmp_path):
    d = make_job(tmp_path, "h1", "hopper", hopper_params(), {}, hopper_series(1.0),
                 status="interrupted")
    row = analysis.analyse_job(d)
    assert row["metrics"] is None and row["curve"] is None
    assert row["note"] == f"not done: interrupted at step {HP_STEPS // 2} of {HP_STEPS}"
    curve = {"time": np.array([0.0, 1.0, 2.0, 3.0]), "mass": np.array([0.0, 0.0, 5.0, 5.0]),
             "count": np.zeros(4)}
    m = analysis.hopper_metrics(curve)
    assert math.isnan(m["discharge_rate"]) and "need >= 3" in m["rate_reason"]
    assert m["t50"] == pytest.approx(1.5)


def beverloo_sweep(root, C, k, sizes, rho_b=1500.0, g=9.81, symmetry=4, status=None):
    d_mean = 0.2 + 0.3
    for i, D in enumerate(sizes):
        W = C * rho_b * math.sqrt(g) * (D - k * d_mean) ** 2.5
        attrs = {"discharge": {"initial_mass": 2.0 * W / symmetry * (T1 - T0),
                               "initial_volume": 2.0 * W / symmetry * (T1 - T0) / rho_b}}
        make_job(root, f"job{i + 1}", "hopper",
                 hopper_params(**{"outlet.size": D, "symmetry": symmetry, "gravity": g}),
                 {"outlet.size": D, "packing.seed": 1}, hopper_series(W / symmetry), attrs,
                 experiment="hopper", status=(status or {}).get(D, "done"))


def test_beverloo_fit_direct():
    C, k = 0.58, 1.4
    D = np.array([2.0, 3.0, 4.0, 5.0, 2.5, 3.5])
    d = np.array([0.5, 0.5, 0.5, 0.5, 0.6, 0.6])
    rho = np.array([1500.0, 1500.0, 1550.0, 1550.0, 1500.0, 1500.0])
    W = analysis.beverloo_law(D, d, rho, 9.81, C, k)
    fit = analysis.beverloo_fit(D, d, W, rho, 9.81)
    assert fit["C"] == pytest.approx(C, rel=1e-6) and fit["k"] == pytest.approx(k, rel=1e-6)
    assert fit["rss"] < 1e-12 * float(np.dot(W, W)) and fit["reason"] is None
    few = analysis.beverloo_fit([2.0, 2.0, 3.0], 0.5, [1.0, 1.1, 2.0], 1500.0, 9.81)
    assert math.isnan(few["C"]) and "only 2 outlet size" in few["reason"]


def test_beverloo_sweep_recovers_C_and_k(tmp_path):
    C, k = 0.58, 1.5
    sizes = (3.0, 4.0, 5.0, 6.0)
    beverloo_sweep(tmp_path, C, k, sizes)
    out = analysis.analyse(tmp_path, experiment="hopper")
    rows = read_csv(out / "results.csv")
    cols = ["job_id", "outlet.size", "packing.seed", "discharge_rate", "t50", "t90"]
    assert list(rows[0])[:len(cols)] == cols
    for r, D in zip(rows, sizes):
        W = C * 1500.0 * math.sqrt(9.81) * (D - k * 0.5) ** 2.5
        assert float(r["discharge_rate"]) == pytest.approx(W / 4, rel=1e-9)   # quarter model
        # initial mass (attrs) = twice the discharged mass: t50 at the end of the outflow
        assert float(r["t50"]) == pytest.approx(T1, rel=1e-9) and r["t90"] == "nan"
        assert float(r["symmetry"]) == 4 and r["window"] == "0.2-0.8"
        assert float(r["bulk_density"]) == pytest.approx(1500.0)
    bev = read_csv(out / "beverloo.csv")
    assert len(bev) == 4
    assert float(bev[0]["C"]) == pytest.approx(C, rel=1e-3)
    assert float(bev[0]["k"]) == pytest.approx(k, rel=1e-3)
    assert float(bev[0]["rms_rel_residual"]) < 1e-6
    for b in bev:
        assert float(b["W"]) == pytest.approx(4 * float(b["W_measured"]), rel=1e-12)
        assert float(b["symmetry"]) == 4 and b["n_sizes"] == "4"
    md = (out / "beverloo.md").read_text()
    assert "Beverloo" in md and "job4" in md
    assert "Beverloo (beverloo.md): all: C = 0.58" in analysis.summary_table(out)
    for name in ("discharge", "discharge_rate", "beverloo"):
        assert png(out / f"{name}.png"), name
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


def test_beverloo_needs_three_done_sizes(tmp_path):
    beverloo_sweep(tmp_path, 0.58, 1.5, (3.0, 4.0, 5.0),
                   status={5.0: "running"})
    out = analysis.analyse(tmp_path, experiment="hopper")
    rows = read_csv(out / "results.csv")
    assert rows[2]["status"] == "running" and rows[2]["discharge_rate"] == ""
    assert rows[2]["note"].startswith("not done: running")
    assert "not fitted (only 2 outlet size(s)" in analysis.summary_table(out)
    bev = read_csv(out / "beverloo.csv")
    assert len(bev) == 2 and bev[0]["C"] == "nan"
    assert png(out / "beverloo.png")
