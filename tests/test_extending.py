"""docs/extending.md: its analysis examples run as written. The first Python block is a whole
analysis module for a made-up scenario "drop"; the second is that module's job function and
record after adding a metric. Both are run on job directories written here."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from analysis_jobs import make_job, png, read_csv

from dembatch import analysis
from dembatch.analysis.registry import ANALYSES

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"


def python_blocks(section: str) -> list[str]:
    """The ```python blocks of the ``## section`` of docs/extending.md."""
    text = DOC.read_text(encoding="utf-8")
    parts = re.split(r"^## ", text, flags=re.M)
    (body,) = [p for p in parts if p.startswith(section + "\n")]
    return re.findall(r"^```python\n(.*?)^```$", body, flags=re.M | re.S)


@pytest.fixture
def module_ns():
    """A namespace to run the doc's module in; its registration is undone afterwards."""
    assert "drop" not in ANALYSES
    yield {"__name__": "dembatch.analysis.drop"}
    ANALYSES.pop("drop", None)


def drop_jobs(root: Path, peaks=(1.0, 1.5, 2.0, 2.5)):
    """Four done jobs (two heights, two seeds) and one running one. The ball starts at 3.0,
    falls to 0 by step 100 and rebounds to ``peak`` at step 200, then lies at 0.1."""
    steps = np.arange(0, 301, 10)
    for i, peak in enumerate(peaks):
        h = np.where(steps <= 100, 3.0 * (1 - steps / 100), 0.0)
        up = (steps > 100) & (steps <= 200)
        h[up] = peak * (steps[up] - 100) / 100
        h[steps > 200] = 0.1
        make_job(root, f"job{i + 1}", "drop", {"time.steps": 300},
                 {"ball.stiffness": 10.0 * (1 + i // 2), "packing.seed": i % 2},
                 {"height": (steps, h.reshape(-1, 1))}, experiment="drops")
    make_job(root, "job5", "drop", {"time.steps": 300},
             {"ball.stiffness": 10.0, "packing.seed": 7}, {"height": (steps, steps[:, None])},
             status="running", experiment="drops")


def test_add_a_scenario_analysis(tmp_path, module_ns):
    (module,) = python_blocks("Add a scenario's analysis")
    exec(compile(module, "dembatch/analysis/drop.py", "exec"), module_ns)
    assert ANALYSES["drop"] is module_ns["ANALYSIS"]
    drop_jobs(tmp_path)

    out = analysis.analyse(tmp_path, experiment="drops")
    rows = read_csv(out / "results.csv")
    assert list(rows[0])[:4] == ["job_id", "ball.stiffness", "packing.seed", "max_height"]
    assert [float(r["max_height"]) for r in rows[:4]] == [3.0] * 4     # the start is highest
    assert rows[0]["window"] == "0-end" and rows[0]["settings"] == "skip_steps=0"
    assert rows[4]["status"] == "running" and rows[4]["max_height"] == ""
    summary = read_csv(out / "summary.csv")
    assert [(s["ball.stiffness"], s["n"], s["n_jobs"]) for s in summary] == [
        ("10.0", "2", "3"), ("20.0", "2", "2")]
    assert png(out / "height.png") and png(out / "max_height.png")
    md = analysis.summary_table(out)
    assert "max_height = the highest saved height after skip_steps" in md
    assert "skip_steps = 0 (default)" in md

    # the setting: skip the fall, keep the rebound
    out = analysis.analyse(tmp_path, experiment="drops", skip_steps=150)
    rows = read_csv(out / "results.csv")
    assert [float(r["max_height"]) for r in rows[:4]] == [1.0, 1.5, 2.0, 2.5]
    rec = json.loads((out / "analysis.json").read_text())
    assert rec["settings"]["skip_steps"] == {"value": 150, "source": "arguments"}
    with pytest.raises(ValueError, match="skip_steps must be an integer >= 0"):
        analysis.analyse(tmp_path, experiment="drops", skip_steps=-1)
    # a job function's error becomes that job's note
    row = analysis.analyse_job(tmp_path / "job1", skip_steps=10**6)
    assert row["metrics"] is None and row["note"].startswith("analysis failed: no saved row")


def test_add_a_metric(tmp_path, module_ns):
    (module,) = python_blocks("Add a scenario's analysis")
    (change,) = python_blocks("Add a metric")
    exec(compile(module, "dembatch/analysis/drop.py", "exec"), module_ns)
    ANALYSES.pop("drop")                       # the module as edited: one registration
    exec(compile(change, "dembatch/analysis/drop.py", "exec"), module_ns)
    drop_jobs(tmp_path)
    out = analysis.analyse(tmp_path, experiment="drops")
    rows = read_csv(out / "results.csv")
    assert list(rows[0])[3:5] == ["max_height", "final_height"]
    assert [float(r["final_height"]) for r in rows[:4]] == [0.1] * 4
    summary = read_csv(out / "summary.csv")
    assert float(summary[0]["final_height_mean"]) == pytest.approx(0.1)
    assert float(summary[0]["final_height_sd"]) == 0.0
    assert "| ball.stiffness | n | max_height | final_height |" in analysis.summary_table(out)
    assert not (out / "final_height.png").exists() and png(out / "max_height.png")


def test_records_check_themselves(module_ns):
    (module,) = python_blocks("Add a scenario's analysis")
    exec(compile(module, "dembatch/analysis/drop.py", "exec"), module_ns)
    import dataclasses
    rec = ANALYSES["drop"]
    with pytest.raises(ValueError, match="already"):
        analysis.register(rec)
    with pytest.raises(ValueError, match="not among its columns"):
        dataclasses.replace(rec, plotted=("rebound",))
    with pytest.raises(ValueError, match="no label"):
        dataclasses.replace(rec, columns=("max_height", "rebound"), labels={"max_height": "x"})
    with pytest.raises(ValueError, match="flag --window is setting 'window' of 'ucs'"):
        analysis.register(dataclasses.replace(rec, settings=(dataclasses.replace(
            rec.settings[0], flag="--window"),)), replace=True)
