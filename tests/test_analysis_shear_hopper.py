"""dembatch.analysis on synthetic shear-cell and hopper jobs with known answers (no engine run)."""
from __future__ import annotations

import csv
import json
import math

import h5py
import numpy as np
import pytest

from dembatch import analysis

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_job(root, job_id, scenario, params, varied, series, attrs=None, status="done",
             experiment="exp"):
    """A job directory: spec.json, state.json and series.h5 (``series``: {name: (steps,
    values)}, ``attrs``: {name: {attr: value}})."""
    d = root / job_id
    d.mkdir(parents=True)
    total = int(params["time.steps"])
    spec = {"job_id": job_id, "experiment": experiment, "scenario": scenario, "params": params,
            "varied": varied, "hash": f"hash-{job_id}", "run": {"ranks": 1},
            "dembatch_version": "0.1.0", "git_commit": "abc123"}
    step = total if status == "done" else total // 2
    (d / "spec.json").write_text(json.dumps(spec))
    (d / "state.json").write_text(json.dumps({"status": status, "step": step,
                                              "total_steps": total}))
    with h5py.File(d / "series.h5", "w") as f:
        for name, (steps, values) in series.items():
            g = f.create_group(name)
            g.create_dataset("step", data=np.asarray(steps, dtype=np.int64))
            g.create_dataset("value", data=np.asarray(values, dtype=np.float64))
            for k, v in ((attrs or {}).get(name) or {}).items():
                g.attrs[k] = v
    return d


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _png(path):
    return path.read_bytes().startswith(PNG_MAGIC)


# --------------------------------------------------------------------------- shear cell

SH_DT, SH_EVERY, SH_STEPS = 1e-3, 100, 60000
SH_START, SH_RAMP, SH_SETTLE = 10000, 5000, 10000
SH_WIDTH, SH_HEIGHT, SH_SPEED = 4.0, 10.0, 0.125
DILATION_RATE = 2e-6          # top-wall rise per step after the shear start


def shear_params(**over):
    p = {"time.dt": SH_DT, "time.steps": SH_STEPS, "time.save_every": SH_EVERY,
         "shear.start_steps": SH_START, "shear.ramp_steps": SH_RAMP, "shear.speed": SH_SPEED,
         "cell.width": SH_WIDTH, "cell.height": SH_HEIGHT, "analysis.settle_steps": SH_SETTLE,
         "packing.seed": 1}
    p.update(over)
    return p


def shear_series(mu_steady=0.6, seed=0, steps_total=SH_STEPS):
    """mu(t): 0.02 before the shear start, a linear ramp to mu_steady, then mu_steady plus
    noise; unequal walls and a varying normal force; bottom x wrapped into [0, width)."""
    rng = np.random.default_rng(seed)
    steps = np.arange(0, steps_total + 1, SH_EVERY, dtype=np.int64)
    n = len(steps)
    ramp = np.clip((steps - SH_START) / SH_RAMP, 0.0, 1.0)
    mu = 0.02 + (mu_steady - 0.02) * ramp
    mu = mu + np.where(steps >= SH_START + SH_RAMP, 0.03 * rng.standard_normal(n), 0.0)
    fn = 1000.0 * (1.0 + 0.1 * np.sin(steps / 3000.0))
    force = np.zeros((n, 6))
    force[:, 1], force[:, 4] = 1.1 * fn, -0.9 * fn            # mean |Fy| = fn
    force[:, 0], force[:, 3] = 1.3 * mu * fn, -0.7 * mu * fn  # mean |Fx| = mu fn
    force[:, 2] = force[:, 5] = 5.0                           # z is ignored
    shear_t = np.clip(steps - SH_START, 0, None) * SH_DT
    x = 0.3 + SH_SPEED * shear_t                               # (ramp ignored: any path will do)
    pos = np.zeros((n, 6))
    pos[:, 0] = np.mod(x, SH_WIDTH)                            # periodic wraps
    pos[:, 3] = 1.7
    pos[:, 4] = SH_HEIGHT - 0.2 + DILATION_RATE * np.clip(steps - SH_START, 0, None)
    return {"wall_position": (steps, pos), "wall_force": (steps, force),
            "kinetic_energy": (steps, np.zeros((n, 1)))}, mu, x


def test_shear_metrics_known_answers(tmp_path):
    series, mu, x = shear_series()
    d = make_job(tmp_path, "sh1", "shearcell", shear_params(), {"packing.seed": 1}, series)
    row = analysis.analyse_job(d)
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
    row2 = analysis.analyse_job(d2)
    assert row2["status"] == "done" and row2["metrics"] is not None
    assert math.isnan(row2["metrics"]["mu_mean"]) and math.isnan(row2["metrics"]["dilation"])
    assert "no saved row in the steady window" in row2["note"]


