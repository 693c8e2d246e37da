"""The analysis of job directories: one job -> one row, an experiment -> its report.

A job directory (jobs/jobdir.py) holds ``spec.json`` (job_id, experiment, experiment_dir,
scenario, params, varied, hash, run, dembatch_version, git_commit), ``state.json`` (status,
step, total_steps) and ``series.h5``. Only jobs whose status is ``"done"`` are analysed; any
other job is reported as ``not done: <status> at step k of n`` with no metrics. The analysis
of a scenario is its registered :class:`~dembatch.analysis.registry.Analysis`.

Settings. Each setting of a job's analysis comes from the first of:

1. the arguments (``dembatch analyse`` options: ``settings_source="command line"``)
2. the ``[analysis]`` table of the experiment file: ``experiment_file`` if given, else the
   ``experiment.toml`` in the job's ``spec["experiment_dir"]`` (if it still exists)
3. for jobs made by older versions, the setting's old job parameter (``analysis.*`` keys in
   ``spec["params"]``, see ``Setting.legacy_keys``)
4. the setting's default

The settings used are recorded per job (``row["settings"]``: ``{name: {"value", "source"}}``),
in results.csv (column ``settings``), in summary.md (one line) and in ``analysis.json`` beside
them (the settings, where each came from, and which experiment files were read).
"""
from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

from dembatch.analysis import report
from dembatch.analysis.plots import plot_metric
from dembatch.analysis.registry import ANALYSES, Analysis, analysis_for, format_value
from jobs.jobdir import JobDir, JobRoot, write_text_atomic

__all__ = ["analyse", "analyse_job", "resolve_settings", "summary_table"]

DEFAULT_SCENARIO = "ucs"   # specs written before scenarios existed


def _scenario(spec: Mapping) -> str:
    return spec.get("scenario") or DEFAULT_SCENARIO


# --------------------------------------------------------------------------- settings

def _override_label(source: str, flag: str) -> str:
    return f"{source} {flag}" if source == "command line" else source


def check_overrides(analysis: Analysis, overrides: Mapping, source: str = "arguments") -> dict:
    """``overrides`` validated against ``analysis``'s settings (ValueError naming the setting
    - or its flag when ``source`` is the command line - and what would be valid)."""
    out = {}
    for name, value in overrides.items():
        try:
            s = analysis.setting(name)
        except KeyError:
            valid = ", ".join(x.name for x in analysis.settings) or "none"
            raise ValueError(f"unknown analysis setting {name!r} for scenario "
                             f"{analysis.scenario!r} (valid: {valid})") from None
        try:
            out[name] = s.check(value)
        except ValueError as exc:
            label = s.flag if source == "command line" else name
            raise ValueError(f"{label} {exc}") from None
    return out


def resolve_settings(analysis: Analysis, params: Mapping, table: Mapping | None = None,
                     table_source: str | None = None, overrides: Mapping | None = None,
                     overrides_source: str = "arguments", where: str = "job") -> dict:
    """``{name: {"value": v, "source": s}}`` for every setting of ``analysis``, by the
    precedence of the module docstring. ``table``: the experiment's validated ``[analysis]``
    values (from ``table_source``); ``overrides``: validated arguments; ``params``: the job's
    parameters (old jobs: ``analysis.*`` keys). ``where`` names the job in errors."""
    out = {}
    for s in analysis.settings:
        if overrides and s.name in overrides:
            out[s.name] = {"value": overrides[s.name],
                           "source": _override_label(overrides_source, s.flag)}
        elif table and s.name in table:
            out[s.name] = {"value": table[s.name], "source": f"{table_source} [analysis]"}
        elif keys := [k for k in s.legacy_keys if k in params]:
            try:
                value = s.check(s.from_legacy(params))
            except ValueError as exc:
                raise ValueError(f"{where}: spec.json params {', '.join(keys)}: {exc}") from None
            word = "parameter" if len(keys) == 1 else "parameters"
            out[s.name] = {"value": value, "source": f"old job {word} {', '.join(keys)}"}
        else:
            out[s.name] = {"value": s.default, "source": "default"}
    return out


