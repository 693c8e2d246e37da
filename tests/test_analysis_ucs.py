"""dembatch.analysis.ucs on synthetic UCS jobs with known answers (no engine run)."""
from __future__ import annotations

import csv
import json
import math

import h5py
import numpy as np
import pytest

from dembatch import analysis

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
WIDTH, HEIGHT, DEPTH = 10.0, 20.0, 8.0
AREA = WIDTH * DEPTH
SAVE_EVERY = 10
N_PRE = 60        # rows up to and including the peak
N_POST = 40       # rows after the peak
B0 = 1000         # initial bonds


def synthetic_curve(E0, eps_peak):
    """Strain rows: linear stress E0*strain up to the peak (row N_PRE-1), then a steeper drop
    that passes back through the fit window (must not be used for the fit)."""
    strain = np.linspace(0.0, eps_peak, N_PRE)
    post = eps_peak + np.linspace(0.0, 0.5 * eps_peak, N_POST + 1)[1:]
    ucs = E0 * eps_peak
    post_stress = ucs - 3.0 * E0 * (post - eps_peak)
    strain = np.concatenate([strain, post])
    stress = np.concatenate([E0 * strain[:N_PRE], np.maximum(post_stress, 0.02 * ucs)])
    return strain, stress


def bond_counts():
    """Bonds left: intact for 40 rows, 1 lost per row to the peak, 5 per row after it."""
    b = np.full(N_PRE + N_POST, float(B0))
    for i in range(1, N_PRE + N_POST):
        lost = 0 if i < 40 else (1 if i < N_PRE else 5)
        b[i] = b[i - 1] - lost
    return b


def write_series(path, strain, stress, bonds, y0_bottom=0.25):
    n = len(strain)
    steps = np.arange(n, dtype=np.int64) * SAVE_EVERY
    height0 = HEIGHT - 0.5          # initial wall separation differs from sample.height
    sep = height0 * (1.0 - strain)
    shift = 0.5 * (height0 - sep)    # both walls move towards the middle
    pos = np.zeros((n, 6))
    pos[:, 1] = y0_bottom + shift
    pos[:, 4] = y0_bottom + shift + sep
    force = np.zeros((n, 6))
    # unequal walls: the mean of the two normal forces is stress * area
    force[:, 1] = 1.2 * stress * AREA
    force[:, 4] = -0.8 * stress * AREA
    force[:, 0] = 0.3                  # tangential components are ignored
    with h5py.File(path, "w") as f:
        for name, value in (("wall_position", pos), ("wall_force", force),
                            ("bond_count", bonds.reshape(-1, 1)),
                            ("kinetic_energy", np.zeros((n, 1))),
                            ("bond_potential_energy", np.zeros((n, 1)))):
            g = f.create_group(name)
            g.create_dataset("step", data=steps)
            g.create_dataset("value", data=value)


def make_job(root, job_id, cohesion=50.0, seed=1, E0=2.0e4, eps_peak=0.01, status="done",
             experiment="ucs_sweep", curve=None, bonds=None):
    d = root / job_id
    d.mkdir(parents=True)
    total = (N_PRE + N_POST - 1) * SAVE_EVERY
    params = {"sample.width": WIDTH, "sample.height": HEIGHT, "sample.depth": DEPTH,
              "time.dt": 1e-6, "time.save_every": SAVE_EVERY, "time.steps": total,
              "bond.cohesion": cohesion, "packing.seed": seed}
    spec = {"job_id": job_id, "experiment": experiment, "scenario": "ucs", "params": params,
            "varied": {"bond.cohesion": cohesion, "packing.seed": seed},
            "hash": f"hash-{job_id}", "run": {"ranks": 1, "checkpoint_every": 5000},
            "dembatch_version": "0.1.0", "git_commit": "abc123",
            "created": "2024-01-01T00:00:00"}
    step = total if status == "done" else total // 3
    state = {"status": status, "step": step, "total_steps": total}
    (d / "spec.json").write_text(json.dumps(spec))
    (d / "state.json").write_text(json.dumps(state))
    strain, stress = curve if curve is not None else synthetic_curve(E0, eps_peak)
    write_series(d / "series.h5", strain, stress, bonds if bonds is not None else bond_counts())
    return d


