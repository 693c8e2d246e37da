"""Analysis of scenario hopper (the quarter-symmetry hopper, tutorial section 3.1): discharge
curve, steady discharge rate, t50/t90, bulk density, and for sweeps over outlet.size a fit of
Beverloo's law.

Setting (an experiment's ``[analysis]`` table, or ``dembatch analyse --fit-window lo,hi``):

- ``fit_window = [0.2, 0.8]``: the discharge rate is the slope of the discharged mass against
  time over the rows whose mass lies within these fractions of the final discharged mass
  (0 <= lo < hi <= 1). Jobs made before it became a setting kept it as the job parameters
  ``analysis.fit_start`` / ``analysis.fit_end``; those are used when neither the command line
  nor the experiment's ``[analysis]`` table gives one.

results.csv columns: discharge_rate, t50, t90, discharged_mass, discharged_count,
bulk_density, symmetry, fit_t_start, fit_t_end, fit_points (the first four summarised,
discharge_rate plotted); curves: discharge.png; with outlet.size swept: beverloo.csv,
beverloo.md and beverloo.png (one fit per combination of the swept parameters that do not
enter the law; fitted when >= 3 distinct outlet sizes have a valid rate).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from dembatch.analysis.plots import job_label, new_figure, no_jobs, save_png
from dembatch.analysis.registry import Analysis, Setting, fraction_window, register
from dembatch.analysis.report import SEED_PARAM, csv_text, fmt_g, group_rows, window_str
from dembatch.analysis.series import (
    as_series,
    get_series,
    param,
    read_series,
    read_series_attrs,
)
from jobs.jobdir import write_text_atomic

__all__ = ["DEFAULT_FIT_WINDOW", "beverloo_fit", "beverloo_law", "bulk_density",
           "hopper_curve", "hopper_metrics"]

DEFAULT_FIT_WINDOW = (0.2, 0.8)
DEFAULT_GRAVITY = 9.81
BEVERLOO_PARAM = "outlet.size"
#: swept parameters that enter Beverloo's law itself (not a reason for a separate fit)
BEVERLOO_LAW_PARAMS = (BEVERLOO_PARAM, SEED_PARAM, "packing.min_radius", "packing.max_radius",
                       "gravity", "packing.bulk_density", "symmetry")

FIT_WINDOW = Setting(
    name="fit_window", default=DEFAULT_FIT_WINDOW,
    check=fraction_window("the final discharged mass"), flag="--fit-window", metavar="LO,HI",
    help="hopper: fractions of the final discharged mass bounding the discharge-rate fit "
         "[default: 0.2,0.8].",
    legacy_keys=("analysis.fit_start", "analysis.fit_end"),
    from_legacy=lambda params: [params.get("analysis.fit_start", DEFAULT_FIT_WINDOW[0]),
                                params.get("analysis.fit_end", DEFAULT_FIT_WINDOW[1])])


def check_fit_window(fit_window) -> tuple[float, float]:
    """``fit_window`` as ``(lo, hi)``; ValueError naming it unless 0 <= lo < hi <= 1."""
    try:
        return FIT_WINDOW.check(fit_window)
    except ValueError as exc:
        raise ValueError(f"fit_window {exc}") from None


def hopper_curve(series, params: Mapping) -> dict:
    """Discharged count and mass against time: ``{"steps", "time", "count", "mass"}`` from
    the ``discharge`` series (2 columns: number and mass of the particles below the floor,
    cumulative); time = step * time.dt."""
    series = as_series(series)
    steps, values = get_series(series, "discharge", 2)
    if len(steps) == 0:
        raise ValueError("series 'discharge' is empty")
    dt = param(params, "time.dt")
    return {"steps": steps, "time": steps * dt, "count": values[:, 0].copy(),
            "mass": values[:, 1].copy()}


def _first_crossing(time: np.ndarray, y: np.ndarray, target: float) -> float:
    """First time y reaches target (linear interpolation between rows); NaN if never."""
    idx = np.nonzero(y >= target)[0]
    if len(idx) == 0:
        return math.nan
    i = int(idx[0])
    if i == 0 or y[i] == y[i - 1]:
        return float(time[i])
    return float(time[i - 1] + (target - y[i - 1]) * (time[i] - time[i - 1]) / (y[i] - y[i - 1]))


def hopper_metrics(curve: Mapping, fit_window=DEFAULT_FIT_WINDOW,
                   initial_mass: float | None = None) -> dict:
    """Discharge metrics of one :func:`hopper_curve`.

    - ``discharge_rate``: least-squares slope (with intercept) of mass against time over the
      rows whose discharged mass lies in [fit_window[0], fit_window[1]] x the final discharged
      mass; ``fit_points`` how many rows, ``fit_t_start``/``fit_t_end`` their first and last
      time; fewer than 3 rows (or no time spread, or nothing discharged) gives NaN and
      ``rate_reason``
    - ``t50``, ``t90``: first times at which 50 % / 90 % of the reference mass have passed
      (linear interpolation between rows); the reference is ``initial_mass`` if given (> 0),
      else the final discharged mass; NaN with ``t_reason`` if not reached
    - ``discharged_mass``, ``discharged_count``: final values; ``reference_mass``, its
      ``reference`` ("initial mass" / "final discharged mass"); ``window``: the fit fractions
    """
    lo, hi = check_fit_window(fit_window)
    time = np.asarray(curve["time"], dtype=np.float64)
    mass = np.asarray(curve["mass"], dtype=np.float64)
    count = np.asarray(curve["count"], dtype=np.float64)
    if not np.all(np.isfinite(mass)) or not np.all(np.isfinite(time)):
        raise ValueError("discharge series has non-finite values")
    final = float(mass[-1])
    out = {"discharge_rate": math.nan, "fit_points": 0, "fit_t_start": math.nan,
           "fit_t_end": math.nan, "rate_reason": None, "t50": math.nan, "t90": math.nan,
           "t_reason": None, "discharged_mass": final, "discharged_count": float(count[-1]),
           "window": (lo, hi)}
    use_initial = initial_mass is not None and math.isfinite(initial_mass) and initial_mass > 0
    ref = float(initial_mass) if use_initial else final
    out["reference_mass"] = ref
    out["reference"] = "initial mass" if use_initial else "final discharged mass"
    if not final > 0:
        out["rate_reason"] = "nothing discharged"
    else:
        sel = (mass >= lo * final) & (mass <= hi * final)
        x, y = time[sel], mass[sel]
        out["fit_points"] = int(len(x))
        if len(x):
            out["fit_t_start"], out["fit_t_end"] = float(x[0]), float(x[-1])
        if len(x) < 3:
            out["rate_reason"] = (f"only {len(x)} row(s) with discharged mass in [{lo:g}, "
                                  f"{hi:g}] x final (need >= 3; save more often)")
        elif np.ptp(x) == 0:
            out["rate_reason"] = "no time spread in the rate fit window"
        else:
            dx = x - x.mean()
            out["discharge_rate"] = float(np.dot(dx, y - y.mean()) / np.dot(dx, dx))
    reasons = []
    for frac, key in ((0.5, "t50"), (0.9, "t90")):
        if ref > 0:
            out[key] = _first_crossing(time, mass, frac * ref)
        if not math.isfinite(out[key]):
            reasons.append(f"{key}: {frac:.0%} of the {out['reference']} ({ref:.6g}) not "
                           f"reached by t = {time[-1]:.6g} (discharged {final:.6g})")
    out["t_reason"] = "; ".join(reasons) or None
    return out


def bulk_density(attrs: Mapping | None, params: Mapping) -> tuple[float, str | None]:
    """Bulk density and where it came from: the ``discharge`` series group's attributes
    ``initial_mass`` / ``initial_volume`` if present (``attrs`` is that group's attrs),
    else the parameter ``packing.bulk_density``; ``(nan, None)`` if neither."""
    attrs = attrs or {}
    m, v = attrs.get("initial_mass"), attrs.get("initial_volume")
    if m is not None and v is not None and float(v) > 0:
        return float(m) / float(v), "series attrs initial_mass/initial_volume"
    if params.get("packing.bulk_density") is not None:
        return float(params["packing.bulk_density"]), "param packing.bulk_density"
    return math.nan, None


def _symmetry(params: Mapping) -> float:
    return float(params.get("symmetry") or 1)


def _gravity(params: Mapping) -> float:
    g = params.get("gravity", DEFAULT_GRAVITY)
    if isinstance(g, (list, tuple)):
        return float(np.linalg.norm(np.asarray(g, dtype=np.float64)))
    return abs(float(g))


def beverloo_law(D, d, rho_b, g, C: float, k: float) -> np.ndarray:
    """Beverloo's law ``W = C * rho_b * sqrt(g) * (D - k d)^(5/2)`` (0 where D <= k d)."""
    D, d, rho_b, g = (np.asarray(a, dtype=np.float64) for a in (D, d, rho_b, g))
    return C * rho_b * np.sqrt(g) * np.clip(D - k * d, 0.0, None) ** 2.5


def beverloo_fit(D, d, W, rho_b, g) -> dict:
    """Least-squares fit of Beverloo's law to mass discharge rates ``W`` (full hopper) at
    outlet sizes ``D``, mean particle diameters ``d``, bulk densities ``rho_b`` and gravities
    ``g`` (arrays of one length, or scalars for the last three).

    For fixed k the law is linear in C, so C(k) = sum(a W) / sum(a^2) with
    a = rho_b sqrt(g) (D - k d)^2.5 and the residual is a function of k alone; k is scanned
    over [0, min(D/d)) and refined by golden-section search (numpy only). Returns ``C``,
    ``k``, ``C_se``/``k_se`` (standard errors from the Jacobian at the optimum; NaN with 2
    points), ``rss`` (sum of squared residuals), ``rms_rel`` (rms of residual / W),
    ``n_points``, ``n_sizes``, ``k_max`` and ``reason`` (None, or why the fit is suspect /
    missing: fewer than 3 outlet sizes, k at a bound of the scan).
    """
    D = np.asarray(D, dtype=np.float64).reshape(-1)
    n = len(D)
    d, W, rho_b, g = (np.broadcast_to(np.asarray(a, dtype=np.float64), (n,)).astype(np.float64)
                      for a in (d, W, rho_b, g))
    out = {"C": math.nan, "k": math.nan, "C_se": math.nan, "k_se": math.nan, "rss": math.nan,
           "rms_rel": math.nan, "n_points": n, "n_sizes": int(len(np.unique(D))),
           "k_max": math.nan, "reason": None}
    ok = np.isfinite(D) & np.isfinite(d) & np.isfinite(W) & np.isfinite(rho_b) & np.isfinite(g)
    if not ok.all():
        raise ValueError("beverloo_fit: non-finite input")
    if out["n_sizes"] < 3:
        out["reason"] = f"only {out['n_sizes']} outlet size(s) (need >= 3)"
        return out
    if not (np.all(d > 0) and np.all(D > 0) and np.all(rho_b > 0) and np.all(g > 0)):
        raise ValueError("beverloo_fit: D, d, rho_b and g must be > 0")
    pre = rho_b * np.sqrt(g)
    k_max = float(np.min(D / d))
    out["k_max"] = k_max

    def fit(k):
        a = pre * np.clip(D - k * d, 0.0, None) ** 2.5
        aa = float(np.dot(a, a))
        C = float(np.dot(a, W) / aa) if aa > 0 else 0.0
        r = W - C * a
        return float(np.dot(r, r)), C

    hi = k_max * (1.0 - 1e-12)
    grid = np.linspace(0.0, hi, 4001)
    rss = np.array([fit(k)[0] for k in grid])
    j = int(np.argmin(rss))
    a, b = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
    phi = (math.sqrt(5.0) - 1.0) / 2.0
    x1, x2 = b - phi * (b - a), a + phi * (b - a)
    f1, f2 = fit(x1)[0], fit(x2)[0]
    for _ in range(200):
        if b - a <= 1e-15 * max(1.0, abs(b)):
            break
        if f1 <= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - phi * (b - a)
            f1 = fit(x1)[0]
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + phi * (b - a)
            f2 = fit(x2)[0]
    cands = [(fit(x)[0], x) for x in (x1, x2, a, b, grid[j])]
    best_rss, k = min(cands)
    best_rss, C = fit(k)
    out.update(C=C, k=float(k), rss=best_rss,
               rms_rel=float(np.sqrt(np.mean(((W - beverloo_law(D, d, rho_b, g, C, k)) / W)
                                             ** 2))))
    if j == 0 or j == len(grid) - 1:
        out["reason"] = (f"k at the bound of the scan [0, {k_max:.6g}) (law may not fit "
                         f"these points)")
    if n > 2:
        base = np.clip(D - k * d, 0.0, None)
        jac = np.column_stack([pre * base ** 2.5, -2.5 * C * pre * base ** 1.5 * d])
        try:
            cov = np.linalg.inv(jac.T @ jac) * best_rss / (n - 2)
            out["C_se"], out["k_se"] = (float(math.sqrt(max(v, 0.0))) for v in np.diag(cov))
        except np.linalg.LinAlgError:
            pass
    return out



# --------------------------------------------------------------------------- Beverloo

def _beverloo_fits(rows: list[dict], varied: list[str]) -> tuple[list[dict], list[str]]:
    """Beverloo fits of a hopper sweep, one per combination of the swept parameters that do
    not enter the law; the group names."""
    group_names = [n for n in varied if n not in BEVERLOO_LAW_PARAMS]
    fits = []
    for key, members in group_rows(rows, group_names):
        points, skipped = [], []
        for r in members:
            m = r["metrics"]
            if m is None:
                continue
            vals = {"D": m["outlet_size"], "d": m["mean_diameter"], "rho_b": m["bulk_density"],
                    "g": m["gravity"], "W_measured": m["discharge_rate"]}
            bad = [k for k, v in vals.items() if not (math.isfinite(v) and v > 0)]
            if bad:
                skipped.append(f"{r['job_id']}: no valid {', '.join(bad)}")
                continue
            vals["symmetry"] = m["symmetry"]
            vals["W"] = vals["W_measured"] * m["symmetry"]
            vals["job_id"] = r["job_id"]
            points.append(vals)
        if points:
            fit = beverloo_fit([p["D"] for p in points], [p["d"] for p in points],
                               [p["W"] for p in points], [p["rho_b"] for p in points],
                               [p["g"] for p in points])
        else:
            fit = beverloo_fit([], [], [], [], [])
        if math.isfinite(fit["C"]):
            for p in points:
                p["W_fit"] = float(beverloo_law(p["D"], p["d"], p["rho_b"], p["g"], fit["C"],
                                                fit["k"]))
        syms = sorted({p["symmetry"] for p in points})
        fits.append({"key": key, "points": points, "fit": fit, "skipped": skipped,
                     "symmetry_str": "/".join(f"{v:g}" for v in syms) or "1"})
    return fits, group_names


def _write_beverloo(out: Path, experiment: str, fits: list[dict], group_names: list[str]):
    header = list(group_names) + ["C", "k", "C_se", "k_se", "rss", "rms_rel_residual",
                                  "n_points", "n_sizes", "job_id", BEVERLOO_PARAM,
                                  "mean_diameter", "bulk_density", "gravity", "symmetry",
                                  "W_measured", "W", "W_fit", "residual", "note"]
    table = []
    lines = [f"# {experiment}: Beverloo's law", "",
             "W = C * rho_b * sqrt(g) * (D - k*d)^(5/2), W the mass discharge rate of the full "
             "hopper (the measured rate x symmetry), rho_b the bulk density, d the mean "
             "particle diameter (packing.min_radius + packing.max_radius), D = outlet.size; "
             "least squares in W (C linear for fixed k, k by scan and golden-section search "
             "over [0, min D/d)).", ""]
    fh = list(group_names) + ["C", "k", "C_se", "k_se", "rss", "rms rel. residual", "points",
                              "sizes", "symmetry", "note"]
    lines += ["| " + " | ".join(fh) + " |", "|" + "|".join("---" for _ in fh) + "|"]
    for f in fits:
        fit = f["fit"]
        common = [fit["C"], fit["k"], fit["C_se"], fit["k_se"], fit["rss"], fit["rms_rel"],
                  fit["n_points"], fit["n_sizes"]]
        for p in f["points"]:
            w_fit = p.get("W_fit", math.nan)
            table.append(list(f["key"]) + common
                         + [p["job_id"], p["D"], p["d"], p["rho_b"], p["g"], p["symmetry"],
                            p["W_measured"], p["W"], w_fit, p["W"] - w_fit, fit["reason"]])
        lines.append("| " + " | ".join([str(v) for v in f["key"]]
                                       + [fmt_g(v) for v in common[:6]]
                                       + [str(fit["n_points"]), str(fit["n_sizes"]),
                                          f["symmetry_str"], fit["reason"] or ""]) + " |")
    lines += ["", "Points:", "",
              "| " + " | ".join(list(group_names) + ["job", "D", "d", "rho_b", "g", "symmetry",
                                                     "W measured", "W", "W fit"]) + " |",
              "|" + "|".join("---" for _ in range(len(group_names) + 9)) + "|"]
    for f in fits:
        for p in f["points"]:
            lines.append("| " + " | ".join(
                [str(v) for v in f["key"]] + [str(p["job_id"])]
                + [fmt_g(p[k]) for k in ("D", "d", "rho_b", "g", "symmetry", "W_measured", "W")]
                + [fmt_g(p.get("W_fit", math.nan))]) + " |")
    skipped = [s for f in fits for s in f["skipped"]]
    if skipped:
        lines += ["", "Left out:", ""] + [f"- {s}" for s in skipped]
    write_text_atomic(out / "beverloo.csv", csv_text(header, table))
    write_text_atomic(out / "beverloo.md", "\n".join(lines) + "\n")
    _plot_beverloo(fits, group_names, out / "beverloo.png", experiment)


def _beverloo_lines(fits: list[dict], group_names: list[str]) -> list[str]:
    lines = ["Beverloo (beverloo.md): "]
    parts = []
    for f in fits:
        fit = f["fit"]
        name = ", ".join(f"{n}={v}" for n, v in zip(group_names, f["key"])) or "all"
        if math.isfinite(fit["C"]):
            parts.append(f"{name}: C = {fmt_g(fit['C'])}, k = {fmt_g(fit['k'])} "
                         f"({fit['n_points']} points, {fit['n_sizes']} sizes, rms rel. residual "
                         f"{fmt_g(fit['rms_rel'])})" + (f" - {fit['reason']}" if fit["reason"]
                                                     else ""))
        else:
            parts.append(f"{name}: not fitted ({fit['reason'] or 'no points'})")
    return [lines[0] + "; ".join(parts) + "."]



# --------------------------------------------------------------------------- plots

def _plot_discharge(rows: list[dict], path: Path, experiment: str) -> None:
    """Discharged mass (top) and count (bottom) against time, one line per job."""
    fig = new_figure(7.0, 7.0)
    ax, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    done = [r for r in rows if r["curve"] is not None]
    for r in done:
        c, m = r["curve"], r["metrics"]
        line = ax.plot(c["time"], c["mass"], lw=1.0, label=job_label(r))
        ax2.plot(c["time"], c["count"], lw=1.0, color=line[0].get_color())
        if m is not None and math.isfinite(m["discharge_rate"]):
            t = np.array([m["fit_t_start"], m["fit_t_end"]])
            sel = (c["time"] >= t[0]) & (c["time"] <= t[1])
            y0 = float(np.mean(c["mass"][sel]) - m["discharge_rate"] * np.mean(c["time"][sel]))
            ax.plot(t, y0 + m["discharge_rate"] * t, "--", lw=2.0, color=line[0].get_color())
    if done:
        ax.legend(fontsize="x-small", ncol=1 if len(done) <= 12 else 2)
    else:
        no_jobs(ax)
    ax.set_ylabel("discharged mass")
    ax.set_title(f"{experiment}: discharge (dashed: rate fit)")
    ax2.set_xlabel("time")
    ax2.set_ylabel("discharged particles")
    for a in (ax, ax2):
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)


