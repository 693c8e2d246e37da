"""Fragments and cracks of a job from its snapshots (``snapshots.h5``, engine/snapshots.py;
docs/snapshot-format.md), for the scenario analyses (ucs): the numbers and the figures.

- :func:`job_fracture` - from the job's last snapshot: its fragments (engine.fragments:
  connected components of the particles still bonded) and its cracks (every broken bond, at
  the particles' final positions, with its step of breaking), or None with the reason when
  the job has no snapshots
- :func:`cracks_at` - the number of cracks at given steps (from the breaking steps: every
  bond broken at a step <= s)
- :func:`plot_fragment_sizes`, :func:`plot_crack_map`, :func:`plot_cracks_strain` - figures
- :func:`write_tables` - per job: fragments.csv (the fragments at the last snapshot),
  fragments_history.csv (per snapshot: fragments, largest fraction, cracks), cracks.csv and
  cracks.vtu (ESyS fracextract's .vtu layout: points with time, radius = size, distance,
  normal, tag)
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dembatch.analysis.plots import job_label, new_figure, no_jobs, save_png

__all__ = ["JobFracture", "NO_SNAPSHOTS", "cracks_at", "job_fracture", "plot_crack_map",
           "plot_cracks_strain", "plot_fragment_sizes"]

NO_SNAPSHOTS = ("no snapshots.h5: no fragments or cracks (set [run] snapshot_every > 0 in "
                "experiment.toml)")


@dataclass
class JobFracture:
    step: int           # of the last snapshot
    time: float
    fragments: object   # engine.fragments.Fragments
    cracks: object      # engine.fragments.Cracks (at the final positions)
    dt: float
    n_bonds: int        # every bond listed (intact + broken)
    pos: np.ndarray     # final particle positions (context for the crack map)
    history: list       # per snapshot: (step, time, n_fragments, largest_fraction, n_cracks)


def job_fracture(job_dir) -> tuple[JobFracture | None, str | None]:
    """Fragments and cracks at the job's last snapshot: ``(JobFracture, None)``, or
    ``(None, reason)`` without a snapshot file or snapshot."""
    from engine.fragments import find_cracks, find_fragments
    from engine.snapshots import FILENAME, SnapshotError, SnapshotReader

    path = Path(job_dir) / FILENAME
    if not path.exists():
        return None, NO_SNAPSHOTS
    try:
        r = SnapshotReader(path)
        if len(r.steps) == 0:
            return None, f"{FILENAME} holds no snapshot: no fragments or cracks"
        history = []
        for step in r.steps:
            s = r.snapshot(int(step))
            pairs = np.stack([s["bond_id1"], s["bond_id2"]], axis=1).reshape(-1, 2)
            f = find_fragments(s["id"], pairs, masses=s["mass"], broken=s["bond_broken"])
            history.append((s["step"], s["time"], f.n, f.largest_fraction(),
                            int((s["bond_broken"] >= 0).sum())))
    except (SnapshotError, OSError, KeyError) as exc:
        return None, f"snapshots unreadable, no fragments or cracks: {exc}"
    pairs = np.stack([s["bond_id1"], s["bond_id2"]], axis=1).reshape(-1, 2)
    broken = np.asarray(s["bond_broken"], dtype=np.int64)
    frag = find_fragments(s["id"], pairs, masses=s["mass"], radii=s["rad"], broken=broken)
    tags = np.array([g.get("tag", -1) for g in r.bond_groups], dtype=np.int64)
    btag = tags[s["bond_group"]] if len(tags) else None
    cr = find_cracks(s["id"], s["pos"], s["rad"], pairs, broken, btag)
    dt = float(r.attrs.get("dt", np.nan))
    return JobFracture(step=s["step"], time=s["time"], fragments=frag, cracks=cr, dt=dt,
                       n_bonds=int(pairs.shape[0]), pos=np.asarray(s["pos"]),
                       history=history), None


def cracks_at(cracks, steps) -> np.ndarray:
    """How many of ``cracks`` had broken by each of ``steps`` (breaking step <= s)."""
    b = np.sort(np.asarray(cracks.step, dtype=np.int64))
    return np.searchsorted(b, np.asarray(steps, dtype=np.int64), side="right")


def plot_fragment_sizes(fr: JobFracture, path: Path, title: str) -> None:
    """Fragment-size distribution: number of fragments per particle-count bin (log bins of
    ratio 2) and the cumulative mass fraction in fragments up to a size."""
    f = fr.fragments
    fig = new_figure(9.0, 4.0)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    if f.n == 0:
        no_jobs(ax1, "no particles")
        no_jobs(ax2, "no particles")
    else:
        top = int(np.ceil(np.log2(max(int(f.count.max()), 1)))) + 1
        edges = 2.0 ** np.arange(0, top + 1)
        hist, _ = np.histogram(f.count, bins=edges)
        ax1.bar(edges[:-1], hist, width=np.diff(edges), align="edge", edgecolor="k",
                alpha=0.7)
        ax1.set_xscale("log", base=2)
        ax1.set_xlabel("fragment size (particles)")
        ax1.set_ylabel("number of fragments")
        order = np.argsort(f.count, kind="stable")
        tot = f.mass.sum()
        frac = np.cumsum(f.mass[order]) / tot if tot > 0 else np.cumsum(f.count[order]) / \
            f.count.sum()
        ax2.step(f.count[order], frac, where="post")
        ax2.set_xscale("log")
        ax2.set_ylim(0, 1.02)
        ax2.set_xlabel("fragment size (particles)")
        ax2.set_ylabel("cumulative mass fraction")
        ax2.text(0.03, 0.95, f"{f.n} fragments, largest {f.largest_fraction():.3g} of mass",
                 transform=ax2.transAxes, va="top", fontsize="small")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{title}: fragments at step {fr.step}")
    fig.tight_layout()
    save_png(fig, path)


def plot_crack_map(fr: JobFracture, path: Path, title: str) -> None:
    """Broken bonds at the end in two orthogonal projections (x-y and z-y; y is the loading
    axis of the ucs scenario), coloured by breaking time; grey dots: particle centres."""
    c = fr.cracks
    fig = new_figure(9.0, 5.0)
    axes = [fig.add_subplot(1, 2, k) for k in (1, 2)]
    t = c.step * fr.dt if np.isfinite(fr.dt) else c.step.astype(float)
    sc = None
    for ax, (i, name) in zip(axes, ((0, "x"), (2, "z"))):
        ax.plot(fr.pos[:, i], fr.pos[:, 1], ".", color="0.8", ms=2, zorder=1)
        if c.n:
            sc = ax.scatter(c.position[:, i], c.position[:, 1], c=t, s=12, cmap="viridis",
                            zorder=2, edgecolors="none")
        ax.set_xlabel(name)
        ax.set_ylabel("y")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"{name}-y projection", fontsize="small")
    if sc is not None:
        cb = fig.colorbar(sc, ax=axes, shrink=0.8)
        cb.set_label("breaking time" if np.isfinite(fr.dt) else "breaking step")
    else:
        no_jobs(axes[0], "no broken bonds")
    fig.suptitle(f"{title}: {c.n} broken bonds of {fr.n_bonds} at step {fr.step}")
    save_png(fig, path)


def plot_cracks_strain(rows: list[dict], path: Path, experiment: str, strain_label: str) -> None:
    """Number of cracks against strain, one line per job with snapshots."""
    fig = new_figure()
    ax = fig.add_subplot()
    done = [r for r in rows if r.get("cracks_curve") is not None]
    for r in done:
        strain, n = r["cracks_curve"]
        ax.plot(strain, n, lw=1.0, label=job_label(r))
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        no_jobs(ax, "no done jobs with snapshots")
    ax.set_xlabel(strain_label)
    ax.set_ylabel("cracks (broken bonds)")
    ax.set_title(f"{experiment}: cracks against strain")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)


def write_tables(fr: JobFracture, d: Path) -> None:
    """fragments.csv, fragments_history.csv, cracks.csv and cracks.vtu into directory ``d``."""
    from dembatch.analysis.report import csv_text
    from engine.compat.esys_tools import cracks_vtu
    from jobs.jobdir import write_text_atomic

    f, c = fr.fragments, fr.cracks
    centre = f.centre(fr.pos)
    write_text_atomic(d / "fragments.csv", csv_text(
        ["fragment", "particles", "mass", "volume", "x", "y", "z"],
        ([k, int(f.count[k]), float(f.mass[k]), float(f.volume[k]), *map(float, centre[k])]
         for k in range(f.n))))
    write_text_atomic(d / "fragments_history.csv", csv_text(
        ["step", "time", "n_fragments", "largest_fragment_fraction", "cracks"],
        ([int(a), float(b), int(n), float(x), int(k)] for a, b, n, x, k in fr.history)))
    t = c.step * fr.dt
    write_text_atomic(d / "cracks.csv", csv_text(
        ["x", "y", "z", "nx", "ny", "nz", "size", "distance", "step", "time", "id1", "id2",
         "tag"],
        ([*map(float, c.position[k]), *map(float, c.normal[k]), float(c.size[k]),
          float(c.distance[k]), int(c.step[k]), float(t[k]), int(c.id1[k]), int(c.id2[k]),
          int(c.tag[k])] for k in range(c.n))))
    write_text_atomic(d / "cracks.vtu", cracks_vtu(c))
