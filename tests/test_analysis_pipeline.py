"""dembatch.analysis.pipeline and `dembatch analyse`: dispatch by scenario, where analysis
settings come from (arguments > the experiment's [analysis] > old jobs' analysis.* parameters >
defaults), what is recorded of them, the command-line options, and that analysis settings never
make new jobs."""
from __future__ import annotations

import json

import pytest
from analysis_jobs import (
    SH_RAMP,
    SH_START,
    SH_STEPS,
    hopper_params,
    hopper_series,
    make_job,
    read_csv,
    shear_params,
    shear_series,
)
from click.testing import CliRunner

from dembatch import analysis
from dembatch.cli import main
from dembatch.experiment import ExperimentError
from jobs.jobdir import JobRoot, legacy_hash, param_hash

FIRST = SH_START + SH_RAMP      # the steady window starts at FIRST + settle_steps


def shear_experiment(tmp_path, analysis_table="", name="shear"):
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    (d / "experiment.toml").write_text(
        f'[experiment]\nname = "{name}"\nscenario = "shearcell"\n{analysis_table}')
    return d


def shear_job(root, job_id, experiment_dir=None, name="shear", **params):
    series, _, _ = shear_series()
    return make_job(root, job_id, "shearcell", shear_params(**params),
                    {"packing.seed": int(job_id[3:])}, series, experiment=name,
                    experiment_dir=experiment_dir)


# --------------------------------------------------------------------------- dispatch

def test_mixed_scenarios_raise(tmp_path):
    series, _, _ = shear_series()
    make_job(tmp_path, "job1", "shearcell", shear_params(), {}, series)
    make_job(tmp_path, "job2", "hopper", hopper_params(), {}, hopper_series(1.0))
    with pytest.raises(ValueError, match="several scenarios"):
        analysis.analyse(tmp_path, job_ids=["job1", "job2"])
    out = analysis.analyse(tmp_path, job_ids=["job2"], out_dir=tmp_path / "only_hopper")
    assert "discharge_rate" in read_csv(out / "results.csv")[0]
    assert not (out / "beverloo.csv").exists()          # outlet.size not swept


def test_every_scenario_of_the_engine_has_an_analysis():
    from engine.scenarios import SCENARIOS
    assert set(SCENARIOS) <= set(analysis.ANALYSES)
    for a in analysis.ANALYSES.values():
        assert set(a.plotted) <= set(a.columns) and set(a.summary) <= set(a.columns)


# --------------------------------------------------------------------------- precedence

def test_settings_precedence(tmp_path):
    root = tmp_path / "jobs"
    old = {"analysis.settle_steps": 20000}                 # a job of an older version
    gone = tmp_path / "moved_away"                         # its experiment dir is gone
    job = shear_job(root, "job1", gone, **old)
    row = analysis.analyse_job(job)
    assert row["settings"]["settle_steps"] == {
        "value": 20000, "source": "old job parameter analysis.settle_steps"}
    assert row["metrics"]["window"] == (FIRST + 20000, SH_STEPS)

    plain = shear_job(root, "job2", gone)                  # no old parameter: the default
    row = analysis.analyse_job(plain)
    assert row["settings"]["settle_steps"] == {"value": 10000, "source": "default"}

    # the experiment's [analysis] table beats the old parameter ...
    exp = shear_experiment(tmp_path, "[analysis]\nsettle_steps = 15000\n")
    job3 = shear_job(root, "job3", exp, **old)
    row = analysis.analyse_job(job3)
    assert row["settings"]["settle_steps"] == {
        "value": 15000, "source": f"{exp.resolve() / 'experiment.toml'} [analysis]"}
    assert row["metrics"]["window"] == (FIRST + 15000, SH_STEPS)
    # ... and arguments beat both; window_steps beats settle_steps
    row = analysis.analyse_job(job3, settle_steps=12000)
    assert row["settings"]["settle_steps"] == {"value": 12000, "source": "arguments"}
    assert row["metrics"]["window"] == (FIRST + 12000, SH_STEPS)
    row = analysis.analyse_job(job3, window_steps=[30000, "end"])
    assert row["metrics"]["window"] == (30000, SH_STEPS)
    # an experiment file given explicitly applies instead of the job's own
    other = shear_experiment(tmp_path, "[analysis]\nsettle_steps = 5000\n", name="other")
    row = analysis.analyse_job(job3, experiment_file=other)
    assert row["settings"]["settle_steps"]["value"] == 5000