def _plot_beverloo(fits: list[dict], group_names: list[str], path: Path,
                   experiment: str) -> None:
    fig = new_figure()
    ax = fig.add_subplot()
    for f in fits:
        pts = f["points"]
        D = np.array([p["D"] for p in pts])
        W = np.array([p["W"] for p in pts])
        name = ", ".join(f"{n}={v}" for n, v in zip(group_names, f["key"])) or "jobs"
        line = ax.plot(D, W, "o", label=f"{name} (W = {f['symmetry_str']} x measured)")
        fit = f["fit"]
        if math.isfinite(fit["C"]):
            d = np.mean([p["d"] for p in pts])
            rho = np.mean([p["rho_b"] for p in pts])
            g = np.mean([p["g"] for p in pts])
            xs = np.linspace(max(fit["k"] * d, 0.0), D.max() * 1.05, 200)
            ax.plot(xs, beverloo_law(xs, d, rho, g, fit["C"], fit["k"]), "-",
                    color=line[0].get_color(),
                    label=f"fit C={fit['C']:.4g}, k={fit['k']:.4g}")
    if not fits:
        no_jobs(ax, "no points")
    ax.set_xlabel("outlet size D")
    ax.set_ylabel("mass discharge rate W (full hopper)")
    ax.set_title(f"{experiment}: Beverloo W = C rho_b sqrt(g) (D - k d)^(5/2)")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)




