"""The registry of scenario analyses: one :class:`Analysis` record per scenario.

A scenario's analysis is one module of this package that builds one :class:`Analysis` and
calls :func:`register` with it; the package imports every module of its directory, so nothing
else has to be edited (docs/extending.md walks through it). The record says everything the
rest of the package needs:

- ``columns``: the metric columns of results.csv (keys of the per-job metrics dict), in order
- ``summary``: the metrics averaged per group in summary.csv / summary.md
- ``plotted``: the metrics with a metric-vs-parameter PNG of their own
- ``labels``: a human label of every column (axis labels, titles)
- ``settings``: the analysis settings (:class:`Setting`): name, default, validation, help
  text, command-line flag, and the job parameter names they had in older versions
- ``job(row, job_dir, params, settings) -> notes``: the per-job analysis of a done job; fills
  ``row["metrics"]`` and ``row["curve"]`` and returns the notes (None entries are dropped)
- ``window(params, settings)``: the ``window`` column of results.csv (raise KeyError or
  TypeError when the job's parameters do not allow it: the cell stays empty)
- ``method(rows)``: the one-sentence method description of summary.md
- ``curve_file`` and ``plot_curves(rows, path, experiment)``: the curve figure
- ``extra(rows, varied, out_dir, experiment) -> lines`` (optional): further outputs (the
  hopper's Beverloo fit) and the lines they add to summary.md
- ``strain(series, params) -> (steps, strain)`` and ``strain_label`` (optional): the
  scenario's strain at the saved steps, the x axis of ``dembatch analyse --plot NAME
  --against strain`` (dembatch/analysis/recorded.py)

Settings never enter a job's identity: they come from ``dembatch analyse``'s options, the
experiment's ``[analysis]`` table, or (jobs made by older versions) the job's parameters
(``Setting.legacy_keys``), else the default (dembatch/analysis/pipeline.py resolves them).
"""
from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["ANALYSES", "Analysis", "Setting", "analysis_for", "format_value", "fraction_window",
           "nonnegative_int", "parse_text", "register", "settings_by_flag", "step_window"]


# --------------------------------------------------------------------------- settings

@dataclass(frozen=True)
class Setting:
    """One analysis setting.

    ``check(value)`` validates and normalises a value as given in TOML, from Python or by
    :func:`parse_text` (ValueError saying what would be valid, without the setting's name:
    the caller says where the value came from). ``flag`` is the ``dembatch analyse`` option.
    ``legacy_keys`` are the job-parameter names an older version kept this setting under and
    ``from_legacy(params)`` the value they give (``params`` holds at least one of them).
    """

    name: str
    default: object
    check: Callable[[object], object]
    help: str
    flag: str
    metavar: str = "VALUE"
    legacy_keys: tuple[str, ...] = ()
    from_legacy: Callable[[Mapping], object] | None = None

    def __post_init__(self):
        if not self.flag.startswith("--"):
            raise ValueError(f"setting {self.name!r}: flag must start with '--', "
                             f"got {self.flag!r}")
        if self.legacy_keys and self.from_legacy is None:
            raise ValueError(f"setting {self.name!r}: legacy_keys need from_legacy")


def _number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _shown(value) -> str:
    return format_value(value) if isinstance(value, (list, tuple)) else repr(value)


def fraction_window(of: str) -> Callable[[object], tuple[float, float]]:
    """A check for ``[lo, hi]``, two fractions of ``of`` with 0 <= lo < hi <= 1."""
    def check(value):
        ok = isinstance(value, (list, tuple)) and len(value) == 2 and all(map(_number, value))
        if ok:
            lo, hi = float(value[0]), float(value[1])
            ok = 0.0 <= lo < hi <= 1.0
        if not ok:
            raise ValueError(f"must be two fractions [lo, hi] of {of} with 0 <= lo < hi <= 1, "
                             f"got {_shown(value)}")
        return lo, hi
    return check


def nonnegative_int(what: str) -> Callable[[object], int]:
    """A check for an integer >= 0 (``what`` says what it counts)."""
    def check(value):
        if not _number(value) or not float(value).is_integer() or value < 0:
            raise ValueError(f"must be an integer >= 0 ({what}), got {_shown(value)}")
        return int(value)
    return check


def step_window(value) -> tuple[int, int | None] | None:
    """A check for ``[first, last]`` steps with 0 <= first < last (``last`` None or "end": to
    the end of the run); None stays None (not set)."""
    if value is None:
        return None
    ok = isinstance(value, (list, tuple)) and len(value) == 2
    if ok:
        first, last = value
        last = None if last in (None, "end") else last
        ok = (_number(first) and float(first).is_integer() and first >= 0
              and (last is None or (_number(last) and float(last).is_integer()
                                    and last > first)))
    if not ok:
        raise ValueError(f"must be [first, last] steps with 0 <= first < last (last may be "
                         f"\"end\"), got {_shown(value)}")
    return int(first), None if last is None else int(last)


