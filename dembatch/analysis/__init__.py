"""Analysis of finished jobs: per-job metrics, per-experiment summaries, figures.

One module per concept:

- ``series.py`` - reading a job's series.h5 (:func:`read_series`, :func:`read_series_attrs`)
- ``registry.py`` - :class:`Analysis` (one record per scenario: columns, summarised and
  plotted metrics, labels, settings, the per-job function, the curve plot, extra outputs, the
  method sentence) and :class:`Setting`; :func:`register`
- ``ucs.py``, ``shearcell.py``, ``hopper.py`` - one module per scenario, each registering its
  analysis (``hopper.py`` with Beverloo's law); their docstrings list their settings
- ``report.py`` - results.csv, summary.csv, summary.md, grouping and statistics
- ``plots.py`` - figure helpers and the metric-vs-parameter plot
- ``pipeline.py`` - :func:`analyse_job`, :func:`analyse`, :func:`summary_table` and how the
  analysis settings are resolved (arguments > the experiment's ``[analysis]`` table > old
  jobs' ``analysis.*`` parameters > defaults)

Every module of this directory is imported here, so a new scenario's analysis is one new
module with one :func:`register` call (docs/extending.md).
"""
from __future__ import annotations

import importlib
import pkgutil

from dembatch.analysis.hopper import (
    beverloo_fit,
    beverloo_law,
    bulk_density,
    hopper_curve,
    hopper_metrics,
)
from dembatch.analysis.pipeline import analyse, analyse_job, resolve_settings, summary_table
from dembatch.analysis.registry import ANALYSES, Analysis, Setting, analysis_for, register
from dembatch.analysis.series import read_series, read_series_attrs
from dembatch.analysis.shearcell import shear_curve, shear_metrics, shear_window
from dembatch.analysis.ucs import ucs_curve, ucs_metrics

for _m in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_m.name}")
del _m

__all__ = ["ANALYSES", "Analysis", "Setting", "analyse", "analyse_job", "analysis_for",
           "beverloo_fit", "beverloo_law", "bulk_density", "hopper_curve", "hopper_metrics",
           "read_series", "read_series_attrs", "register", "resolve_settings", "shear_curve",
           "shear_metrics", "shear_window", "summary_table", "ucs_curve", "ucs_metrics"]