def expected_fractions():
    b = bond_counts()
    return (B0 - b[N_PRE - 1]) / B0, (B0 - b[-1]) / B0


# --------------------------------------------------------------------------- curve and metrics

def test_ucs_curve_formulas(tmp_path):
    d = make_job(tmp_path, "job1")
    strain_in, stress_in = synthetic_curve(2.0e4, 0.01)
    params = json.loads((d / "spec.json").read_text())["params"]
    strain, stress, steps = analysis.ucs_curve(d / "series.h5", params)
    np.testing.assert_allclose(strain, strain_in, rtol=0, atol=1e-12)
    np.testing.assert_allclose(stress, stress_in, rtol=1e-12)
    assert steps.dtype == np.int64
    assert list(steps[:3]) == [0, SAVE_EVERY, 2 * SAVE_EVERY]
    assert strain[0] == 0.0            # height0 is the first row's wall separation


def test_metrics_known_answers(tmp_path):
    E0, eps_peak = 2.0e4, 0.01
    row = analysis.analyse_job(make_job(tmp_path, "job1", E0=E0, eps_peak=eps_peak))
    m = row["metrics"]
    # no snapshots.h5 (a synthetic job): no fragments, and a note saying how to get them
    assert row["status"] == "done" and "snapshot_every" in row["note"]
    assert m["n_fragments"] is None and m["largest_fragment_fraction"] is None
    assert m["youngs_modulus"] == pytest.approx(E0, rel=1e-9)
    assert m["ucs"] == pytest.approx(E0 * eps_peak, rel=1e-12)
    assert m["strain_at_peak"] == pytest.approx(eps_peak, rel=1e-12)
    at_peak, end = expected_fractions()
    assert m["bonds_broken_at_peak"] == pytest.approx(at_peak, rel=1e-12)
    assert m["bonds_broken_end"] == pytest.approx(end, rel=1e-12)
    assert 0 < m["bonds_broken_at_peak"] < m["bonds_broken_end"] < 1
    assert m["window"] == (0.1, 0.5)
    # pre-peak rows with stress in [0.1, 0.5] x UCS only
    frac = np.linspace(0, 1, N_PRE)
    assert m["youngs_modulus_points"] == int(np.sum((frac >= 0.1) & (frac <= 0.5)))
    prov = row["provenance"]
    assert prov["window"] == (0.1, 0.5)
    assert prov["ranks"] == 1 and prov["git_commit"] == "abc123"
    assert prov["dembatch_version"] == "0.1.0"
    assert prov["steps"] == prov["total_steps"]
    assert row["varied"] == {"bond.cohesion": 50.0, "packing.seed": 1}
    assert row["hash"] == "hash-job1"


def test_window_is_used_and_recorded(tmp_path):
    # modulus on a curve that is linear below 0.3 x UCS and softer above
    strain = np.linspace(0, 1e-2, 101)
    stress = np.where(strain < 3e-3, 1e4 * strain, 30.0 + 5e3 * (strain - 3e-3))
    m_low = analysis.ucs_metrics(strain, stress, np.full(101, 10.0), window=(0.05, 0.25))
    m_high = analysis.ucs_metrics(strain, stress, np.full(101, 10.0), window=(0.5, 0.9))
    assert m_low["youngs_modulus"] == pytest.approx(1e4, rel=1e-9)
    assert m_high["youngs_modulus"] == pytest.approx(5e3, rel=1e-9)
    assert m_low["window"] == (0.05, 0.25) and m_high["window"] == (0.5, 0.9)
    assert m_low["bonds_broken_end"] == 0.0
    row = analysis.analyse_job(make_job(tmp_path, "job1"), window=(0.2, 0.6))
    assert row["metrics"]["window"] == (0.2, 0.6)
    assert row["provenance"]["window"] == (0.2, 0.6)
    with pytest.raises(ValueError, match="window"):
        analysis.ucs_metrics(strain, stress, np.ones(101), window=(0.5, 0.2))