def parse_text(text: str):
    """A command-line value: comma-separated numbers (``end``/``none`` -> None) as a list,
    or one number alone. Anything else is returned as the string (``check`` rejects it)."""
    def one(t: str):
        t = t.strip()
        if t.lower() in ("end", "none"):
            return None
        try:
            return int(t)
        except ValueError:
            pass
        try:
            return float(t)
        except ValueError:
            return t
    parts = [one(t) for t in str(text).split(",")]
    return parts[0] if len(parts) == 1 else parts


def format_value(value) -> str:
    """A setting's value as one would write it in TOML (``none`` for None)."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join("\"end\"" if v is None else format_value(v) for v in value) + "]"
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}" if float(f"{value:g}") == value else repr(value)
    return str(value)


# --------------------------------------------------------------------------- analyses

@dataclass(frozen=True)
class Analysis:
    """The analysis of one scenario (see the module docstring for the fields)."""

    scenario: str
    columns: tuple[str, ...]
    summary: tuple[str, ...]
    plotted: tuple[str, ...]
    labels: Mapping[str, str]
    job: Callable[[dict, Path, Mapping, Mapping], Sequence]
    window: Callable[[Mapping, Mapping], tuple | None]
    method: Callable[[list[dict]], str]
    curve_file: str
    plot_curves: Callable[[list[dict], Path, str], None]
    settings: tuple[Setting, ...] = ()
    extra: Callable[[list[dict], list[str], Path, str], list[str]] | None = None
    strain: Callable[[Mapping, Mapping], tuple] | None = None
    strain_label: str = "strain"

    def __post_init__(self):
        for what, names in (("summary", self.summary), ("plotted", self.plotted)):
            stray = [m for m in names if m not in self.columns]
            if stray:
                raise ValueError(f"analysis {self.scenario!r}: {what} metrics {stray} are not "
                                 f"among its columns")
        unlabelled = [m for m in self.columns if m not in self.labels]
        if unlabelled:
            raise ValueError(f"analysis {self.scenario!r}: no label for {unlabelled}")
        names = [s.name for s in self.settings]
        if len(set(names)) != len(names):
            raise ValueError(f"analysis {self.scenario!r}: settings named twice in {names}")
        flags = [s.flag for s in self.settings]
        if len(set(flags)) != len(flags):
            raise ValueError(f"analysis {self.scenario!r}: flags given twice in {flags}")

    def setting(self, name: str) -> Setting:
        for s in self.settings:
            if s.name == name:
                return s
        raise KeyError(name)

    def defaults(self) -> dict:
        return {s.name: s.default for s in self.settings}


#: scenario name -> its Analysis, in registration order
ANALYSES: dict[str, Analysis] = {}


def register(analysis: Analysis, *, replace: bool = False) -> Analysis:
    """Register ``analysis`` for its scenario (ValueError if one is registered already and
    ``replace`` is false). A setting's flag must mean the same setting name in every
    scenario that has it. Returns ``analysis``."""
    if analysis.scenario in ANALYSES and not replace:
        raise ValueError(f"an analysis of scenario {analysis.scenario!r} is registered already")
    for other in ANALYSES.values():
        if other.scenario == analysis.scenario:
            continue
        for s in analysis.settings:
            for o in other.settings:
                if s.flag == o.flag and s.name != o.name:
                    raise ValueError(f"flag {s.flag} is setting {o.name!r} of "
                                     f"{other.scenario!r}; {analysis.scenario!r} uses it for "
                                     f"{s.name!r}")
    ANALYSES[analysis.scenario] = analysis
    return analysis


def analysis_for(scenario: str) -> Analysis:
    """The registered analysis of ``scenario``; KeyError naming the registered ones."""
    try:
        return ANALYSES[scenario]
    except KeyError:
        raise KeyError(f"no analysis for scenario {scenario!r} (only "
                       f"{', '.join(ANALYSES) or 'none'})") from None


def settings_by_flag() -> dict[str, list[tuple[str, Setting]]]:
    """Every command-line flag -> the (scenario, setting) pairs that use it, flags sorted."""
    out: dict[str, list[tuple[str, Setting]]] = {}
    for a in ANALYSES.values():
        for s in a.settings:
            out.setdefault(s.flag, []).append((a.scenario, s))
    return dict(sorted(out.items()))
