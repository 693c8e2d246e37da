"""Figures: the helpers every scenario's curve plot uses and the generic metric-vs-parameter
plot.

Figures are made on matplotlib's Agg canvas (no display, no pyplot state) and written as PNG
atomically (jobs.jobdir.write_bytes_atomic).

- :func:`new_figure`, :func:`save_png`, :func:`job_label`, :func:`outline`, :func:`no_jobs`
- :func:`plot_metric` - one metric against the first swept non-seed parameter: mean ± sd per
  value, one line per combination of the other swept non-seed parameters, the single jobs as
  dots; against the job id (mean and sd as lines) when only seeds are swept
"""
from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from dembatch.analysis.report import fmt_g, group_rows, sort_value, stats, summarise
from jobs.jobdir import write_bytes_atomic

__all__ = ["job_label", "new_figure", "no_jobs", "outline", "plot_metric", "save_png"]


def new_figure(width=7.0, height=5.0):
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("dembatch analysis plots need matplotlib "
                          "(pip install matplotlib)") from exc
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)  # Agg canvas: no display, no pyplot state
    return fig


def save_png(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    write_bytes_atomic(path, buf.getvalue())


def job_label(r: dict) -> str:
    """``job3 (bond.cohesion=50.0, packing.seed=1)``, or the id alone."""
    if not r["varied"]:
        return str(r["job_id"])
    return f"{r['job_id']} (" + ", ".join(f"{k}={v}" for k, v in r["varied"].items()) + ")"


def no_jobs(ax, text: str = "no done jobs") -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes)


def outline():
    """A black outline for lines drawn over others."""
    from matplotlib import patheffects
    return [patheffects.withStroke(linewidth=3.5, foreground="k")]


def plot_metric(rows: list[dict], metric: str, label: str, x_name: str | None,
                other_names: list[str], path: Path, experiment: str) -> None:
    fig = new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r["metrics"] is not None]
    if not done:
        no_jobs(ax)
    elif x_name is None:
        # nothing but seeds swept: one point per job, mean and sd as lines
        ids = [str(r["job_id"]) for r in done]
        vals = np.array([r["metrics"][metric] for r in done], dtype=np.float64)
        ax.plot(range(len(ids)), vals, "o")
        mean, sd, _ = stats(list(vals))
        if math.isfinite(mean):
            ax.axhline(mean, color="k", lw=1, label=f"mean {fmt_g(mean)}")
            if math.isfinite(sd):
                ax.axhspan(mean - sd, mean + sd, color="k", alpha=0.1,
                           label=f"± sd {fmt_g(sd)}")
            ax.legend(fontsize="small")
        ax.set_xticks(range(len(ids)))
        ax.set_xticklabels(ids, rotation=45 if len(ids) > 6 else 0, ha="right"
                           if len(ids) > 6 else "center")
        ax.set_xlabel("job")
    else:
        xs_all = sorted({r["varied"].get(x_name) for r in done}, key=sort_value)
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs_all)
        pos = {v: (float(v) if numeric else i) for i, v in enumerate(xs_all)}
        for key, members in group_rows(done, other_names):
            pts_x = [pos[r["varied"].get(x_name)] for r in members]
            pts_y = [r["metrics"][metric] for r in members]
            summary = summarise(members, [x_name], (metric,))
            mx = [pos[s["key"][0]] for s in summary]
            my = [s[metric][0] for s in summary]
            sd = [s[metric][1] if math.isfinite(s[metric][1]) else 0.0 for s in summary]
            name = ", ".join(f"{n}={v}" for n, v in zip(other_names, key)) or "mean ± sd"
            line = ax.errorbar(mx, my, yerr=sd, marker="o", capsize=4, label=name)
            ax.plot(pts_x, pts_y, ".", alpha=0.4, color=line[0].get_color())
        if not numeric:
            ax.set_xticks(list(pos.values()))
            ax.set_xticklabels([str(v) for v in xs_all])
        ax.set_xlabel(x_name)
        ax.legend(fontsize="small")
    ax.set_ylabel(label)
    ax.set_title(f"{experiment}: {label}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
