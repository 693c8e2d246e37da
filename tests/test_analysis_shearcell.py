"""dembatch.analysis.shearcell on synthetic shear-cell jobs with known answers (no engine run)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from analysis_jobs import (
    DILATION_RATE,
    SH_DT,
    SH_HEIGHT,
    SH_RAMP,
    SH_SETTLE,
    SH_START,
    SH_STEPS,
    make_job,
    png,
    read_csv,
    shear_params,
    shear_series,
)

from dembatch import analysis


def test_shear_metrics_known_answers(tmp_path):
    series, mu, x = shear_series()
    d = make_job(tmp_path, "sh1", "shearcell", shear_params(), {"packing.seed": 1}, series)
    row = analysis.analyse_job(d, settle_steps=SH_SETTLE)
    m = row["metrics"]
    assert row["status"] == "done" and row["note"] is None
    steps = series["wall_force"][0]
    first = SH_START + SH_RAMP + SH_SETTLE
    sel = steps >= first
    assert m["window"] == (first, SH_STEPS) and row["provenance"]["window"] == m["window"]
    assert m["mu_points"] == int(sel.sum())
    assert m["mu_mean"] == pytest.approx(mu[sel].mean(), rel=1e-12)
    assert m["mu_sd"] == pytest.approx(mu[sel].std(ddof=1), rel=1e-9)
    assert m["mu_mean"] == pytest.approx(0.6, abs=0.01)
    assert m["dilation"] == pytest.approx(DILATION_RATE * (SH_STEPS - SH_START), rel=1e-9)
    assert m["dilation"] > 0
    assert m["shear_strain_end"] == pytest.approx((x[-1] - 0.3) / SH_HEIGHT, rel=1e-9)
    c = row["curve"]
    np.testing.assert_allclose(c["mu"], mu, rtol=1e-12)
    np.testing.assert_allclose(c["time"], steps * SH_DT)
    np.testing.assert_allclose(c["shear_strain"], (x - 0.3) / SH_HEIGHT, atol=1e-12)


def test_shear_window_override_and_empty_window(tmp_path):
    series, mu, _ = shear_series(seed=3)
    d = make_job(tmp_path, "sh1", "shearcell", shear_params(), {}, series)
    row = analysis.analyse_job(d, window_steps=(30000, 50000))
    m = row["metrics"]
    steps = series["wall_force"][0]
    sel = (steps >= 30000) & (steps <= 50000)
    assert m["window"] == (30000, 50000)
    assert m["mu_mean"] == pytest.approx(mu[sel].mean(), rel=1e-12)
    assert m["mu_sd"] == pytest.approx(mu[sel].std(ddof=1), rel=1e-9)
    assert m["dilation"] == pytest.approx(DILATION_RATE * (50000 - SH_START), rel=1e-9)
    with pytest.raises(ValueError, match="window_steps"):
        analysis.analyse_job(d, window_steps=(50000, 30000))
    # a run that ends before the default window starts: done, NaN with a reason
    short, _, _ = shear_series(steps_total=20000)
    d2 = make_job(tmp_path, "sh2", "shearcell", shear_params(**{"time.steps": 20000}), {},
                  short)
    row2 = analysis.analyse_job(d2, settle_steps=SH_SETTLE)
    assert row2["status"] == "done" and row2["metrics"] is not None
    assert math.isnan(row2["metrics"]["mu_mean"]) and math.isnan(row2["metrics"]["dilation"])
    assert "no saved row in the steady window" in row2["note"]


def test_shear_default_settle_steps(tmp_path):
    p = shear_params()
    assert analysis.shear_window(p) == (SH_START + SH_RAMP + 10000, None)
    assert analysis.shear_window(p, settle_steps=2500) == (SH_START + SH_RAMP + 2500, None)
    with pytest.raises(ValueError, match="settle_steps"):
        analysis.shear_window(p, settle_steps=-1)
    series, _, _ = shear_series()
    row = analysis.analyse_job(make_job(tmp_path, "sh1", "shearcell", p, {}, series))
    assert row["settings"]["settle_steps"] == {"value": 10000, "source": "default"}
    assert row["metrics"]["window"] == (SH_START + SH_RAMP + 10000, SH_STEPS)


def test_shear_sweep_writes_everything(tmp_path):
    mus = {}
    for i, (speed, seed) in enumerate([(0.1, 1), (0.1, 2), (0.2, 1), (0.2, 2)]):
        mu_steady = 0.5 if speed == 0.1 else 0.7
        series, mu, _ = shear_series(mu_steady, seed=i)
        make_job(tmp_path, f"job{i + 1}", "shearcell",
                 shear_params(**{"shear.speed": speed, "packing.seed": seed}),
                 {"shear.speed": speed, "packing.seed": seed}, series, experiment="shear")
        mus[f"job{i + 1}"] = mu[series["wall_force"][0] >= SH_START + SH_RAMP + SH_SETTLE]
    series, _, _ = shear_series()
    make_job(tmp_path, "job5", "shearcell", shear_params(**{"shear.speed": 0.2}),
             {"shear.speed": 0.2, "packing.seed": 3}, series, status="running",
             experiment="shear")
    out = analysis.analyse(tmp_path, experiment="shear", settle_steps=SH_SETTLE)
    rows = read_csv(out / "results.csv")
    cols = ["job_id", "shear.speed", "packing.seed", "mu_mean", "mu_sd", "dilation"]
    assert list(rows[0])[:len(cols)] == cols
    assert {"window", "status", "hash", "git_commit", "note"} <= set(rows[0])
    assert rows[0]["window"] == f"{SH_START + SH_RAMP + SH_SETTLE}-{SH_STEPS}"
    assert rows[0]["settings"] == f"settle_steps={SH_SETTLE}; window_steps=none"
    assert float(rows[2]["mu_mean"]) == pytest.approx(mus["job3"].mean(), rel=1e-12)
    assert rows[4]["status"] == "running" and rows[4]["mu_mean"] == ""
    assert rows[4]["note"] == f"not done: running at step {SH_STEPS // 2} of {SH_STEPS}"
    summary = read_csv(out / "summary.csv")
    assert [float(s["shear.speed"]) for s in summary] == [0.1, 0.2]
    assert [s["n"] for s in summary] == ["2", "2"] and summary[1]["n_jobs"] == "3"
    expected = np.mean([mus["job1"].mean(), mus["job2"].mean()])
    assert float(summary[0]["mu_mean_mean"]) == pytest.approx(expected, rel=1e-12)
    assert "dilation_mean" in summary[0]
    md = analysis.summary_table(out)
    assert "| shear.speed | n | mu_mean |" in md and "job5: not done: running" in md
    assert f"settle_steps = {SH_SETTLE} (arguments)" in md
    for name in ("mu_t", "mu_mean", "dilation"):
        assert png(out / f"{name}.png"), name
    assert not (out / "stress_strain.png").exists()
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))