# --------------------------------------------------------------------------- registration

def _job(row: dict, job_dir: Path, params: Mapping, settings: Mapping) -> list:
    path = job_dir / "series.h5"
    curve = hopper_curve(read_series(path), params)
    attrs = read_series_attrs(path).get("discharge", {})
    initial = attrs.get("initial_mass")
    metrics = hopper_metrics(curve, settings["fit_window"],
                             None if initial is None else float(initial))
    rho, source = bulk_density(attrs, params)
    metrics["bulk_density"], metrics["bulk_density_source"] = rho, source
    metrics["symmetry"] = _symmetry(params)
    metrics["outlet_size"] = float(params[BEVERLOO_PARAM]) if BEVERLOO_PARAM in params \
        else math.nan
    if "packing.min_radius" in params and "packing.max_radius" in params:
        metrics["mean_diameter"] = (float(params["packing.min_radius"])
                                    + float(params["packing.max_radius"]))
    else:
        metrics["mean_diameter"] = math.nan
    metrics["gravity"] = _gravity(params)
    row["metrics"] = metrics
    row["curve"] = curve
    return [metrics["rate_reason"], metrics["t_reason"]]


def _method(rows: list[dict]) -> str:
    fracs = sorted({window_str(r["provenance"]["window"]) for r in rows})
    return (f"discharge rate = slope of discharged mass against time where the mass lies "
            f"within the fractions {' / '.join(fracs)} of its final value; t50/t90 when "
            f"50 %/90 % of the initial mass (if recorded, else the final discharged mass) had "
            f"passed")