def test_shear_default_settle_steps():
    p = shear_params()
    del p["analysis.settle_steps"]
    assert analysis.shear_window(p) == (SH_START + SH_RAMP + 10000, None)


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
    out = analysis.analyse(tmp_path, experiment="shear")
    rows = _read_csv(out / "results.csv")
    cols = ["job_id", "shear.speed", "packing.seed", "mu_mean", "mu_sd", "dilation"]
    assert list(rows[0])[:len(cols)] == cols
    assert {"window", "status", "hash", "git_commit", "note"} <= set(rows[0])
    assert rows[0]["window"] == f"{SH_START + SH_RAMP + SH_SETTLE}-{SH_STEPS}"
    assert float(rows[2]["mu_mean"]) == pytest.approx(mus["job3"].mean(), rel=1e-12)
    assert rows[4]["status"] == "running" and rows[4]["mu_mean"] == ""
    assert rows[4]["note"] == f"not done: running at step {SH_STEPS // 2} of {SH_STEPS}"
    summary = _read_csv(out / "summary.csv")
    assert [float(s["shear.speed"]) for s in summary] == [0.1, 0.2]
    assert [s["n"] for s in summary] == ["2", "2"] and summary[1]["n_jobs"] == "3"
    expected = np.mean([mus["job1"].mean(), mus["job2"].mean()])
    assert float(summary[0]["mu_mean_mean"]) == pytest.approx(expected, rel=1e-12)
    assert "dilation_mean" in summary[0]
    md = analysis.summary_table(out)
    assert "| shear.speed | n | mu_mean |" in md and "job5: not done: running" in md
    for name in ("mu_t", "mu_mean", "dilation"):
        assert _png(out / f"{name}.png"), name
    assert not (out / "stress_strain.png").exists()
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


# --------------------------------------------------------------------------- hopper

HP_DT, HP_EVERY, HP_STEPS = 1e-4, 100, 100000
T0, T1 = 1.0, 6.0               # linear discharge between T0 and T1, then nothing left
M_PARTICLE = 0.01


def hopper_params(**over):
    p = {"time.dt": HP_DT, "time.steps": HP_STEPS, "time.save_every": HP_EVERY,
         "outlet.size": 4.0, "packing.min_radius": 0.2, "packing.max_radius": 0.3,
         "gravity": 9.81, "symmetry": 4, "analysis.fit_start": 0.2, "analysis.fit_end": 0.8,
         "packing.seed": 1}
    p.update(over)
    return p


def hopper_series(rate, t0=T0, t1=T1):
    steps = np.arange(0, HP_STEPS + 1, HP_EVERY, dtype=np.int64)
    t = steps * HP_DT
    mass = np.clip(rate * (t - t0), 0.0, rate * (t1 - t0))
    return {"discharge": (steps, np.column_stack([np.floor(mass / M_PARTICLE), mass]))}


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
    # a different fit window from the params
    d2 = make_job(tmp_path, "h2", "hopper", hopper_params(**{"analysis.fit_start": 0.1,
                                                             "analysis.fit_end": 0.5}),
                  {}, hopper_series(rate))
    m2 = analysis.analyse_job(d2)["metrics"]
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
    rows = _read_csv(out / "results.csv")
    cols = ["job_id", "outlet.size", "packing.seed", "discharge_rate", "t50", "t90"]
    assert list(rows[0])[:len(cols)] == cols
    for r, D in zip(rows, sizes):
        W = C * 1500.0 * math.sqrt(9.81) * (D - k * 0.5) ** 2.5
        assert float(r["discharge_rate"]) == pytest.approx(W / 4, rel=1e-9)   # quarter model
        # initial mass (attrs) = twice the discharged mass: t50 at the end of the outflow
        assert float(r["t50"]) == pytest.approx(T1, rel=1e-9) and r["t90"] == "nan"
        assert float(r["symmetry"]) == 4 and r["window"] == "0.2-0.8"
        assert float(r["bulk_density"]) == pytest.approx(1500.0)
    bev = _read_csv(out / "beverloo.csv")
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
        assert _png(out / f"{name}.png"), name
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


def test_beverloo_needs_three_done_sizes(tmp_path):
    beverloo_sweep(tmp_path, 0.58, 1.5, (3.0, 4.0, 5.0),
                   status={5.0: "running"})
    out = analysis.analyse(tmp_path, experiment="hopper")
    rows = _read_csv(out / "results.csv")
    assert rows[2]["status"] == "running" and rows[2]["discharge_rate"] == ""
    assert rows[2]["note"].startswith("not done: running")
    assert "not fitted (only 2 outlet size(s)" in analysis.summary_table(out)
    bev = _read_csv(out / "beverloo.csv")
    assert len(bev) == 2 and bev[0]["C"] == "nan"
    assert _png(out / "beverloo.png")


# --------------------------------------------------------------------------- dispatch

def test_mixed_scenarios_raise(tmp_path):
    series, _, _ = shear_series()
    make_job(tmp_path, "a1", "shearcell", shear_params(), {}, series)
    make_job(tmp_path, "a2", "hopper", hopper_params(), {}, hopper_series(1.0))
    with pytest.raises(ValueError, match="several scenarios"):
        analysis.analyse(tmp_path, job_ids=["a1", "a2"])
    out = analysis.analyse(tmp_path, job_ids=["a2"], out_dir=tmp_path / "only_hopper")
    assert "discharge_rate" in _read_csv(out / "results.csv")[0]
    assert not (out / "beverloo.csv").exists()          # outlet.size not swept