def test_too_few_points_gives_nan_with_reason(tmp_path):
    strain = np.array([0.0, 0.001, 0.004, 0.006, 0.008, 0.01])
    stress = np.array([0.0, 5.0, 40.0, 60.0, 80.0, 100.0])   # window [10, 50]: only 40
    m = analysis.ucs_metrics(strain, stress, np.full(6, 7.0))
    assert math.isnan(m["youngs_modulus"])
    assert m["youngs_modulus_points"] == 1
    assert "only 1" in m["youngs_modulus_reason"] and "need >= 3" in m["youngs_modulus_reason"]
    assert m["ucs"] == 100.0 and m["strain_at_peak"] == 0.01
    # and through a job: still done, metrics present, the reason in the note
    row = analysis.analyse_job(make_job(tmp_path, "coarse", curve=(strain, stress),
                                        bonds=np.full(6, 7.0)))
    assert row["status"] == "done"
    assert math.isnan(row["metrics"]["youngs_modulus"])
    assert "need >= 3" in row["note"]


def test_no_bonds_gives_nan_fractions():
    m = analysis.ucs_metrics([0, 1e-3, 2e-3, 3e-3], [0, 1, 2, 3], [0, 0, 0, 0])
    assert math.isnan(m["bonds_broken_at_peak"]) and math.isnan(m["bonds_broken_end"])
    assert m["bonds_reason"]


def test_running_job_is_not_done(tmp_path):
    row = analysis.analyse_job(make_job(tmp_path, "job2", status="running"))
    assert row["status"] == "running"
    assert row["metrics"] is None and row["curve"] is None
    total = (N_PRE + N_POST - 1) * SAVE_EVERY
    assert row["note"] == f"not done: running at step {total // 3} of {total}"


# --------------------------------------------------------------------------- experiment