def _extra(rows: list[dict], varied: list[str], out: Path, experiment: str) -> list[str]:
    """Beverloo's law, for sweeps over outlet.size."""
    if BEVERLOO_PARAM not in varied:
        return []
    fits, groups = _beverloo_fits(rows, varied)
    _write_beverloo(out, experiment, fits, groups)
    return _beverloo_lines(fits, groups)


ANALYSIS = register(Analysis(
    scenario="hopper",
    columns=("discharge_rate", "t50", "t90", "discharged_mass", "discharged_count",
             "bulk_density", "symmetry", "fit_t_start", "fit_t_end", "fit_points"),
    summary=("discharge_rate", "t50", "t90", "discharged_mass"),
    plotted=("discharge_rate",),
    labels={
        "discharge_rate": "discharge rate (mass / time)",
        "t50": "t50 (50 % discharged)",
        "t90": "t90 (90 % discharged)",
        "discharged_mass": "discharged mass",
        "discharged_count": "discharged particles",
        "bulk_density": "bulk density",
        "symmetry": "symmetry factor",
        "fit_t_start": "rate fit start time",
        "fit_t_end": "rate fit end time",
        "fit_points": "rate fit rows",
    },
    settings=(FIT_WINDOW,),
    job=_job,
    window=lambda params, settings: settings["fit_window"],
    method=_method,
    curve_file="discharge.png",
    plot_curves=_plot_discharge,
    extra=_extra,
))