class _Tables:
    """The [analysis] tables of the experiment files of the jobs, each read once."""

    def __init__(self, experiment_file=None):
        self.fixed = experiment_file
        self.cache: dict[str, object] = {}
        self.read: dict[str, str] = {}      # file -> "read" / "not found"

    def of(self, spec: Mapping, scenario: str) -> tuple[dict, str | None]:
        from dembatch.experiment import FILENAME, load_analysis_table
        target = self.fixed if self.fixed is not None else spec.get("experiment_dir")
        if not target:
            return {}, None
        p = Path(target)
        file = p / FILENAME if p.suffix != ".toml" else p
        key = str(file)
        if key not in self.cache:
            if self.fixed is None and not file.is_file():
                self.cache[key] = None
                self.read[key] = "not found"
            else:
                self.cache[key] = load_analysis_table(file)
                self.read[key] = "read"
        table = self.cache[key]
        if table is None:
            return {}, None
        if table.scenario != scenario:
            raise ValueError(f"{table.file}: experiment.scenario: the experiment is of "
                             f"scenario {table.scenario!r}, its jobs of {scenario!r}")
        return table.settings, str(table.file)


def _settings_column(settings: Mapping) -> str:
    return "; ".join(f"{k}={format_value(v['value'])}" for k, v in settings.items())


# --------------------------------------------------------------------------- one job

def _read_json(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)


def _job_row(job_dir: Path, spec: Mapping, analysis: Analysis | None,
             settings: Mapping) -> dict:
    scenario = _scenario(spec)
    params = spec.get("params") or {}
    state_path = job_dir / "state.json"
    state = _read_json(state_path) if state_path.exists() else {}
    status = state.get("status", "unknown")
    step = state.get("step")
    total = state.get("total_steps", params.get("time.steps"))
    run = spec.get("run") or {}
    values = {k: v["value"] for k, v in settings.items()}
    job_window = None
    if analysis is not None:
        try:
            job_window = analysis.window(params, values)
        except (KeyError, TypeError):
            job_window = None
    row = {
        "job_id": spec.get("job_id", job_dir.name),
        "experiment": spec.get("experiment"),
        "scenario": spec.get("scenario"),
        "hash": spec.get("hash"),
        "status": status,
        "varied": dict(spec.get("varied") or {}),
        "metrics": None,
        "note": None,
        "curve": None,
        "settings": dict(settings),
        "provenance": {
            "dembatch_version": spec.get("dembatch_version"),
            "git_commit": spec.get("git_commit"),
            "steps": step,
            "total_steps": total,
            "ranks": run.get("ranks"),
            "window": job_window,
            "settings": _settings_column(settings),
        },
    }
    if status != "done":
        where = "no state.json" if not state else f"at step {step} of {total}"
        row["note"] = f"not done: {status} {where}" if state else f"not done: {where}"
        return row
    if analysis is None:
        row["note"] = (f"no analysis for scenario {scenario!r} "
                       f"(only {', '.join(ANALYSES)})")
        return row
    try:
        notes = analysis.job(row, job_dir, params, values)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        row["metrics"] = row["curve"] = None
        row["note"] = f"analysis failed: {exc}"
        return row
    notes = [r for r in notes if r]
    if notes:
        row["note"] = "; ".join(notes)
    return row