def _sweep(root):
    E = {50.0: 2.0e4, 100.0: 3.0e4}
    peaks = {(50.0, 1): 0.010, (50.0, 2): 0.012, (100.0, 1): 0.011, (100.0, 2): 0.013}
    n = 0
    for coh in (50.0, 100.0):
        for seed in (1, 2):
            n += 1
            make_job(root, f"job{n}", cohesion=coh, seed=seed, E0=E[coh] * (1 + 0.1 * seed),
                     eps_peak=peaks[(coh, seed)])
    make_job(root, "job9", experiment="other")   # another experiment: left out
    return E, peaks


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_analyse_experiment_writes_everything(tmp_path):
    E, peaks = _sweep(tmp_path)
    out = analysis.analyse(tmp_path, experiment="ucs_sweep")
    assert out == tmp_path / "analysis" / "ucs_sweep"

    rows = _read_csv(out / "results.csv")
    assert [r["job_id"] for r in rows] == ["job1", "job2", "job3", "job4"]
    expected_cols = ["job_id", "bond.cohesion", "packing.seed", "ucs", "youngs_modulus",
                     "strain_at_peak", "bonds_broken_at_peak", "bonds_broken_end",
                     "n_fragments", "largest_fragment_fraction", "status",
                     "hash", "dembatch_version", "git_commit", "steps", "ranks", "window",
                     "settings", "note"]
    assert list(rows[0])[:len(expected_cols)] == expected_cols
    r3 = rows[2]
    assert float(r3["bond.cohesion"]) == 100.0 and r3["packing.seed"] == "1"
    assert float(r3["youngs_modulus"]) == pytest.approx(3.0e4 * 1.1, rel=1e-9)
    assert float(r3["ucs"]) == pytest.approx(3.0e4 * 1.1 * 0.011, rel=1e-12)
    assert r3["status"] == "done" and r3["hash"] == "hash-job3" and r3["window"] == "0.1-0.5"
    assert r3["ranks"] == "1" and r3["git_commit"] == "abc123"
    assert r3["settings"] == "window=[0.1, 0.5]"
    assert r3["n_fragments"] == "" and r3["largest_fragment_fraction"] == ""
    assert "snapshot_every" in r3["note"]

    summary = _read_csv(out / "summary.csv")
    assert len(summary) == 2
    assert [float(s["bond.cohesion"]) for s in summary] == [50.0, 100.0]
    assert "packing.seed" not in summary[0]
    for s, coh in zip(summary, (50.0, 100.0)):
        assert s["n"] == "2"
        ucs = [E[coh] * (1 + 0.1 * seed) * peaks[(coh, seed)] for seed in (1, 2)]
        assert float(s["ucs_mean"]) == pytest.approx(np.mean(ucs), rel=1e-12)
        assert float(s["ucs_sd"]) == pytest.approx(np.std(ucs, ddof=1), rel=1e-9)
        mods = [E[coh] * 1.1, E[coh] * 1.2]
        assert float(s["youngs_modulus_mean"]) == pytest.approx(np.mean(mods), rel=1e-9)
        assert float(s["youngs_modulus_sd"]) == pytest.approx(np.std(mods, ddof=1), rel=1e-6)

    md = (out / "summary.md").read_text()
    assert md == analysis.summary_table(out)
    assert "| bond.cohesion | n |" in md
    assert md.count("| 2/2 |") == 2

    for name in ("stress_strain", "ucs", "youngs_modulus", "strain_at_peak",
                 "bonds_broken_at_peak"):
        data = (out / f"{name}.png").read_bytes()
        assert data.startswith(PNG_MAGIC), name
    assert not list(out.glob("*.tmp")) and not list(out.glob(".*"))


def test_analyse_with_unfinished_job(tmp_path):
    make_job(tmp_path, "job1", cohesion=50.0, seed=1)
    make_job(tmp_path, "job2", cohesion=50.0, seed=2, status="interrupted")
    out = analysis.analyse(tmp_path, experiment="ucs_sweep")
    rows = _read_csv(out / "results.csv")
    assert rows[1]["status"] == "interrupted"
    assert rows[1]["ucs"] == "" and rows[1]["youngs_modulus"] == ""
    assert rows[1]["note"].startswith("not done: interrupted at step")
    s = _read_csv(out / "summary.csv")
    assert len(s) == 1 and s[0]["n"] == "1" and s[0]["n_jobs"] == "2"
    assert s[0]["ucs_sd"] == "nan"
    assert "job2: not done: interrupted" in analysis.summary_table(out)


def test_analyse_job_ids_seed_only_and_out_dir(tmp_path):
    for seed in (1, 2, 3):
        d = make_job(tmp_path, f"job{seed}", seed=seed, experiment="seeds")
        spec = json.loads((d / "spec.json").read_text())
        spec["varied"] = {"packing.seed": seed}
        (d / "spec.json").write_text(json.dumps(spec))
    out = analysis.analyse(tmp_path, job_ids=["job1", "job3"], out_dir=tmp_path / "custom")
    assert out == tmp_path / "custom"
    rows = _read_csv(out / "results.csv")
    assert [r["job_id"] for r in rows] == ["job1", "job3"]
    assert "bond.cohesion" not in rows[0]
    summary = _read_csv(out / "summary.csv")
    assert len(summary) == 1 and summary[0]["n"] == "2"
    assert (out / "ucs.png").read_bytes().startswith(PNG_MAGIC)
    with pytest.raises(FileNotFoundError):
        analysis.analyse(tmp_path, job_ids=["nope"])
    with pytest.raises(FileNotFoundError):
        analysis.analyse(tmp_path, experiment="missing")
