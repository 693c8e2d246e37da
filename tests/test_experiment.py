"""experiment.toml: expansion into points, hashes, and one-line errors naming file and key."""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from dembatch.experiment import (
    Experiment,
    ExperimentError,
    load_experiment,
    param_hash,
    parse_slurm_time,
)
from engine.scenarios import resolve

SHIPPED = Path(__file__).resolve().parents[1] / "experiments" / "ucs_sweep" / "experiment.toml"

VALID = """
[experiment]
name = "ucs_sweep"
scenario = "ucs"
description = "cohesion sweep"

[parameters]
"time.steps" = 20000
[parameters.bond]
youngs_modulus = 2e5

[sweep]
"bond.cohesion" = [50.0, 100.0]
"walls.speed" = [0.1, 0.2, 0.3]
seeds = [1, 2]

[run]
ranks = 2
checkpoint_every = 5000
max_parallel = 3
[run.slurm]
time = "00:30:00"
partition = "short"
account = "geo"
signal_seconds = 60
array_limit = 4
"""

HEAD = '[experiment]\nscenario = "ucs"\n'


def write(tmp_path: Path, text: str, dirname: str = "exp") -> Path:
    d = tmp_path / dirname
    d.mkdir(exist_ok=True)
    (d / "experiment.toml").write_text(text)
    return d


def bad(tmp_path: Path, text: str, key: str, what: str = "") -> ExperimentError:
    """Loading fails with one line naming the file and the key (and matching ``what``)."""
    d = write(tmp_path, text)
    before = sorted(p.name for p in d.iterdir())
    with pytest.raises(ExperimentError) as info:
        load_experiment(d)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(f"{d / 'experiment.toml'}: "), msg
    assert f": {key}: " in msg, msg
    assert re.search(what, msg), msg
    assert sorted(p.name for p in d.iterdir()) == before  # nothing written
    return info.value


# ----------------------------------------------------------------------------- valid files
def test_valid_experiment_expands_to_points(tmp_path):
    d = write(tmp_path, VALID)
    exp = load_experiment(d)
    assert isinstance(exp, Experiment)
    assert exp.name == "ucs_sweep" and exp.scenario == "ucs"
    assert exp.description == "cohesion sweep"
    assert exp.directory == d.resolve()
    assert exp.overrides == {"time.steps": 20000, "bond.youngs_modulus": 2e5}
    assert list(exp.sweep) == ["bond.cohesion", "walls.speed", "packing.seed"]
    assert exp.sweep["packing.seed"] == [1, 2]
    assert len(exp.points) == len(exp.varied) == 12
    # file order, itertools.product order, seeds last
    assert exp.varied[0] == {"bond.cohesion": 50.0, "walls.speed": 0.1, "packing.seed": 1}
    assert exp.varied[1] == {"bond.cohesion": 50.0, "walls.speed": 0.1, "packing.seed": 2}
    assert exp.varied[2] == {"bond.cohesion": 50.0, "walls.speed": 0.2, "packing.seed": 1}
    assert exp.varied[-1] == {"bond.cohesion": 100.0, "walls.speed": 0.3, "packing.seed": 2}
    for p, v in zip(exp.points, exp.varied):
        assert p == resolve("ucs", {**exp.overrides, **v})
        assert p["time.steps"] == 20000 and p["bond.youngs_modulus"] == 2e5
        assert isinstance(p["packing.seed"], int) and isinstance(p["bond.cohesion"], float)
    assert exp.run == {"ranks": 2, "checkpoint_every": 5000, "max_parallel": 3,
                       "slurm": {"time": "00:30:00", "time_seconds": 1800,
                                 "partition": "short", "account": "geo",
                                 "signal_seconds": 60, "array_limit": 4, "mpi": "pmi2"}}
    assert exp.run_settings(0)["checkpoint_every"] == 5000
    hashes = exp.hashes()
    assert len(set(hashes)) == 12 and all(re.fullmatch(r"[0-9a-f]{16}", h) for h in hashes)