def analyse_job(job_dir: str | os.PathLike, settings: Mapping | None = None, *,
                experiment_file: str | os.PathLike | None = None,
                settings_source: str = "arguments", **named) -> dict:
    """One job directory -> one result row; the analysis follows ``spec["scenario"]``.

    ``settings`` / ``named``: settings of the job's scenario given as arguments (e.g.
    ``window=(0.2, 0.6)`` for ucs, ``window_steps=(30000, 50000)`` or ``settle_steps=25000``
    for shearcell, ``fit_window=(0.1, 0.5)`` for hopper); the others come from the
    experiment's [analysis] table, old job parameters or the defaults (module docstring).

    Keys: ``job_id``, ``experiment``, ``scenario``, ``hash``, ``status``, ``varied`` (dict),
    ``metrics`` (only when status is ``"done"`` and the analysis succeeded, else None: the
    :func:`ucs_metrics`, :func:`shear_metrics` or :func:`hopper_metrics` dict - the hopper one
    with ``bulk_density`` (+ ``bulk_density_source``), ``symmetry``, ``outlet_size``,
    ``mean_diameter`` and ``gravity`` added), ``note`` (None, or why there are no metrics / why
    a metric is NaN, e.g. ``"not done: running at step 1200 of 250000"``), ``curve`` (of a done
    job, else None: (strain, stress, steps) for ucs, the :func:`shear_curve` /
    :func:`hopper_curve` dict otherwise), ``settings`` (``{name: {"value", "source"}}``) and
    ``provenance`` (dembatch_version, git_commit, steps - the steps run per state.json -,
    total_steps, ranks, window - the scenario's window; for a done shear-cell job the steps
    actually used -, settings - the results.csv cell).
    """
    job_dir = Path(job_dir)
    spec = _read_json(job_dir / "spec.json")
    scenario = _scenario(spec)
    analysis = ANALYSES.get(scenario)
    overrides = {**(settings or {}), **named}
    if analysis is None:
        if overrides:
            raise ValueError(f"no analysis for scenario {scenario!r}: no settings to give")
        return _job_row(job_dir, spec, None, {})
    overrides = check_overrides(analysis, overrides, settings_source)
    table, source = _Tables(experiment_file).of(spec, scenario)
    resolved = resolve_settings(analysis, spec.get("params") or {}, table, source, overrides,
                                settings_source, where=str(job_dir))
    return _job_row(job_dir, spec, analysis, resolved)


# --------------------------------------------------------------------------- many jobs

def _find_jobs(root: JobRoot, experiment: str | None,
               job_ids: Iterable[str] | None) -> list[JobDir]:
    if job_ids is not None:
        jobs = []
        for j in job_ids:
            try:
                jobs.append(root.job(str(j)))
            except KeyError:
                raise FileNotFoundError(f"no job {str(j)!r} in {root.path}") from None
        if experiment is not None:
            for j in jobs:
                exp = j.spec.get("experiment")
                if exp != experiment:
                    raise ValueError(f"job {j.id!r} belongs to experiment {exp!r}, "
                                     f"not {experiment!r}")
        return jobs
    if experiment is None:
        raise ValueError("give an experiment or job ids")
    return root.of_experiment(experiment)


def _settings_record(rows: list[dict]) -> dict:
    """Per setting: its value and source if all jobs share them, else ``{"varies": [...]}``."""
    out: dict = {}
    names = list(dict.fromkeys(k for r in rows for k in r["settings"]))
    for name in names:
        seen: dict[str, dict] = {}
        for r in rows:
            s = r["settings"].get(name)
            if s is None:
                continue
            key = json.dumps([s["value"], s["source"]])
            seen.setdefault(key, {"value": s["value"], "source": s["source"], "jobs": []})
            seen[key]["jobs"].append(r["job_id"])
        if len(seen) == 1:
            (only,) = seen.values()
            out[name] = {"value": only["value"], "source": only["source"]}
        else:
            out[name] = {"varies": list(seen.values())}
    return out


def _settings_line(record: Mapping) -> str | None:
    if not record:
        return None
    parts = []
    for name, s in record.items():
        if "varies" in s:
            parts.append(f"{name} = " + " / ".join(
                f"{format_value(v['value'])} ({v['source']}: {', '.join(v['jobs'])})"
                for v in s["varies"]))
        else:
            parts.append(f"{name} = {format_value(s['value'])} ({s['source']})")
    return "Analysis settings (analysis.json): " + "; ".join(parts) + "."


