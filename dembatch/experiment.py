"""Experiment files: one ``experiment.toml`` per experiment directory, expanded into points.

An experiment is a scenario (``engine.scenarios.SCENARIOS``), overrides of its defaults, an
optional sweep (the cartesian product of lists of values), run settings and analysis
settings. Example
(``experiments/ucs_sweep/experiment.toml``)::

    [experiment]
    name = "ucs_sweep"        # optional; default: the directory name
    scenario = "ucs"
    description = "..."       # optional free text

    [parameters]              # overrides of the scenario's defaults
    "time.steps" = 20000      # quoted dotted names ...
    [parameters.bond]         # ... or nested tables: this is "bond.cohesion"
    cohesion = 100.0

    [sweep]                   # cartesian product of lists over dotted names
    "bond.cohesion" = [50.0, 100.0]
    seeds = [1, 2]            # shorthand for "packing.seed" = [1, 2];
                              # or replicates = 3 -> packing.seed 0, 1, 2

    [run]
    ranks = 1                 # MPI ranks per job (int >= 1): mpiexec -n N (srun under SLURM)
    mpi_dims = [0, 0, 0]      # optional: boxes along x, y, z (ESyS mpiDimList; 0 = chosen)
    checkpoint_every = 5000   # steps (int >= 1); default: max(1, time.steps // 10) of each point
    snapshot_every = 2000     # particle snapshots into the job's snapshots.h5 (int >= 0; 0 =
                              # none); default: max(1, time.steps // SNAPSHOTS) with the
                              # scenario's SNAPSHOTS constant (engine/snapshots.py)
    max_parallel = 2          # jobs at once for the local scheduler (default: CPU cores)
    [run.slurm]
    time = "00:30:00"         # [D-]HH:MM:SS, MM:SS or minutes (a string or an integer)
    partition = ""            # optional ("" = the cluster's default)
    account = ""              # optional
    signal_seconds = 120      # SIGUSR1 this long before the time limit (< the time limit)
    array_limit = 0           # %N concurrency limit on the array (0 = none)
    mpi = "pmi2"              # srun --mpi=... for jobs with ranks > 1 ("pmi2" suits the mpich
                              # wheel; a cluster's own MPI may want "pmix")

    [analysis]                # how `dembatch analyse` reads the runs; never part of a job
    window = [0.1, 0.5]       # ucs: Young's modulus fitted where stress is in [lo, hi] x UCS

    [record.top_force]        # a series of series.h5 more (engine/record.py); not part of a
    field = "Force"           # job's identity
    walls = ["top_wall"]
    every = 100               # default: time.save_every

A scenario's replaceable laws (its ``LAWS``: engine/scenarios/laws.py) take
``"<role>.law" = "<ESyS name>"`` and the law's ESyS parameters as ``"<role>.<name>"`` in
[parameters] or [sweep]; a ``[record]`` entry names an ESyS field (with ``group`` for an
interaction field, ``walls`` for a wall field) and is checked against the scenario's
``WALLS``, ``GROUPS`` and own ``SERIES`` names.

That gives 4 points: (cohesion 50, seed 1), (50, 2), (100, 1), (100, 2) — sweep keys in file
order, the product in ``itertools.product`` order, ``seeds`` / ``replicates`` always last.

Rules: a parameter is either overridden in ``[parameters]`` or swept in ``[sweep]``, not both;
``seeds``, ``replicates`` and ``"packing.seed"`` exclude each other in a sweep; sweep lists are
non-empty and without duplicates; every value is checked against the scenario's ``Param``
(type — a bool is not a number — and range), and every point as a whole by
``engine.scenarios.resolve`` (checks between parameters).

Analysis settings: the ``[analysis]`` table holds the settings of the scenario's analysis
(each module of ``dembatch/analysis/`` documents its own): ucs ``window = [lo, hi]``
(fractions of the UCS bounding the modulus fit, default [0.1, 0.5]); shearcell
``settle_steps = N`` (the steady window of mu_bulk starts N steps after the shear ramp,
default 10000) and ``window_steps = [first, last]`` (the steady window in steps, ``last`` may
be ``"end"``; overrides settle_steps); hopper ``fit_window = [lo, hi]`` (fractions of the final
discharged mass bounding the discharge-rate fit, default [0.2, 0.8]). They are not job
parameters: changing them changes no job's hash, so re-submitting creates and re-runs nothing,
and ``dembatch analyse`` picks them up (its options ``--window``, ``--settle``,
``--window-steps``, ``--fit-window`` override them). A key ``analysis.*`` in ``[parameters]``
or ``[sweep]`` (where older versions kept ``analysis.settle_steps``, ``analysis.fit_start``
and ``analysis.fit_end``) is an error saying where it goes now, e.g.
``experiments/x/experiment.toml: parameters.analysis.settle_steps: analysis settings are not
job parameters any more; move it to the [analysis] table as settle_steps = 25000``.
``Experiment.analysis`` holds the validated values given; ``load_analysis_table(path)`` reads
only what the analysis needs (name, scenario, ``[analysis]``).

``load_experiment(path)`` reads and validates (it writes nothing) and returns an ``Experiment``;
anything wrong raises ``ExperimentError`` with one line ``<file>: <key>: <what is wrong and what
would be valid>``, e.g. ``experiments/x/experiment.toml: sweep.bond.cohesion: bond.cohesion
must be > 0, got -1.0 (item 2 of the list)``. ``param_hash(scenario, params)`` is the stable
identity of one point (jobs with the same hash are the same job).

``Experiment.run`` holds the run settings with defaults filled in; ``run["checkpoint_every"]``
is None when it was not given and the points' ``time.steps`` differ — ``run_settings(i)`` gives
the settings of point ``i`` with it always filled in. ``run["slurm"]["time_seconds"]`` is the
time limit in seconds. ``run["snapshot_every"]`` is there only when given (a job without it takes
its scenario's default); like every run setting it is not part of a job's identity.
"""
from __future__ import annotations