def test_load_by_file_and_directory_agree(tmp_path):
    d = write(tmp_path, VALID)
    a, b = load_experiment(d), load_experiment(d / "experiment.toml")
    assert a == b
    assert a.path == (d / "experiment.toml").resolve()
    assert load_experiment(str(d)) == a


def test_param_hash_stable_and_sensitive():
    p = resolve("ucs", {"bond.cohesion": 50.0})
    h = param_hash("ucs", p)
    assert h == param_hash("ucs", dict(p)) == param_hash("ucs", resolve("ucs", {"bond.cohesion":
                                                                              50.0}))
    assert h == param_hash("ucs", dict(reversed(list(p.items()))))  # key order irrelevant
    assert param_hash("ucs", {**p, "bond.cohesion": 50.000001}) != h
    assert param_hash("ucs", {**p, "packing.seed": 1}) != h
    assert param_hash("other", p) != h
    assert len(h) == 16


def test_hash_known_value():
    # pinned so that a change of the recipe (which would orphan existing jobs) is noticed
    import hashlib
    import json
    p = {"b": 1.0, "a": 2}
    text = json.dumps({"scenario": "ucs", "params": p}, sort_keys=True)
    assert param_hash("ucs", p) == hashlib.sha256(text.encode()).hexdigest()[:16]
    assert param_hash("ucs", p) == param_hash("ucs", {"a": 2, "b": 1.0})