def test_hopper_old_fit_parameters(tmp_path):
    d = make_job(tmp_path, "job1", "hopper", hopper_params(**{"analysis.fit_start": 0.1}), {},
                 hopper_series(2.0))
    row = analysis.analyse_job(d)
    assert row["settings"]["fit_window"] == {
        "value": (0.1, 0.8), "source": "old job parameter analysis.fit_start"}
    assert row["provenance"]["window"] == (0.1, 0.8)
    assert analysis.analyse_job(d, fit_window=[0.3, 0.6])["metrics"]["window"] == (0.3, 0.6)


def test_settings_are_recorded(tmp_path):
    root = tmp_path / "jobs"
    exp = shear_experiment(tmp_path, "[analysis]\nsettle_steps = 15000\n")
    shear_job(root, "job1", exp)
    shear_job(root, "job2", exp)
    out = analysis.analyse(root, experiment="shear")
    rows = read_csv(out / "results.csv")
    assert [r["settings"] for r in rows] == ["settle_steps=15000; window_steps=none"] * 2
    assert [r["window"] for r in rows] == [f"{FIRST + 15000}-{SH_STEPS}"] * 2
    rec = json.loads((out / "analysis.json").read_text())
    toml = str(exp.resolve() / "experiment.toml")
    assert rec["scenario"] == "shearcell" and rec["jobs"] == ["job1", "job2"]
    assert rec["settings"] == {"settle_steps": {"value": 15000, "source": f"{toml} [analysis]"},
                               "window_steps": {"value": None, "source": "default"}}
    assert rec["experiment_files"] == {toml: "read"}
    md = analysis.summary_table(out)
    assert (f"Analysis settings (analysis.json): settle_steps = 15000 ({toml} [analysis]); "
            "window_steps = none (default).") in md
    # jobs that differ: each value with its jobs
    shear_job(root, "job3", tmp_path / "gone", **{"analysis.settle_steps": 20000})
    out = analysis.analyse(root, job_ids=["job1", "job3"])
    rec = json.loads((out / "analysis.json").read_text())
    varies = rec["settings"]["settle_steps"]["varies"]
    assert [(v["value"], v["jobs"]) for v in varies] == [(15000, ["job1"]), (20000, ["job3"])]
    assert rec["experiment_files"][str(tmp_path / "gone" / "experiment.toml")] == "not found"


def test_bad_settings_are_one_line_errors(tmp_path):
    root = tmp_path / "jobs"
    exp = shear_experiment(tmp_path, "[analysis]\nsettle_steps = -3\n")
    shear_job(root, "job1", exp)
    with pytest.raises(ExperimentError) as info:
        analysis.analyse(root, experiment="shear")
    msg = str(info.value)
    assert msg.startswith(f"{exp / 'experiment.toml'}: analysis.settle_steps: must be an "
                          "integer >= 0"), msg
    assert not (root / "analysis").exists()
    (exp / "experiment.toml").write_text('[experiment]\nscenario = "shearcell"\n[analysis]\n'
                                         "settle = 3\n")
    with pytest.raises(ExperimentError, match=r"analysis\.settle: unknown analysis setting"
                                              r".*did you mean 'settle_steps'"):
        analysis.analyse(root, experiment="shear")
    with pytest.raises(ValueError, match="unknown analysis setting 'window' for scenario "
                                         "'shearcell'"):
        analysis.analyse_job(root / "job1", window=(0.1, 0.5))
    with pytest.raises(ValueError, match=r"window_steps must be \[first, last\]"):
        analysis.analyse(root, job_ids=["job1"], window_steps=(5, 5),
                         experiment_file=shear_experiment(tmp_path, name="fine"))


# --------------------------------------------------------------------------- the command line

def _cli(*args):
    return CliRunner().invoke(main, list(map(str, args)))


