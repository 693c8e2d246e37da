"""Report writing: results.csv, summary.csv and summary.md, with the grouping and statistics
behind them.

- results.csv: one row per job - job_id, the varied parameters (one column each), the
  scenario's metric columns (empty unless analysed), status, hash, dembatch_version,
  git_commit, steps, ranks, window, settings (the analysis settings used, ``name=value``
  pairs), note
- summary.csv: per group of the swept parameters other than packing.seed: the group's values,
  n (analysed jobs), n_jobs, ``<metric>_mean`` and ``<metric>_sd`` of each summarised metric,
  window, jobs
- summary.md: the same as a Markdown table (mean ± sd), the method sentence, the settings line,
  extra lines of the scenario (e.g. the Beverloo fit) and the notes

Cells: '' for None, floats with full precision (``repr``; 'nan' for NaN). Statistics: mean and
sample sd (ddof=1; NaN for fewer than 2) over the finite values; NaN values are left out and
counted in the notes. Every file is written atomically (jobs.jobdir.write_text_atomic).
"""
from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from jobs.jobdir import write_text_atomic

SEED_PARAM = "packing.seed"

#: results.csv columns after the metrics (the provenance of each row)
PROVENANCE = ("dembatch_version", "git_commit", "steps", "ranks", "window", "settings")

__all__ = ["PROVENANCE", "SEED_PARAM", "csv_text", "fmt_cell", "fmt_g", "group_rows",
           "sort_value", "stats", "summarise", "summary_md", "varied_names", "window_str",
           "write_results", "write_summary_csv"]


def fmt_cell(v) -> str:
    """A CSV cell: '' for None, repr for floats (full precision, 'nan'), str otherwise."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (np.floating, np.integer)):
        return repr(v.item())
    return str(v)


def window_str(window) -> str:
    """``lo-hi`` of a window: fractions as %g, steps as integers, an open end as "end"."""
    if window is None:
        return ""

    def one(v):
        if v is None:
            return "end"
        if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
            return str(int(v))
        return f"{v:g}"
    return f"{one(window[0])}-{one(window[1])}"


def csv_text(header: Sequence[str], rows: Iterable[Sequence]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([fmt_cell(v) for v in r])
    return buf.getvalue()


def fmt_g(v: float) -> str:
    """A number for Markdown: 4 significant digits, 'nan' for non-finite values."""
    return "nan" if not math.isfinite(v) else f"{v:.4g}"


def varied_names(rows: list[dict]) -> list[str]:
    """The varied parameter names of the rows, in first-seen order."""
    names: list[str] = []
    for r in rows:
        for k in r["varied"]:
            if k not in names:
                names.append(k)
    return names


def sort_value(v):
    """Sort key mixing numbers and other values (numbers first)."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (0, float(v), "")
    return (1, 0.0, str(v))


def group_rows(rows: list[dict], group_names: list[str]) -> list[tuple[tuple, list[dict]]]:
    """Rows grouped by their values of ``group_names``, groups sorted by those values."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        key = tuple(r["varied"].get(n) for n in group_names)
        groups.setdefault(key, []).append(r)
    return sorted(groups.items(), key=lambda kv: [sort_value(v) for v in kv[0]])


def stats(values: list[float]) -> tuple[float, float, int]:
    """Mean and sample sd (ddof=1; NaN for fewer than 2) of the finite values, and how many
    values were not finite."""
    arr = np.asarray(values, dtype=np.float64)
    fin = arr[np.isfinite(arr)]
    mean = float(fin.mean()) if len(fin) else math.nan
    sd = float(fin.std(ddof=1)) if len(fin) >= 2 else math.nan
    return mean, sd, int(len(arr) - len(fin))


def summarise(rows: list[dict], group_names: list[str], metrics: Sequence[str]) -> list[dict]:
    """Per group: key, n (analysed), n_jobs, jobs, windows, excluded (NaN counts) and
    ``(mean, sd)`` of each metric."""
    out = []
    for key, members in group_rows(rows, group_names):
        done = [r for r in members if r["metrics"] is not None]
        s = {"key": key, "n": len(done), "n_jobs": len(members),
             "jobs": [r["job_id"] for r in members], "excluded": {},
             "windows": list(dict.fromkeys(window_str(r["provenance"]["window"])
                                           for r in members))}
        for m in metrics:
            mean, sd, bad = stats([r["metrics"][m] for r in done])
            s[m] = (mean, sd)
            if bad:
                s["excluded"][m] = bad
        out.append(s)
    return out


def write_results(path: Path, rows: list[dict], varied: list[str],
                  columns: Sequence[str]) -> None:
    """results.csv (see the module docstring)."""
    header = ["job_id"] + varied + list(columns) + ["status", "hash"] + list(PROVENANCE)
    header.append("note")
    table = []
    for r in rows:
        m = r["metrics"] or {}
        p = r["provenance"]
        table.append([r["job_id"]] + [r["varied"].get(n) for n in varied]
                     + [m.get(k) for k in columns] + [r["status"], r["hash"]]
                     + [p["dembatch_version"], p["git_commit"], p["steps"], p["ranks"],
                        window_str(p["window"]), p["settings"], r["note"]])
    write_text_atomic(path, csv_text(header, table))


def write_summary_csv(path: Path, summary: list[dict], group_names: list[str],
                      metrics: Sequence[str]) -> None:
    """summary.csv (see the module docstring)."""
    header = list(group_names) + ["n", "n_jobs"]
    for m in metrics:
        header += [f"{m}_mean", f"{m}_sd"]
    header += ["window", "jobs"]
    table = []
    for s in summary:
        cells = list(s["key"]) + [s["n"], s["n_jobs"]]
        for m in metrics:
            cells += list(s[m])
        cells += [" ".join(s["windows"]), " ".join(map(str, s["jobs"]))]
        table.append(cells)
    write_text_atomic(path, csv_text(header, table))


def summary_md(experiment: str, rows: list[dict], summary: list[dict],
               group_names: list[str], metrics: Sequence[str], method: str,
               settings_line: str | None = None, extra: Sequence[str] = ()) -> str:
    """The text of summary.md."""
    n_done = sum(r["metrics"] is not None for r in rows)
    lines = [f"# {experiment}: summary", "",
             f"{len(rows)} job(s), {n_done} analysed; {method}; mean ± sd (sample sd) "
             f"over the analysed jobs of each group"
             + (f", grouped by {', '.join(group_names)}" if group_names else "") + ".", ""]
    if settings_line:
        lines += [settings_line, ""]
    header = list(group_names) + ["n"] + list(metrics)
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "|".join("---" for _ in header) + "|")
    for s in summary:
        cells = [str(v) for v in s["key"]] + [f"{s['n']}/{s['n_jobs']}"]
        cells += [f"{fmt_g(s[m][0])} ± {fmt_g(s[m][1])}" if s["n"] else "-" for m in metrics]
        lines.append("| " + " | ".join(cells) + " |")
    notes = [f"- {r['job_id']}: {r['note']}" for r in rows if r["note"]]
    for s in summary:
        for m, bad in s["excluded"].items():
            label = ", ".join(f"{n}={v}" for n, v in zip(group_names, s["key"])) or "all"
            notes.append(f"- {label}: {bad} NaN {m} value(s) left out of the mean")
    if extra:
        lines += [""] + list(extra)
    if notes:
        lines += ["", "Notes:", ""] + notes
    return "\n".join(lines) + "\n"