def test_minimal_file_defaults(tmp_path):
    d = write(tmp_path, HEAD, dirname="my_exp")
    exp = load_experiment(d)
    assert exp.name == "my_exp" and exp.description == ""
    assert exp.overrides == {} and exp.sweep == {}
    assert exp.points == [resolve("ucs", {})] and exp.varied == [{}]
    steps = exp.points[0]["time.steps"]
    assert exp.run == {"ranks": 1, "checkpoint_every": max(1, steps // 10),
                       "max_parallel": os.cpu_count() or 1,
                       "slurm": {"time": "01:00:00", "time_seconds": 3600, "partition": "",
                                 "account": "", "signal_seconds": 120, "array_limit": 0,
                                 "mpi": "pmi2"}}


def test_replicates_and_checkpoint_default_per_point(tmp_path):
    d = write(tmp_path, HEAD + '[sweep]\n"time.steps" = [1000, 5]\nreplicates = 3\n')
    exp = load_experiment(d)
    assert exp.sweep == {"time.steps": [1000, 5], "packing.seed": [0, 1, 2]}
    assert [v["packing.seed"] for v in exp.varied] == [0, 1, 2, 0, 1, 2]
    assert exp.run["checkpoint_every"] is None  # differs between points
    assert exp.run_settings(0)["checkpoint_every"] == 100
    assert exp.run_settings(3)["checkpoint_every"] == 1
    assert exp.run["slurm"] is not exp.run_settings(0)["slurm"]


def test_nested_sweep_tables_ints_as_floats_and_minutes(tmp_path):
    d = write(tmp_path, HEAD + '[parameters]\n"bond.cohesion" = 100\n'
                               '[sweep.friction]\ndynamic_mu = [0.1, 0.2]\n'
                               '[run.slurm]\ntime = 90\n')
    exp = load_experiment(d)
    assert exp.overrides == {"bond.cohesion": 100.0}
    assert isinstance(exp.overrides["bond.cohesion"], float)
    assert exp.varied == [{"friction.dynamic_mu": 0.1}, {"friction.dynamic_mu": 0.2}]
    assert exp.run["slurm"]["time"] == "90" and exp.run["slurm"]["time_seconds"] == 5400


def test_unquoted_toml_time_is_accepted(tmp_path):
    exp = load_experiment(write(tmp_path, HEAD + "[run.slurm]\ntime = 00:30:00\n"))
    assert exp.run["slurm"]["time"] == "00:30:00"
    assert exp.run["slurm"]["time_seconds"] == 1800


@pytest.mark.parametrize("value,seconds", [
    ("01:00:00", 3600), ("1-02:03:04", 93784), ("30:00", 1800), ("45", 2700), (45, 2700),
    ("100:00:00", 360000), ("0-00:00:01", 1),
])
def test_parse_slurm_time(value, seconds):
    assert parse_slurm_time(value) == seconds


@pytest.mark.skipif(not SHIPPED.is_file(), reason="experiments/ucs_sweep not shipped yet")
def test_shipped_ucs_sweep_loads():
    exp = load_experiment(SHIPPED.parent)
    assert exp.scenario == "ucs" and exp.points
    assert len(exp.points) == len(exp.varied) == len(set(exp.hashes()))


# ----------------------------------------------------------------------------- file errors
def test_missing_directory(tmp_path):
    with pytest.raises(ExperimentError, match=re.escape(f"{tmp_path / 'nope'}: no such dir")):
        load_experiment(tmp_path / "nope")


def test_missing_toml_file(tmp_path):
    with pytest.raises(ExperimentError, match=re.escape(f"{tmp_path / 'x.toml'}: no such file")):
        load_experiment(tmp_path / "x.toml")


def test_directory_without_experiment_toml(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ExperimentError,
                       match=re.escape(f"{tmp_path / 'empty' / 'experiment.toml'}: no such")):
        load_experiment(tmp_path / "empty")


def test_toml_syntax_error_has_line_and_column(tmp_path):
    d = write(tmp_path, HEAD + "[run]\nranks = = 2\n")
    with pytest.raises(ExperimentError, match=r"experiment\.toml: TOML syntax error: .*"
                                              r"line 4, column \d+") as info:
        load_experiment(d)
    assert "\n" not in str(info.value)


def test_not_utf8(tmp_path):
    d = tmp_path / "e"
    d.mkdir()
    (d / "experiment.toml").write_bytes(b'[experiment]\nscenario = "\xff"\n')
    with pytest.raises(ExperimentError, match=r"experiment\.toml: .*UTF-8"):
        load_experiment(d)


# ----------------------------------------------------------------------------- [experiment]
def test_missing_experiment_table(tmp_path):
    bad(tmp_path, '[parameters]\n"time.steps" = 10\n', "experiment", r"missing \[experiment\]")


def test_experiment_not_a_table(tmp_path):
    bad(tmp_path, 'experiment = "ucs"\n', "experiment", "must be a table")


def test_missing_scenario(tmp_path):
    bad(tmp_path, '[experiment]\nname = "x"\n', "experiment.scenario", "missing")


def test_unknown_scenario_lists_known(tmp_path):
    bad(tmp_path, '[experiment]\nscenario = "shear"\n', "experiment.scenario",
        r"unknown scenario 'shear' \(known: ucs, shearcell, hopper\)")


def test_scenario_wrong_type(tmp_path):
    bad(tmp_path, '[experiment]\nscenario = 3\n', "experiment.scenario", "must be a string")


def test_unknown_experiment_key(tmp_path):
    bad(tmp_path, HEAD + 'descripton = "x"\n', "experiment.descripton",
        "did you mean 'description'")


def test_bad_name(tmp_path):
    bad(tmp_path, HEAD + 'name = "a b/c"\n', "experiment.name", "letters, digits")


def test_unknown_top_level_table(tmp_path):
    bad(tmp_path, HEAD + "[sweeps]\n", "sweeps", r"did you mean \[sweep\]")


def test_unknown_top_level_key(tmp_path):
    bad(tmp_path, 'ranks = 2\n' + HEAD, "ranks", "unknown top-level key")


# ----------------------------------------------------------------------------- parameters
def test_unknown_parameter_suggests_closest(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"bond.cohesian" = 1.0\n', "parameters.bond.cohesian",
        r"unknown parameter .*did you mean 'bond.cohesion'")


def test_unknown_parameter_in_nested_table(tmp_path):
    bad(tmp_path, HEAD + '[parameters.bond]\ncohesionn = 1.0\n', "parameters.bond.cohesionn",
        "did you mean 'bond.cohesion'")


def test_unknown_parameter_without_close_match(tmp_path):
    e = bad(tmp_path, HEAD + '[parameters]\nzzzzqqq = 1.0\n', "parameters.zzzzqqq",
            "unknown parameter")
    assert "did you mean" not in str(e)


def test_group_name_is_not_a_parameter(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\nbond = 1.0\n', "parameters.bond",
        "it is a group, its parameters are bond.youngs_modulus")


@pytest.mark.parametrize("value,what", [
    ('"100"', "must be a number"), ("true", "must be a number"), ("[1.0, 2.0]", "in \\[sweep\\]"),
])
def test_parameter_wrong_type(tmp_path, value, what):
    bad(tmp_path, HEAD + f'[parameters]\n"bond.cohesion" = {value}\n',
        "parameters.bond.cohesion", what)


def test_int_parameter_given_a_fraction(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"time.steps" = 2.5\n', "parameters.time.steps",
        "must be an integer")


@pytest.mark.parametrize("name,value,what", [
    ("bond.cohesion", "0.0", "must be > 0"), ("bond.poissons_ratio", "0.6", "must be <= 0.499"),
    ("time.steps", "0", "must be >= 1"), ("packing.seed", "-1", "must be >= 0"),
])
def test_parameter_out_of_range(tmp_path, name, value, what):
    bad(tmp_path, HEAD + f'[parameters]\n"{name}" = {value}\n', f"parameters.{name}", what)


def test_parameter_given_twice(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"bond.cohesion" = 1.0\n[parameters.bond]\ncohesion = 2.0\n',
        "parameters.bond.cohesion", "given twice")


def test_cross_parameter_check_without_sweep(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"packing.min_radius" = 1.5\n"packing.max_radius" = 1.0\n',
        "parameters", "packing.max_radius .* must be >= packing.min_radius")


def test_cross_parameter_check_names_the_point(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"packing.min_radius" = 1.0\n'
                         '[sweep]\n"packing.max_radius" = [2.0, 0.5]\nseeds = [3, 4]\n',
        r"sweep (point 3: packing.max_radius=0.5, packing.seed=3)",
        "must be >= packing.min_radius")


# ----------------------------------------------------------------------------- [sweep]
@pytest.mark.parametrize("value,what", [
    ("50.0", "non-empty list"), ("[]", "non-empty list.*empty list"), ('"50"', "non-empty list"),
])
def test_sweep_value_not_a_non_empty_list(tmp_path, value, what):
    bad(tmp_path, HEAD + f'[sweep]\n"bond.cohesion" = {value}\n', "sweep.bond.cohesion", what)


def test_sweep_item_wrong_type_and_range(tmp_path):
    bad(tmp_path, HEAD + '[sweep]\n"bond.cohesion" = [1.0, "2"]\n', "sweep.bond.cohesion",
        "must be a number.*item 2")
    bad(tmp_path, HEAD + '[sweep]\n"bond.cohesion" = [1.0, -1.0]\n', "sweep.bond.cohesion",
        "must be > 0.*item 2")
    bad(tmp_path, HEAD + '[sweep]\n"time.steps" = [10, false]\n', "sweep.time.steps",
        "must be a number")


def test_sweep_duplicates(tmp_path):
    bad(tmp_path, HEAD + '[sweep]\n"bond.cohesion" = [50.0, 100.0, 50.0]\n',
        "sweep.bond.cohesion", "duplicate value 50.0")
    bad(tmp_path, HEAD + '[sweep]\n"bond.cohesion" = [50, 50.0]\n', "sweep.bond.cohesion",
        "duplicate")
    bad(tmp_path, HEAD + "[sweep]\nseeds = [1, 2, 1]\n", "sweep.seeds", "duplicate value 1")


def test_sweep_unknown_parameter(tmp_path):
    bad(tmp_path, HEAD + "[sweep]\nseed = [1, 2]\n", "sweep.seed", "did you mean 'seeds'")
    bad(tmp_path, HEAD + '[sweep]\n"walls.sped" = [1.0]\n', "sweep.walls.sped",
        "did you mean 'walls.speed'")


def test_parameter_both_in_parameters_and_sweep(tmp_path):
    bad(tmp_path, HEAD + '[parameters]\n"bond.cohesion" = 1.0\n[sweep]\n"bond.cohesion" = [2.0]\n',
        "sweep.bond.cohesion", r"both set in \[parameters\] and swept")
    bad(tmp_path, HEAD + '[parameters]\n"packing.seed" = 1\n[sweep]\nreplicates = 2\n',
        "sweep.replicates", r"packing.seed is both set in \[parameters\]")


def test_seeds_with_packing_seed_or_replicates(tmp_path):
    bad(tmp_path, HEAD + '[sweep]\n"packing.seed" = [1]\nseeds = [2]\n', "sweep.seeds",
        "give only one")
    bad(tmp_path, HEAD + '[sweep]\n"packing.seed" = [1]\nreplicates = 2\n', "sweep.replicates",
        "give only one")
    bad(tmp_path, HEAD + "[sweep]\nseeds = [1]\nreplicates = 2\n", "sweep.replicates",
        "exclude each other")


@pytest.mark.parametrize("value,what", [("0", ">= 1"), ("-2", ">= 1"), ("2.0", "integer"),
                                        ("true", "integer"), ("[3]", "integer")])
def test_bad_replicates(tmp_path, value, what):
    bad(tmp_path, HEAD + f"[sweep]\nreplicates = {value}\n", "sweep.replicates", what)


def test_bad_seeds(tmp_path):
    bad(tmp_path, HEAD + "[sweep]\nseeds = [-1]\n", "sweep.seeds", "must be >= 0")
    bad(tmp_path, HEAD + "[sweep]\nseeds = 3\n", "sweep.seeds", "non-empty list")


# ----------------------------------------------------------------------------- [run]
def test_unknown_run_keys(tmp_path):
    bad(tmp_path, HEAD + "[run]\nrank = 2\n", "run.rank", "did you mean 'ranks'")
    bad(tmp_path, HEAD + '[run.slurm]\nqueue = "x"\n', "run.slurm.queue",
        "unknown key.*valid: time, partition")


@pytest.mark.parametrize("key,value,what", [
    ("ranks", "0", ">= 1"), ("ranks", "1.5", "integer"), ("ranks", '"2"', "integer"),
    ("ranks", "true", "integer"), ("checkpoint_every", "0", ">= 1"),
    ("checkpoint_every", "1e3", "integer"), ("max_parallel", "-1", ">= 1"),
])
def test_bad_run_values(tmp_path, key, value, what):
    bad(tmp_path, HEAD + f"[run]\n{key} = {value}\n", f"run.{key}", what)


def test_run_not_a_table(tmp_path):
    bad(tmp_path, HEAD + "[run]\nslurm = 3\n", "run.slurm", "must be a table")


@pytest.mark.parametrize("key,value,what", [
    ("signal_seconds", "0", ">= 1"), ("signal_seconds", '"120"', "integer"),
    ("array_limit", "-1", ">= 0"), ("partition", "3", "string"), ("account", "false", "string"),
])
def test_bad_slurm_values(tmp_path, key, value, what):
    bad(tmp_path, HEAD + f"[run.slurm]\n{key} = {value}\n", f"run.slurm.{key}", what)


@pytest.mark.parametrize("value", ['"1:00:00:00"', '"01:60:00"', '"1-24:00:00"', '"10:61"',
                                   '"1h"', '""', '"00:00:00"', "0", "1.5", "true", "[1]"])
def test_bad_slurm_time(tmp_path, value):
    bad(tmp_path, HEAD + f"[run.slurm]\ntime = {value}\n", "run.slurm.time",
        "time limit")


def test_signal_must_be_before_the_time_limit(tmp_path):
    bad(tmp_path, HEAD + '[run.slurm]\ntime = "02:00"\nsignal_seconds = 120\n',
        "run.slurm.signal_seconds", r"less than the time limit \(120 s\)")


# ----------------------------------------------------------------------------- analysis
SHEAR = '[experiment]\nscenario = "shearcell"\n'
HOPPER = '[experiment]\nscenario = "hopper"\n'


def test_analysis_table_is_validated_and_not_part_of_the_points(tmp_path):
    plain = load_experiment(write(tmp_path, SHEAR, "a"))
    exp = load_experiment(write(tmp_path, SHEAR + "[analysis]\nsettle_steps = 25000\n"
                                "window_steps = [40000, \"end\"]\n", "b"))
    assert exp.analysis == {"settle_steps": 25000, "window_steps": (40000, None)}
    assert exp.points == plain.points and exp.hashes() == plain.hashes()
    assert not any(k.startswith("analysis.") for k in exp.points[0])
    ucs = load_experiment(write(tmp_path, HEAD + "[analysis]\nwindow = [0.2, 0.6]\n", "c"))
    assert ucs.analysis == {"window": (0.2, 0.6)}
    hop = load_experiment(write(tmp_path, HOPPER + "[analysis]\nfit_window = [0, 1]\n", "d"))
    assert hop.analysis == {"fit_window": (0.0, 1.0)}


def test_shipped_shear_sweep_has_its_settle_steps_in_analysis():
    exp = load_experiment(SHIPPED.parents[1] / "shear_sweep")
    assert exp.analysis == {"settle_steps": 25000}


@pytest.mark.parametrize("table, key, what", [
    ("settle = 3", "analysis.settle", "unknown analysis setting.*did you mean 'settle_steps'"),
    ("settle_steps = -1", "analysis.settle_steps", "must be an integer >= 0"),
    ("settle_steps = 2.5", "analysis.settle_steps", "must be an integer >= 0"),
    ("settle_steps = true", "analysis.settle_steps", "must be an integer >= 0"),
    ("window_steps = [5, 5]", "analysis.window_steps", r"must be \[first, last\] steps"),
    ("window_steps = 5", "analysis.window_steps", r"must be \[first, last\] steps"),
])
def test_bad_analysis_table(tmp_path, table, key, what):
    bad(tmp_path, SHEAR + "[analysis]\n" + table + "\n", key, what)


def test_bad_analysis_windows(tmp_path):
    bad(tmp_path, HEAD + "[analysis]\nwindow = [0.5, 0.2]\n", "analysis.window",
        r"must be two fractions \[lo, hi\] of the UCS with 0 <= lo < hi <= 1, got \[0.5, 0.2\]")
    bad(tmp_path, HOPPER + "[analysis]\nfit_window = [0.2, 1.5]\n", "analysis.fit_window",
        "of the final discharged mass")
    bad(tmp_path, HOPPER + "[analysis]\nwindow = [0.1, 0.5]\n", "analysis.window",
        "unknown analysis setting in .analysis.*valid: fit_window")
    bad(tmp_path, "analysis = 3\n" + HOPPER, "analysis", "must be a table")


@pytest.mark.parametrize("text, key, what", [
    (SHEAR + '[parameters]\n"analysis.settle_steps" = 25000\n',
     "parameters.analysis.settle_steps",
     "analysis settings are not job parameters any more; move it to the \\[analysis\\] table "
     "as settle_steps = 25000$"),
    (SHEAR + "[parameters.analysis]\nsettle_steps = 25000\n",
     "parameters.analysis.settle_steps", "as settle_steps = 25000$"),
    (HOPPER + '[parameters]\n"analysis.fit_start" = 0.1\n"analysis.fit_end" = 0.5\n',
     "parameters.analysis.fit_start",
     r"as fit_window = \[0.1, 0.5\] \(fit_window replaces analysis.fit_start and "
     r"analysis.fit_end\)$"),
    (HOPPER + '[parameters]\n"analysis.fit_end" = 0.9\n',
     "parameters.analysis.fit_end", r"as fit_window = \[0.2, 0.9\]"),
    (SHEAR + '[sweep]\n"analysis.settle_steps" = [10000, 25000]\n',
     "sweep.analysis.settle_steps",
     r"not job parameters any more and are not swept; set one value in the \[analysis\] "
     r"table, e.g. settle_steps = 10000, and give another to dembatch analyse --settle$"),
    (HEAD + '[parameters]\n"analysis.window" = 0.3\n', "parameters.analysis.window",
     r"analysis settings go in the \[analysis\] table \(those of scenario 'ucs': window\)"),
])
def test_analysis_key_in_parameters_says_where_it_moved(tmp_path, text, key, what):
    bad(tmp_path, text, key, what)