def test_cli_options_and_experiment_target(tmp_path):
    root = tmp_path / "jobs"
    exp = shear_experiment(tmp_path, "[analysis]\nsettle_steps = 15000\n")
    shear_job(root, "job1", exp, **{"analysis.settle_steps": 20000})
    r = _cli("analyse", "shear", "--root", root)
    assert r.exit_code == 0, r.output
    assert read_csv(root / "analysis/shear/results.csv")[0]["window"] == \
        f"{FIRST + 15000}-{SH_STEPS}"
    r = _cli("analyse", "shear", "--settle", 12000, "--root", root)
    assert r.exit_code == 0, r.output
    assert "settle_steps = 12000 (command line --settle)" in r.output
    r = _cli("analyse", "job1", "--window-steps", "30000,40000", "--root", root)
    assert r.exit_code == 0, r.output
    assert read_csv(root / "analysis/shear/results.csv")[0]["window"] == "30000-40000"
    # an experiment directory as the target: its [analysis] table applies
    other = shear_experiment(tmp_path, "[analysis]\nsettle_steps = 5000\n", name="copy")
    (other / "experiment.toml").write_text((other / "experiment.toml").read_text().replace(
        'name = "copy"', 'name = "shear"'))
    r = _cli("analyse", other, "--root", root)
    assert r.exit_code == 0, r.output
    rec = json.loads((root / "analysis/shear/analysis.json").read_text())
    assert rec["settings"]["settle_steps"]["value"] == 5000


@pytest.mark.parametrize("args, message", [
    (["--settle", "-5"], "error: --settle must be an integer >= 0"),
    (["--settle", "many"], "error: --settle must be an integer >= 0"),
    (["--window-steps", "9,3"], r"error: --window-steps must be \[first, last\] steps"),
    (["--window", "0.1,0.5"], "error: --window is a setting of ucs analyses; the jobs "
                              "analysed here are of shearcell"),
])
def test_cli_bad_options_exit_2(tmp_path, args, message):
    import re
    root = tmp_path / "jobs"
    shear_job(root, "job1", shear_experiment(tmp_path))
    r = _cli("analyse", "shear", *args, "--root", root)
    assert r.exit_code == 2, r.output
    assert len(r.stderr.strip().splitlines()) == 1 and re.match(message, r.stderr), r.stderr
    assert not (root / "analysis").exists()


def test_cli_bad_experiment_table_exit_2(tmp_path):
    root = tmp_path / "jobs"
    exp = shear_experiment(tmp_path, "[analysis]\nwindow_steps = [10]\n")
    shear_job(root, "job1", exp)
    for target in ("shear", str(exp)):
        r = _cli("analyse", target, "--root", root)
        assert r.exit_code == 2, r.output
        assert r.stderr.startswith(f"error: {exp / 'experiment.toml'}: analysis.window_steps: "
                                   "must be [first, last]"), r.stderr
        assert len(r.stderr.strip().splitlines()) == 1


# --------------------------------------------------------------------------- job identity

TINY = """
[experiment]
name = "tiny"
scenario = "shearcell"

[parameters]
"time.steps" = 2000

[sweep]
"servo.normal_force" = [500.0, 1000.0]
"""


def test_changing_the_analysis_table_makes_no_new_job(tmp_path):
    root = tmp_path / "jobs"
    exp = tmp_path / "tiny"
    exp.mkdir()
    (exp / "experiment.toml").write_text(TINY + "[analysis]\nsettle_steps = 100\n")
    r = _cli("submit", exp, "--scheduler", "none", "--root", root)
    assert r.exit_code == 0, r.output
    assert "new jobs: job1, job2" in r.output
    specs = [(root / j / "spec.json").read_text() for j in ("job1", "job2")]
    assert not any("analysis" in json.loads(s)["params"] for s in specs)
    for table in ("[analysis]\nsettle_steps = 900\nwindow_steps = [10, 20]\n", ""):
        (exp / "experiment.toml").write_text(TINY + table)
        r = _cli("submit", exp, "--scheduler", "none", "--root", root)
        assert r.exit_code == 0, r.output
        assert "new jobs: none; already there: 2" in r.output
    assert sorted(p.name for p in root.iterdir() if p.name.startswith("job")) == ["job1", "job2"]
    assert [(root / j / "spec.json").read_text() for j in ("job1", "job2")] == specs


def test_jobs_of_an_older_version_are_found_again(tmp_path):
    """A job made when analysis.settle_steps was a job parameter is the same job as the
    point without it."""
    root = JobRoot(tmp_path / "jobs")
    from engine.scenarios import resolve
    params = resolve("shearcell", {"time.steps": 2000})
    old_params = dict(params, **{"analysis.settle_steps": 25000})
    old = {"experiment": "tiny", "scenario": "shearcell", "params": old_params, "varied": {},
           "hash": param_hash("shearcell", old_params), "run": {}}
    (job,), _ = root.create([old])
    assert legacy_hash(job.spec) == param_hash("shearcell", params) != old["hash"]
    new = dict(old, params=params, hash=param_hash("shearcell", params))
    created, existing = root.create([new])
    assert created == [] and [j.id for j in existing] == ["job1"]
    assert legacy_hash(new) is None
