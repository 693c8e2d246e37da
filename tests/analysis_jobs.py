"""Synthetic job directories for the analysis tests: spec.json, state.json and series.h5 with
known answers (no engine run). Shear-cell and hopper series with their parameters."""
from __future__ import annotations

import csv
import json

import h5py
import numpy as np

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_job(root, job_id, scenario, params, varied, series, attrs=None, status="done",
             experiment="exp", experiment_dir=None):
    """A job directory: spec.json, state.json and series.h5 (``series``: {name: (steps,
    values)}, ``attrs``: {name: {attr: value}})."""
    d = root / job_id
    d.mkdir(parents=True)
    total = int(params["time.steps"])
    spec = {"job_id": job_id, "experiment": experiment, "scenario": scenario, "params": params,
            "varied": varied, "hash": f"hash-{job_id}", "run": {"ranks": 1},
            "dembatch_version": "0.1.0", "git_commit": "abc123"}
    if experiment_dir is not None:
        spec["experiment_dir"] = str(experiment_dir)
    step = total if status == "done" else total // 2
    (d / "spec.json").write_text(json.dumps(spec))
    (d / "state.json").write_text(json.dumps({"status": status, "step": step,
                                              "total_steps": total}))
    with h5py.File(d / "series.h5", "w") as f:
        for name, (steps, values) in series.items():
            g = f.create_group(name)
            g.create_dataset("step", data=np.asarray(steps, dtype=np.int64))
            g.create_dataset("value", data=np.asarray(values, dtype=np.float64))
            for k, v in ((attrs or {}).get(name) or {}).items():
                g.attrs[k] = v
    return d


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def png(path):
    return path.read_bytes().startswith(PNG_MAGIC)


# --------------------------------------------------------------------------- shear cell

SH_DT, SH_EVERY, SH_STEPS = 1e-3, 100, 60000
SH_START, SH_RAMP, SH_SETTLE = 10000, 5000, 10000
SH_WIDTH, SH_HEIGHT, SH_SPEED = 4.0, 10.0, 0.125
DILATION_RATE = 2e-6          # top-wall rise per step after the shear start


def shear_params(**over):
    p = {"time.dt": SH_DT, "time.steps": SH_STEPS, "time.save_every": SH_EVERY,
         "shear.start_steps": SH_START, "shear.ramp_steps": SH_RAMP, "shear.speed": SH_SPEED,
         "cell.width": SH_WIDTH, "cell.height": SH_HEIGHT, "packing.seed": 1}
    p.update(over)
    return p


def shear_series(mu_steady=0.6, seed=0, steps_total=SH_STEPS):
    """mu(t): 0.02 before the shear start, a linear ramp to mu_steady, then mu_steady plus
    noise; unequal walls and a varying normal force; bottom x wrapped into [0, width)."""
    rng = np.random.default_rng(seed)
    steps = np.arange(0, steps_total + 1, SH_EVERY, dtype=np.int64)
    n = len(steps)
    ramp = np.clip((steps - SH_START) / SH_RAMP, 0.0, 1.0)
    mu = 0.02 + (mu_steady - 0.02) * ramp
    mu = mu + np.where(steps >= SH_START + SH_RAMP, 0.03 * rng.standard_normal(n), 0.0)
    fn = 1000.0 * (1.0 + 0.1 * np.sin(steps / 3000.0))
    force = np.zeros((n, 6))
    force[:, 1], force[:, 4] = 1.1 * fn, -0.9 * fn            # mean |Fy| = fn
    force[:, 0], force[:, 3] = 1.3 * mu * fn, -0.7 * mu * fn  # mean |Fx| = mu fn
    force[:, 2] = force[:, 5] = 5.0                           # z is ignored
    shear_t = np.clip(steps - SH_START, 0, None) * SH_DT
    x = 0.3 + SH_SPEED * shear_t                               # (ramp ignored: any path will do)
    pos = np.zeros((n, 6))
    pos[:, 0] = np.mod(x, SH_WIDTH)                            # periodic wraps
    pos[:, 3] = 1.7
    pos[:, 4] = SH_HEIGHT - 0.2 + DILATION_RATE * np.clip(steps - SH_START, 0, None)
    return {"wall_position": (steps, pos), "wall_force": (steps, force),
            "kinetic_energy": (steps, np.zeros((n, 1)))}, mu, x


# --------------------------------------------------------------------------- hopper

HP_DT, HP_EVERY, HP_STEPS = 1e-4, 100, 100000
T0, T1 = 1.0, 6.0               # linear discharge between T0 and T1, then nothing left
M_PARTICLE = 0.01


def hopper_params(**over):
    p = {"time.dt": HP_DT, "time.steps": HP_STEPS, "time.save_every": HP_EVERY,
         "outlet.size": 4.0, "packing.min_radius": 0.2, "packing.max_radius": 0.3,
         "gravity": 9.81, "symmetry": 4, "packing.seed": 1}
    p.update(over)
    return p


def hopper_series(rate, t0=T0, t1=T1):
    steps = np.arange(0, HP_STEPS + 1, HP_EVERY, dtype=np.int64)
    t = steps * HP_DT
    mass = np.clip(rate * (t - t0), 0.0, rate * (t1 - t0))
    return {"discharge": (steps, np.column_stack([np.floor(mass / M_PARTICLE), mass]))}