import datetime
import difflib
import itertools
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from dembatch.analysis.registry import ANALYSES, format_value
from engine.scenarios import SCENARIOS, law_slot, resolve
from jobs.jobdir import LEGACY_ANALYSIS_PREFIX, param_hash

__all__ = ["AnalysisTable", "Experiment", "ExperimentError", "load_analysis_table",
           "load_experiment", "param_hash", "parse_slurm_time"]

FILENAME = "experiment.toml"
TABLES = ("experiment", "parameters", "sweep", "run", "analysis", "record")
EXPERIMENT_KEYS = ("name", "scenario", "description")
RUN_KEYS = ("ranks", "mpi_dims", "checkpoint_every", "snapshot_every", "max_parallel", "slurm")
SLURM_KEYS = ("time", "partition", "account", "signal_seconds", "array_limit", "mpi")
SEED = "packing.seed"
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


class _LawKey:
    """A key of a replaceable law (engine/scenarios/laws.py) seen as a parameter."""

    def __init__(self, slot):
        self.slot = slot
        self.default = None

    def check(self, name, value):
        return self.slot.check_value(name, value)


class ExperimentError(ValueError):
    """One-line message: '<file>: <key>: <what is wrong and what would be valid>'."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split("\n")))


@dataclass(frozen=True)
class AnalysisTable:
    """The analysis side of an experiment file: its name, scenario and the validated values
    of its ``[analysis]`` table (only the settings given)."""

    file: Path
    name: str
    scenario: str
    settings: dict


@dataclass(frozen=True)
class Experiment:
    name: str
    directory: Path
    scenario: str
    overrides: dict
    sweep: dict[str, list]
    points: list[dict]  # fully resolved params per point
    varied: list[dict]  # per point: only the swept dotted names (incl. packing.seed) -> value
    run: dict
    description: str = ""
    path: Path | None = field(default=None, compare=False)  # the experiment.toml
    analysis: dict = field(default_factory=dict)  # the [analysis] settings given (validated)
    record: list = field(default_factory=list)  # the [record] entries (engine/record.py)

    def run_settings(self, index: int) -> dict:
        """``run`` for point ``index`` with checkpoint_every always an int."""
        out = dict(self.run)
        out["slurm"] = dict(self.run["slurm"])
        if out.get("checkpoint_every") is None:
            out["checkpoint_every"] = _default_checkpoint(self.points[index])
        return out

    def hashes(self) -> list[str]:
        """param_hash of every point, in order."""
        return [param_hash(self.scenario, p) for p in self.points]


# ----------------------------------------------------------------------------- helpers
def _describe(value) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "a list"
    return repr(value)


def _default_checkpoint(params: dict) -> int:
    return max(1, int(params.get("time.steps", 0)) // 10)


def parse_slurm_time(value) -> int:
    """Seconds of a SLURM time limit: [D-]HH:MM:SS, MM:SS or minutes (int or digit string);
    ValueError saying what would be valid."""
    valid = ("must be a SLURM time limit: \"[D-]HH:MM:SS\", \"MM:SS\" or minutes "
             "(e.g. \"01:00:00\", \"1-12:00:00\", \"30:00\", 90)")
    if isinstance(value, datetime.time):  # unquoted 00:30:00 is a TOML local time
        if value.microsecond or value.tzinfo is not None:
            raise ValueError(f"{valid}, got {value.isoformat()}")
        seconds = value.hour * 3600 + value.minute * 60 + value.second
    elif isinstance(value, int) and not isinstance(value, bool):
        seconds = value * 60
    elif isinstance(value, str):
        s = value.strip()
        if m := re.fullmatch(r"(?:(\d+)-)?(\d{1,3}):(\d{2}):(\d{2})", s):
            days, h, mi, se = (int(g) if g else 0 for g in m.groups())
            if mi > 59 or se > 59 or (m.group(1) is not None and h > 23):
                raise ValueError(f"{valid}, got {value!r} (minutes and seconds 0-59, "
                                 "hours 0-23 after a day count)")
            seconds = ((days * 24 + h) * 60 + mi) * 60 + se
        elif m := re.fullmatch(r"(\d+):(\d{2})", s):
            mi, se = int(m.group(1)), int(m.group(2))
            if se > 59:
                raise ValueError(f"{valid}, got {value!r} (seconds 0-59)")
            seconds = mi * 60 + se
        elif re.fullmatch(r"\d+", s):
            seconds = int(s) * 60
        else:
            raise ValueError(f"{valid}, got {value!r}")
    else:
        raise ValueError(f"{valid}, got {_describe(value)}")
    if seconds <= 0:
        raise ValueError(f"must be a time limit > 0, got {value!r}")
    return seconds


class _Loader:
    def __init__(self, file: str):
        self.file = file

    def fail(self, key: str | None, what: str):
        raise ExperimentError(f"{self.file}: {key}: {what}" if key else f"{self.file}: {what}")

    # -------------------------------------------------------------- tables and plain values
    def table(self, data: dict, key: str, required: bool = False) -> dict:
        if key.split(".")[-1] not in data:
            if required:
                self.fail(key, f"missing [{key}] table (required; it names the scenario, "
                               f"e.g. scenario = {next(iter(SCENARIOS))!r})")
            return {}
        value = data[key.split(".")[-1]]
        if not isinstance(value, dict):
            self.fail(key, f"must be a table ([{key}]), got {_describe(value)}")
        return value

    def unknown_keys(self, table: dict, key: str, known, what: str = "key") -> None:
        for k in table:
            if k not in known:
                close = difflib.get_close_matches(k, known, n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                self.fail(f"{key}.{k}" if key else k,
                          f"unknown {what} in [{key or 'top level'}]{hint} "
                          f"(valid: {', '.join(known)})")

    def string(self, table: dict, section: str, key: str, default=None, required=False):
        if key not in table:
            if required:
                self.fail(f"{section}.{key}", f"missing (required in [{section}])")
            return default
        value = table[key]
        if not isinstance(value, str):
            self.fail(f"{section}.{key}", f"must be a string, got {_describe(value)}")
        return value

    def integer(self, table: dict, section: str, key: str, default, lo: int):
        if key not in table:
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(f"{section}.{key}", f"must be an integer >= {lo}, got {_describe(value)}")
        if value < lo:
            self.fail(f"{section}.{key}", f"must be an integer >= {lo}, got {value}")
        return value

    # -------------------------------------------------------------- parameters
    def flatten(self, table: dict, section: str, prefix: str = "", out=None) -> dict:
        """Nested tables and quoted dotted keys -> {dotted name: raw value} in file order."""
        out = {} if out is None else out
        for k, v in table.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                self.flatten(v, section, name, out)
                continue
            if name in out:
                self.fail(f"{section}.{name}", "given twice (as a quoted dotted key and in a "
                                               "nested table); give it once")
            out[name] = v
        return out

    def param(self, schema: dict, section: str, name: str, extra=()):
        """The Param of ``name`` (or the LawSlot of a replaceable law's key) or an error
        suggesting the closest name."""
        if name in schema:
            return schema[name]
        slot = law_slot(self.scenario, name)
        if slot is not None:
            return _LawKey(slot)
        group = [k for k in schema if k.startswith(name + ".")]
        if group:
            hint = f"; it is a group, its parameters are {', '.join(group)}"
        else:
            close = difflib.get_close_matches(name, list(schema) + list(extra), n=1)
            hint = (f"; did you mean {close[0]!r}?" if close
                    else f" (valid: {', '.join(list(schema) + list(extra))})")
        self.fail(f"{section}.{name}", f"unknown parameter of scenario {self.scenario!r}{hint}")

    def check(self, schema: dict, section: str, name: str, value, where: str = "",
              key: str | None = None):
        p = self.param(schema, section, name)
        try:
            return p.check(name, value)
        except ValueError as exc:
            hint = ""
            if isinstance(value, list) and section == "parameters":
                hint = "; to vary it, list its values in [sweep]"
            self.fail(f"{section}.{key or name}", f"{exc}{where}{hint}")

    # -------------------------------------------------------------- analysis settings
    def analysis(self, table: dict, scenario: str) -> dict:
        """The ``[analysis]`` table checked against the settings of the scenario's
        registered analysis (dembatch/analysis/)."""
        a = ANALYSES.get(scenario)
        settings = a.settings if a is not None else ()
        if table and not settings:
            self.fail("analysis", f"scenario {scenario!r} has no analysis settings")
        self.unknown_keys(table, "analysis", [x.name for x in settings], "analysis setting")
        out = {}
        for x in settings:
            if x.name in table:
                try:
                    out[x.name] = x.check(table[x.name])
                except ValueError as exc:
                    self.fail(f"analysis.{x.name}", str(exc))
        return out

    def moved(self, section: str, name: str, value, table: dict) -> None:
        """An ``analysis.*`` key in [parameters] or [sweep]: where it belongs now."""
        if not name.startswith(LEGACY_ANALYSIS_PREFIX):
            return
        a = ANALYSES.get(self.scenario)
        settings = a.settings if a is not None else ()
        what = "analysis settings are not job parameters any more"
        for x in settings:
            if name not in x.legacy_keys:
                continue
            sample = {k: (v[0] if section == "sweep" and isinstance(v, list) and v else v)
                      for k, v in table.items() if k in x.legacy_keys}
            try:
                shown = format_value(x.check(x.from_legacy(sample)))
            except (ValueError, TypeError, KeyError):
                shown = "..."
            also = (f" ({x.name} replaces {' and '.join(x.legacy_keys)})"
                    if len(x.legacy_keys) > 1 else "")
            if section == "sweep":
                self.fail(f"{section}.{name}",
                          f"{what} and are not swept; set one value in the [analysis] table, "
                          f"e.g. {x.name} = {shown}{also}, and give another to dembatch "
                          f"analyse {x.flag}")
            self.fail(f"{section}.{name}",
                      f"{what}; move it to the [analysis] table as {x.name} = {shown}{also}")
        valid = ", ".join(x.name for x in settings) or "none"
        self.fail(f"{section}.{name}", f"{what}; analysis settings go in the [analysis] table "
                                       f"(those of scenario {self.scenario!r}: {valid})")

    # -------------------------------------------------------------- the whole file
    def header(self, data: dict, directory: Path) -> tuple[str, str, str]:
        """Top-level tables and [experiment]: (scenario, name, description)."""
        for k, v in data.items():
            if k not in TABLES:
                close = difflib.get_close_matches(k, TABLES, n=1)
                hint = f"; did you mean [{close[0]}]?" if close else ""
                self.fail(k, f"unknown top-level {'table' if isinstance(v, dict) else 'key'}"
                             f"{hint} (valid tables: {', '.join(f'[{t}]' for t in TABLES)})")
        exp = self.table(data, "experiment", required=True)
        self.unknown_keys(exp, "experiment", EXPERIMENT_KEYS)
        scenario = self.string(exp, "experiment", "scenario", required=True)
        if scenario not in SCENARIOS:
            self.fail("experiment.scenario", f"unknown scenario {scenario!r} "
                                             f"(known: {', '.join(SCENARIOS)})")
        self.scenario = scenario
        name = self.string(exp, "experiment", "name")
        if name is None:
            name = directory.name
        elif not NAME_RE.fullmatch(name):
            self.fail("experiment.name", "must be a non-empty name of letters, digits, '_', "
                                         f"'-' and '.' (not starting with '_', '-' or '.'), "
                                         f"got {name!r}")
        description = self.string(exp, "experiment", "description", default="")
        return scenario, name, description

    def load(self, data: dict, directory: Path) -> Experiment:
        scenario, name, description = self.header(data, directory)
        schema = SCENARIOS[scenario].SCHEMA

        raw = self.flatten(self.table(data, "parameters"), "parameters")
        overrides = {}
        for k, v in raw.items():
            self.moved("parameters", k, v, raw)
            overrides[k] = self.check(schema, "parameters", k, v)

        sweep = self.sweep(self.table(data, "sweep"), schema, overrides)
        points, varied = self.points(scenario, overrides, sweep)
        run = self.run(self.table(data, "run"), points)
        analysis = self.analysis(self.table(data, "analysis"), scenario)
        record = self.record(self.table(data, "record"), scenario, points)
        return Experiment(name=name, directory=directory, scenario=scenario,
                          overrides=overrides, sweep=sweep, points=points, varied=varied,
                          run=run, description=description, analysis=analysis,
                          record=record)

    # -------------------------------------------------------------- what is recorded
    def record(self, table: dict, scenario: str, points: list[dict]) -> list[dict]:
        """The ``[record]`` table: one sub-table per series (engine/record.py), each checked
        against the scenario's particle type and, for every point, the law of its group."""
        from engine.record import check_record, check_target
        mod = SCENARIOS[scenario]
        out = []
        for name, entry in table.items():
            key = f"record.{name}"
            if not isinstance(entry, dict):
                self.fail(key, "must be a table naming a field, e.g. [record.kinetic] with "
                               "field = \"e_kin\"")
            if name in mod.SERIES:
                self.fail(key, f"the scenario records a series {name!r} itself; choose "
                               "another name")
            try:
                rec = check_record({"name": name, **entry})
            except ValueError as exc:
                self.fail(key, str(exc))
            for w in rec.walls:
                if w not in mod.WALLS:
                    self.fail(f"{key}.walls", f"scenario {scenario!r} has no wall {w!r} "
                                              f"(walls: {', '.join(mod.WALLS)})")
            if rec.group is not None and rec.group not in mod.GROUPS:
                self.fail(f"{key}.group", f"scenario {scenario!r} has no interaction group "
                                          f"{rec.group!r} (groups: {', '.join(mod.GROUPS)})")
            laws = {None}
            if rec.group is not None:
                slots = [s for s in getattr(mod, "LAWS", {}).values() if s.group == rec.group]
                laws = {next((p[s.law_key] for s in slots if s.law_key in p),
                             mod.GROUPS[rec.group]) for p in points}
            for law in sorted(laws, key=str):
                try:
                    check_target(rec, mod.PARTICLE_TYPE, law)
                except ValueError as exc:
                    self.fail(key, str(exc))
            out.append(rec.as_dict())
        return out

    def sweep(self, table: dict, schema: dict, overrides: dict) -> dict[str, list]:
        seeds = {k: table[k] for k in ("seeds", "replicates") if k in table}
        rest = self.flatten({k: v for k, v in table.items() if k not in seeds}, "sweep")
        if len(seeds) == 2:
            self.fail("sweep.replicates", "seeds and replicates exclude each other; give "
                                          "either seeds = [...] or replicates = N")
        out: dict[str, list] = {}
        for k, values in rest.items():
            self.moved("sweep", k, values, rest)
            self.param(schema, "sweep", k, extra=("seeds", "replicates"))
            out[k] = self.values(schema, k, values)
        if seeds:
            (key, value), = seeds.items()
            if SEED not in schema:
                self.fail(f"sweep.{key}", f"scenario {self.scenario!r} has no {SEED!r} "
                                          "parameter to vary")
            if SEED in out:
                self.fail(f"sweep.{key}", f"{key} and \"{SEED}\" both set the packing seeds; "
                                          "give only one of them")
            if key == "replicates":
                if isinstance(value, bool) or not isinstance(value, int):
                    self.fail("sweep.replicates", "must be an integer >= 1 (the number of "
                                                  f"seeds 0..N-1), got {_describe(value)}")
                if value < 1:
                    self.fail("sweep.replicates", f"must be an integer >= 1, got {value}")
                out[SEED] = [schema[SEED].check(SEED, i) for i in range(value)]
            else:
                out[SEED] = self.values(schema, SEED, value, key="seeds")
        for k in out:
            if k in overrides:
                key = next(iter(seeds)) if k == SEED and seeds else k
                self.fail(f"sweep.{key}", f"{k} is both set in [parameters] and swept in "
                                          "[sweep]; set it in one place only")
        return out

    def values(self, schema: dict, name: str, values, key: str | None = None) -> list:
        key = key or name
        if not isinstance(values, list) or not values:
            got = "an empty list" if values == [] else _describe(values)
            self.fail(f"sweep.{key}", f"must be a non-empty list of values "
                                      f"(e.g. [{self.param(schema, 'sweep', name).default!r}]), "
                                      f"got {got}")
        out = []
        for i, v in enumerate(values):
            c = self.check(schema, "sweep", name, v, where=f" (item {i + 1} of the list)",
                           key=key)
            if c in out:
                self.fail(f"sweep.{key}", f"duplicate value {v!r} (item {i + 1} of the list "
                                          f"repeats item {out.index(c) + 1}); list each "
                                          "value once")
            out.append(c)
        return out

    def points(self, scenario: str, overrides: dict, sweep: dict) -> tuple[list, list]:
        names = list(sweep)
        points, varied = [], []
        for i, combo in enumerate(itertools.product(*sweep.values())):
            v = dict(zip(names, combo))
            try:
                points.append(resolve(scenario, {**overrides, **v}))
            except ValueError as exc:
                if v:
                    values = ", ".join(f"{k}={x!r}" for k, x in v.items())
                    where = f"sweep (point {i + 1}: {values})"
                else:
                    where = "parameters"
                self.fail(where, str(exc))
            varied.append(v)
        return points, varied

    def run(self, table: dict, points: list) -> dict:
        self.unknown_keys(table, "run", RUN_KEYS)
        every = self.integer(table, "run", "checkpoint_every", None, 1)
        if every is None:
            defaults = {_default_checkpoint(p) for p in points}
            every = defaults.pop() if len(defaults) == 1 else None
        ranks = self.integer(table, "run", "ranks", 1, 1)
        run = {
            "ranks": ranks,
            "checkpoint_every": every,
            # jobs at once: by default as many as there are cores for their ranks
            "max_parallel": self.integer(table, "run", "max_parallel",
                                         max(1, (os.cpu_count() or 1) // ranks), 1),
        }
        if "snapshot_every" in table:     # absent: the scenario's default (jobs/runner.py)
            run["snapshot_every"] = self.integer(table, "run", "snapshot_every", None, 0)
        if "mpi_dims" in table:
            dims = table["mpi_dims"]
            if (not isinstance(dims, list) or len(dims) != 3 or any(
                    isinstance(v, bool) or not isinstance(v, int) or v < 0 for v in dims)):
                self.fail("run.mpi_dims", f"must be 3 integers >= 0 (boxes along x, y, z; 0 = "
                                          f"chosen), got {_describe(dims)}")
            fixed = [v for v in dims if v]
            prod = 1
            for v in fixed:
                prod *= v
            if (len(fixed) == 3 and prod != ranks) or ranks % prod:
                self.fail("run.mpi_dims", f"{dims} does not split {ranks} ranks (the product "
                                          f"of the boxes must equal run.ranks)")
            run["mpi_dims"] = list(dims)
        slurm = self.table(table, "run.slurm")
        self.unknown_keys(slurm, "run.slurm", SLURM_KEYS)
        time = slurm.get("time", "01:00:00")
        try:
            seconds = parse_slurm_time(time)
        except ValueError as exc:
            self.fail("run.slurm.time", str(exc))
        if isinstance(time, datetime.time):
            time = time.strftime("%H:%M:%S")
        signal = self.integer(slurm, "run.slurm", "signal_seconds", 120, 1)
        if signal >= seconds:
            self.fail("run.slurm.signal_seconds", f"must be less than the time limit "
                                                  f"({seconds} s), got {signal}")
        run["slurm"] = {
            "time": str(time).strip(),
            "time_seconds": seconds,
            "partition": self.string(slurm, "run.slurm", "partition", default=""),
            "account": self.string(slurm, "run.slurm", "account", default=""),
            "signal_seconds": signal,
            "array_limit": self.integer(slurm, "run.slurm", "array_limit", 0, 0),
            "mpi": self.string(slurm, "run.slurm", "mpi", default="pmi2"),
        }
        return run


def _read(path) -> tuple[Path, dict]:
    """The experiment file of ``path`` (a directory or the .toml itself) and its TOML data."""
    p = Path(path)
    if p.is_dir():
        file = p / FILENAME
        if not file.is_file():
            raise ExperimentError(f"{file}: no such file (an experiment directory must "
                                  f"contain {FILENAME})")
    elif p.is_file():
        file = p
    elif p.suffix == ".toml":
        raise ExperimentError(f"{p}: no such file (expected an experiment directory or its "
                              f"{FILENAME})")
    else:
        raise ExperimentError(f"{p}: no such directory (expected an experiment directory "
                              f"containing {FILENAME}, or the .toml file itself)")
    try:
        with open(file, "rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ExperimentError(f"{file}: TOML syntax error: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ExperimentError(f"{file}: not UTF-8 text ({exc.reason} at byte "
                              f"{exc.start}); TOML files must be UTF-8") from None
    except OSError as exc:
        raise ExperimentError(f"{file}: cannot read: {exc.strerror or exc}") from None
    return file, data


def load_experiment(path) -> Experiment:
    """Read and validate an experiment: ``path`` is its directory (holding experiment.toml) or
    the .toml file itself. Raises ExperimentError (one line naming the file and key)."""
    file, data = _read(path)
    exp = _Loader(str(file)).load(data, file.parent.resolve())
    object.__setattr__(exp, "path", file.resolve())
    return exp


def load_analysis_table(path) -> AnalysisTable:
    """Only what the analysis needs of an experiment file (``path``: its directory or the
    .toml): the name, the scenario and the validated ``[analysis]`` table; the rest of the
    file is not checked, so an experiment edited after its jobs ran can still be analysed.
    Raises ExperimentError (one line naming the file and key)."""
    file, data = _read(path)
    loader = _Loader(str(file))
    scenario, name, _ = loader.header(data, file.parent.resolve())
    settings = loader.analysis(loader.table(data, "analysis"), scenario)
    return AnalysisTable(file=file.resolve(), name=name, scenario=scenario, settings=settings)