def analyse(root: str | os.PathLike, experiment: str | None = None,
            job_ids: Iterable[str] | None = None, *, out_dir: str | os.PathLike | None = None,
            settings: Mapping | None = None, settings_source: str = "arguments",
            experiment_file: str | os.PathLike | None = None, **named) -> Path:
    """Analyse the jobs of ``experiment`` (every job of ``root`` whose spec names it) or the
    given ``job_ids`` and write into ``<root>/analysis/<experiment>/`` (or ``out_dir``).

    The jobs must share a scenario with a registered analysis (ValueError otherwise: analyse
    each scenario's jobs in a call of its own). ``settings`` / ``named``: that scenario's
    settings given as arguments (:func:`analyse_job`); ``experiment_file``: the experiment
    whose ``[analysis]`` table applies (default: each job's own). Files:

    - results.csv: one row per job (dembatch/analysis/report.py) with the scenario's metric
      columns (dembatch/analysis/{ucs,shearcell,hopper}.py)
    - summary.csv / summary.md: per group of the swept parameters other than packing.seed,
      n (analysed jobs), n_jobs, and mean and sd of each summarised metric
    - analysis.json: the settings used and where each came from (``settings``), the job ids,
      the experiment files looked at and whether they were found
    - the scenario's curve figure (stress_strain.png, mu_t.png, discharge.png) and one PNG per
      plotted metric against the first swept non-seed parameter (dembatch/analysis/plots.py)
    - the scenario's extra outputs (hopper sweeps of outlet.size: beverloo.csv/.md/.png)

    Returns the output directory.
    """
    root = Path(root)
    jobs = _find_jobs(JobRoot(root), experiment, job_ids)
    if not jobs:
        raise FileNotFoundError(f"no jobs of experiment {experiment!r} under {root}")
    scenarios: dict[str, list[str]] = {}
    for j in jobs:
        scenarios.setdefault(_scenario(j.spec), []).append(j.id)
    if len(scenarios) > 1:
        listing = "; ".join(f"{sc}: {', '.join(ids)}" for sc, ids in scenarios.items())
        raise ValueError(f"jobs of several scenarios ({listing}); analyse each scenario's "
                         f"jobs separately")
    scenario = next(iter(scenarios))
    try:
        a = analysis_for(scenario)
    except KeyError as exc:
        raise ValueError(exc.args[0]) from None
    overrides = check_overrides(a, {**(settings or {}), **named}, settings_source)
    tables = _Tables(experiment_file)
    rows = []
    for j in jobs:
        table, source = tables.of(j.spec, scenario)
        resolved = resolve_settings(a, j.spec.get("params") or {}, table, source, overrides,
                                    settings_source, where=str(j.path))
        rows.append(_job_row(j.path, j.spec, a, resolved))
    if experiment is None:
        exps = {r["experiment"] for r in rows}
        if len(exps) == 1 and None not in exps:
            experiment = exps.pop()
        elif out_dir is None:
            raise ValueError(f"jobs of several experiments ({sorted(map(str, exps))}): "
                             f"give out_dir")
        else:
            experiment = "jobs"
    out = Path(out_dir) if out_dir is not None else root / "analysis" / experiment
    out.mkdir(parents=True, exist_ok=True)

    varied = report.varied_names(rows)
    group_names = [n for n in varied if n != report.SEED_PARAM]
    report.write_results(out / "results.csv", rows, varied, a.columns)
    record = _settings_record(rows)
    write_text_atomic(out / "analysis.json", json.dumps({
        "experiment": experiment, "scenario": scenario, "jobs": [r["job_id"] for r in rows],
        "settings": record, "experiment_files": tables.read}, indent=1) + "\n")

    summary = report.summarise(rows, group_names, a.summary)
    report.write_summary_csv(out / "summary.csv", summary, group_names, a.summary)
    extra = a.extra(rows, varied, out, experiment) if a.extra is not None else []
    write_text_atomic(out / "summary.md",
                      report.summary_md(experiment, rows, summary, group_names, a.summary,
                                        a.method(rows), _settings_line(record), extra))

    a.plot_curves(rows, out / a.curve_file, experiment)
    x_name = group_names[0] if group_names else None
    for m in a.plotted:
        plot_metric(rows, m, a.labels[m], x_name, group_names[1:], out / f"{m}.png",
                    experiment)
    return out


def summary_table(out_dir: str | os.PathLike) -> str:
    """The summary.md text of an analysis directory (for the CLI to print)."""
    return (Path(out_dir) / "summary.md").read_text(encoding="utf-8")
