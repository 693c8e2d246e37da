"""The ``dembatch`` command line (click). Exit codes: 0 success, 1 failure, 2 usage/input error."""
from __future__ import annotations

import os
import re
import sys
import traceback
from importlib import resources

import click

from dembatch import __version__
from dembatch.schedulers import SCHEDULERS

EXAMPLES = ("granular_pile", "two_particles")

# exit codes: 0 success, 1 failure, 2 usage or input error


def _script_line(exc: BaseException, script: str) -> str:
    """'script.py:LINE' of the innermost frame inside the user's script, if any."""
    where = ""
    for frame in traceback.extract_tb(exc.__traceback__):
        if os.path.abspath(frame.filename) == os.path.abspath(script):
            where = f"{os.path.basename(script)}:{frame.lineno}"
    return where


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dembatch")
def main() -> None:
    """Restartable batch DEM experiments with ESyS-Particle 2.3.5 physics."""


@main.command("esys", context_settings={"ignore_unknown_options": True})
@click.argument("script", required=False, type=click.Path(dir_okay=False))
@click.argument("script_args", nargs=-1, type=click.UNPROCESSED)
@click.option("--example", type=click.Choice(EXAMPLES), default=None,
              help="Run one of dembatch's bundled ESyS-style scripts instead of SCRIPT.")
def esys_cmd(script: str | None, script_args: tuple[str, ...], example: str | None) -> None:
    """Run an ESyS-Particle 2.3.5 Python script (from esys.lsm import ...) unchanged.

    Without SCRIPT (or with --example) a bundled example runs: a frictional granular pile
    settling under gravity (granular_pile, the default) or a two-particle collision. Output
    files are written to the current directory, as ESyS does.

    \b
    On N MPI ranks:  mpiexec -n N dembatch esys SCRIPT
    (the script's mpiDimList, if not [0,0,0], must split N; rank 0 prints and writes).
    """
    from engine.compat import UnsupportedEsysCall
    from engine.compat.script import run_script

    if script is not None and example is not None:
        raise click.UsageError("give either SCRIPT or --example, not both")
    if script is None:
        name = example or EXAMPLES[0]
        script = str(resources.files("dembatch.examples").joinpath(f"{name}.py"))
    elif not os.path.isfile(script):
        raise click.BadParameter(f"no such file: {script}", param_hint="SCRIPT")
    try:
        run_script(script, list(script_args))
    except SystemExit:
        raise
    except KeyboardInterrupt:
        _esys_error("interrupted")
        sys.exit(130)
    except BaseException as exc:
        if isinstance(exc, UnsupportedEsysCall) or _is_api_usage_error(exc):
            where = _script_line(exc, script)
            _esys_error(f"error: {where + ': ' if where else ''}{exc}")
        else:
            _print_script_error(exc, script)
        sys.exit(1)


#: an argument-binding TypeError: "LsmMpi.createWall() missing 1 required positional ..."
_CALL_ERROR = re.compile(r"^([A-Za-z_][\w.]*)\(\) (missing \d+ required|got an unexpected keyword"
                         r"|takes \d+|takes from|got multiple values)")


def _is_api_usage_error(exc: BaseException) -> bool:
    """A ValueError or TypeError raised by dembatch's engine or ESyS compat layer (the last
    frames of its traceback are the engine's), or a call of one of their functions or classes
    with arguments it does not take: the one-line 'error: script.py:LINE: ...' kind."""
    if not isinstance(exc, (ValueError, TypeError)):
        return False
    import engine
    engine_dir = os.path.dirname(os.path.abspath(engine.__file__)) + os.sep
    frames = traceback.extract_tb(exc.__traceback__)
    lib = (os.path.dirname(os.__file__), os.path.dirname(np_file()))
    for frame in reversed(frames):
        name = os.path.abspath(frame.filename)
        if name.startswith(engine_dir):
            return True
        if not name.startswith(lib):         # the script's code (or its helpers) raised it
            break
    m = _CALL_ERROR.match(str(exc)) if isinstance(exc, TypeError) else None
    if m is None:
        return False
    first = m.group(1).split(".")[0]
    from engine.compat import geometry, lsm, util
    for mod in (lsm, util, geometry):
        obj = getattr(mod, first, None)
        if obj is not None and str(getattr(obj, "__module__", "")).startswith("engine"):
            return True
    return False


def np_file() -> str:
    import numpy
    return numpy.__file__


def _print_script_error(exc: BaseException, script: str) -> None:
    """The traceback Python would print running the script itself: from the script's first
    frame on (none of the CLI's, click's or runpy's); a SyntaxError as Python shows it."""
    from engine.parallel.comm import world_rank
    if world_rank() != 0:
        return
    tb = exc.__traceback__
    target = os.path.abspath(script)
    while tb is not None and os.path.abspath(tb.tb_frame.f_code.co_filename) != target:
        tb = tb.tb_next
    sys.stderr.write("".join(traceback.format_exception(type(exc), exc, tb)))
    sys.stderr.flush()


def _esys_error(line: str) -> None:
    """One line on stderr — from rank 0 only when the script runs on several ranks."""
    from engine.parallel.comm import world_rank
    if world_rank() == 0:
        click.echo(line, err=True)


# ---------------------------------------------------------------- the workflow
ROOT_OPTION = click.option(
    "--root", type=click.Path(file_okay=False), default=None,
    help="Jobs root (default: $DEMBATCH_ROOT or ./jobs).")


def _root(root: str | None):
    from pathlib import Path
    return Path(root or os.environ.get("DEMBATCH_ROOT") or "jobs").resolve()


def _git_commit() -> str | None:
    import subprocess
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def _specs(exp) -> list[dict]:
    import time

    from dembatch.experiment import param_hash
    commit = _git_commit()
    out = []
    for params, varied in zip(exp.points, exp.varied):
        run = dict(exp.run)
        out.append({"experiment": exp.name, "experiment_dir": str(exp.directory),
                    "scenario": exp.scenario, "params": params, "varied": varied,
                    "hash": param_hash(exp.scenario, params), "run": run,
                    "record": list(exp.record),
                    "dembatch_version": __version__, "git_commit": commit,
                    "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
    return out


def _fail(msg: str, code: int = 1):
    click.echo(f"error: {msg}", err=True)
    sys.exit(code)


def _dispatch(r, name, jobs, run, **settings) -> None:
    """Hand ``jobs`` to scheduler ``name`` (settings: experiment, pretend, max_parallel,
    ranks); print what it says; exit 1 if it refuses or a job it ran did not finish."""
    from dembatch.schedulers import get_scheduler
    sched = get_scheduler(name)(r, echo=click.echo)
    if not jobs:
        click.echo(sched.nothing_to_do)
        return
    try:
        out = sched.submit(jobs, run, **settings)
    except KeyboardInterrupt:
        sys.exit(130)
    except (RuntimeError, ValueError) as exc:
        _fail(str(exc))
    if out.message:
        click.echo(out.message)
    bad = out.not_done()
    if bad:
        _fail("not done: " + ", ".join(f"{j} (exit {c})" for j, c in sorted(bad.items())))


def _scheduler_help() -> str:
    return "; ".join(f"{n}: {cls.summary}" for n, cls in SCHEDULERS.items()) + \
        "; none: only create the job directories (for cron)."


@main.command()
@click.argument("experiment_dir", type=click.Path())
@click.option("--scheduler", type=click.Choice([*SCHEDULERS, "none"]), default="local",
              show_default=True, help=_scheduler_help())
@click.option("--pretend", is_flag=True, help="Show what would be run or queued (slurm: the "
                                              "sbatch script) instead of doing it.")
@click.option("-j", "--max-parallel", type=click.IntRange(min=1), default=None,
              help="Jobs at once (local; default: the experiment's run.max_parallel).")
@ROOT_OPTION
def submit(experiment_dir, scheduler, pretend, max_parallel, root):
    """Expand an experiment into job directories and run (or queue) the new and unfinished
    ones. Re-submitting adds only the points whose parameters are new."""
    from dembatch.experiment import ExperimentError, load_experiment
    from jobs.jobdir import JobRoot
    try:
        exp = load_experiment(experiment_dir)
    except ExperimentError as exc:
        _fail(str(exc), 2)
    r = _root(root)
    created, existing = JobRoot(r).create(_specs(exp))
    click.echo(f"{exp.name}: {len(exp.points)} points; new jobs: "
               f"{', '.join(j.id for j in created) or 'none'}; already there: "
               f"{len(existing)} (jobs root {r})")
    for j in existing:
        if j.spec.get("record", []) != exp.record:
            if j.set_record(exp.record):
                click.echo(f"{j.id}: [record] entries updated (it has not started)")
            else:
                click.echo(f"{j.id}: keeps the [record] entries it started with (a started "
                           f"job records what it started with)")
    todo = [j for j in created + existing if j.effective_status() in ("pending", "interrupted")]
    for j in todo:
        (j.path / "cancel").unlink(missing_ok=True)
    if scheduler == "none":
        return
    from dembatch.schedulers import Owners
    owners = Owners(r, echo=click.echo)
    free = []
    for j in todo:                   # never queue a job twice, in this scheduler or another
        held = owners.holder(j)
        if held is None:
            free.append(j)
        elif held.name != scheduler:
            click.echo(f"{j.id}: already queued by {held.name} "
                       f"({held.view(j, owners.queue(held.name))}), left alone")
    _dispatch(r, scheduler, free, exp.run, experiment=exp.name, pretend=pretend,
              max_parallel=max_parallel)


def _select(r, job_ids, all_):
    from jobs.jobdir import JobRoot
    root = JobRoot(r)
    if all_:
        return [j for j in root.jobs() if j.effective_status() in ("pending", "interrupted")]
    out = []
    for jid in job_ids:
        try:
            out.append(root.job(jid))
        except KeyError as exc:
            _fail(str(exc.args[0]), 2)
    return out


@main.command()
@click.argument("job_ids", nargs=-1)
@click.option("--all", "all_", is_flag=True,
              help="Every job that is pending, interrupted, or whose runner died.")
@click.option("-j", "--max-parallel", type=click.IntRange(min=1), default=None)
@click.option("-n", "--ranks", type=click.IntRange(min=1), default=None,
              help="MPI ranks to continue on (default: the experiment's run.ranks); a "
                   "checkpoint resumes on any number of ranks.")
@ROOT_OPTION
def resume(job_ids, all_, max_parallel, ranks, root):
    """Continue jobs from their newest valid checkpoint (a running job is never started
    twice). Safe to run from cron."""
    if not job_ids and not all_:
        raise click.UsageError("give job ids or --all")
    r = _root(root)
    jobs = _select(r, job_ids, all_)
    todo, refused = [], []
    for j in jobs:
        st = j.effective_status()
        if j.is_locked():
            click.echo(f"{j.id}: running ({j.lock_holder()}), left alone")
        elif st == "done":
            click.echo(f"{j.id}: done")
        elif all_ and (j.path / "cancel").exists():
            click.echo(f"{j.id}: cancelled; resume it by name to continue")
        elif problem := j.spec_problem():
            click.echo(f"error: {problem}", err=True)      # never run an edited spec
            refused.append(j.id)
        else:
            (j.path / "cancel").unlink(missing_ok=True)
            todo.append(j)
    if todo or not refused:
        _dispatch(r, "local", todo, {}, max_parallel=max_parallel, ranks=ranks)
    if refused:
        sys.exit(2)


@main.command()
@click.argument("job_id")
@ROOT_OPTION
def run(job_id, root):
    """Run one job in this process (what SLURM array tasks and cron call)."""
    from jobs.jobdir import JobRoot
    from jobs.runner import run_job
    try:
        job = JobRoot(_root(root)).job(job_id)
    except KeyError as exc:
        _fail(str(exc.args[0]), 2)
    progress = None
    if sys.stdout.isatty():
        bar = click.progressbar(length=int(job.spec["params"]["time.steps"]), label=job_id)
        bar.__enter__()
        state = {"last": 0}

        def progress(step, total):
            if step - state["last"] >= 200 or step == total:
                bar.update(step - state["last"])
                state["last"] = step
    rc = run_job(job, progress)
    if progress is not None:
        bar.__exit__(None, None, None)
    sys.exit(rc)


@main.command()
@click.argument("experiment", required=False)
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@ROOT_OPTION
def status(experiment, as_json, root):
    """Jobs with their varied parameters, status, progress and checkpoint age."""
    import json
    import time

    from dembatch.schedulers import Owners
    from jobs.jobdir import JobRoot
    rows = []
    r = _root(root)
    owners = Owners(r)
    queueing = [n for n, cls in SCHEDULERS.items() if cls.keeps_queue]
    for j in JobRoot(r).jobs():
        spec = j.spec
        if experiment and spec.get("experiment") != experiment:
            continue
        st = j.read_state()
        total = st.get("total_steps") or spec["params"].get("time.steps") or 1
        age = time.time() - st["checkpoint_time"] if st.get("checkpoint_time") else None
        sched, view = owners.view(j, st)
        rows.append({"job_id": j.id, "experiment": spec.get("experiment"),
                     "varied": spec.get("varied", {}), "status": j.effective_status(),
                     "progress": round(100.0 * (st.get("step") or 0) / total, 1),
                     "step": st.get("step") or 0, "total_steps": total,
                     "checkpoint_age_s": None if age is None else round(age, 1),
                     "attempts": st.get("attempts"), "scheduler_job_id":
                     st.get("scheduler_job_id"), "last_error": st.get("last_error"),
                     "scheduler": sched, "scheduler_view": view,
                     # the view also under the scheduler's own name ("slurm": ..., as before)
                     **{n: view if n == sched else None for n in queueing}})
    if as_json:
        click.echo(json.dumps(rows, indent=1))
        return
    if not rows:
        click.echo("no jobs" + (f" of experiment {experiment}" if experiment else ""))
        return
    # one column for the schedulers' view, named after the scheduler if only one holds jobs
    names = sorted({row["scheduler"] for row in rows if row["scheduler"]})
    column = (names[0] if len(names) == 1 else "scheduler") if names else None
    click.echo(f"{'job':8s} {'experiment':14s} {'status':12s} {'progress':>8s} {'step':>9s} "
               f"{'ckpt age':>9s}  " + (f"{column:16s} " if column else "") + "varied")
    for row in rows:
        age = "-" if row["checkpoint_age_s"] is None else f"{row['checkpoint_age_s']:.0f}s"
        varied = " ".join(f"{k}={v}" for k, v in row["varied"].items())
        sv = f"{(row['scheduler_view'] or '-')[:16]:16s} " if column else ""
        click.echo(f"{row['job_id']:8s} {str(row['experiment'])[:14]:14s} {row['status']:12s} "
                   f"{row['progress']:7.1f}% {row['step']:9d} {age:>9s}  {sv}{varied}")


def _mark_command(name: str) -> None:
    """The hidden ``<name>-mark JOB TASK``: record the task of scheduler ``name`` that will
    continue a job (what the scheduler's own scripts call, e.g. the sbatch script)."""
    @main.command(f"{name}-mark", hidden=True)
    @click.argument("job_id")
    @click.argument("scheduler_job_id")
    @ROOT_OPTION
    def mark(job_id, scheduler_job_id, root):
        from dembatch.schedulers import get_scheduler
        from jobs.jobdir import JobRoot
        r = _root(root)
        try:
            job = JobRoot(r).job(job_id)
        except KeyError as exc:
            _fail(str(exc.args[0]), 2)
        get_scheduler(name)(r).mark(job, scheduler_job_id)


for _name, _cls in SCHEDULERS.items():
    if _cls.keeps_queue:
        _mark_command(_name)


@main.command()
@click.argument("targets", nargs=-1, required=True)
@ROOT_OPTION
def cancel(targets, root):
    """Stop jobs (TARGETS: job ids or experiment names): queued tasks are taken out of their
    scheduler's queue (SLURM: scancel), a running runner gets SIGTERM and checkpoints (resume
    continues it)."""
    from dembatch.schedulers import Owners
    from jobs.jobdir import JobRoot
    jr = JobRoot(_root(root))
    jobs = [j for j in jr.jobs() if j.id in targets or j.spec.get("experiment") in targets]
    unknown = [t for t in targets if not any(j.id == t or j.spec.get("experiment") == t
                                             for j in jobs)]
    if unknown:
        _fail(f"no job or experiment {', '.join(unknown)} in {jr.path}", 2)
    owners = Owners(jr.path)
    for j in jobs:
        (j.path / "cancel").write_text("cancelled by dembatch cancel\n")
        done = owners.cancel(j)
        for line in done:
            click.echo(f"{j.id}: {line}")
        if not done:
            click.echo(f"{j.id}: {j.effective_status()}, nothing to cancel")


def _analysis_options(f):
    """One option per analysis-setting flag of the registered analyses (dembatch/analysis/):
    --window, --settle, --window-steps, --fit-window, ..."""
    from dembatch.analysis.registry import settings_by_flag
    for flag, uses in reversed(list(settings_by_flag().items())):
        f = click.option(flag, "opt_" + flag[2:].replace("-", "_"), default=None,
                         metavar=uses[0][1].metavar,
                         help=" ".join(s.help for _, s in uses))(f)
    return f


def _is_experiment_path(target: str) -> bool:
    from pathlib import Path

    from dembatch.experiment import FILENAME
    p = Path(target)
    return (p.is_dir() and (p / FILENAME).is_file()) or p.suffix == ".toml" or os.sep in target


@main.command()
@click.argument("targets", nargs=-1)
@_analysis_options
@click.option("--plot", "plots", multiple=True, metavar="NAME[:COLUMN]",
              help="Also plot series NAME of series.h5 (a scenario's own or a [record] entry; "
                   "COLUMN: only that column, 0-based), one line per job, as "
                   "series_NAME_vs_AGAINST.png. Repeatable.")
@click.option("--against", type=click.Choice(["time", "step", "strain"]), default="time",
              show_default=True, help="The x axis of --plot: time (step x time.dt), step, or "
                                      "the scenario's strain (ucs axial, shearcell shear).")
@ROOT_OPTION
def analyse(targets, root, plots, against, **options):
    """Per-job metrics and per-experiment summaries of done jobs: results.csv, summary.csv,
    summary.md, analysis.json and PNG plots in <root>/analysis/<experiment>/.

    TARGETS: experiment names, experiment directories (e.g. experiments/shear_sweep) or job
    ids; default: every experiment. Analysis settings come from these options, else from the
    experiment's [analysis] table (the directory given, or the one the jobs were made from),
    else from the defaults; changing them never re-runs a job.
    """
    from dembatch.analysis import analyse as run_analysis
    from dembatch.analysis import summary_table
    from dembatch.analysis.recorded import parse_plot, plot_recorded
    from dembatch.analysis.registry import ANALYSES, parse_text, settings_by_flag
    from dembatch.experiment import ExperimentError, load_analysis_table
    from jobs.jobdir import ID_RE, JobRoot

    flags = {"--" + k[4:].replace("_", "-"): v for k, v in options.items() if v is not None}
    try:
        wanted = [parse_plot(p) for p in plots]
    except ValueError as exc:
        _fail(str(exc), 2)
    r = _root(root)
    jobs = JobRoot(r).jobs()
    if not jobs:
        _fail(f"no jobs in {r}", 1)
    known = {j.spec.get("experiment") for j in jobs}
    calls = []              # (label, scenario, keyword arguments of analyse)
    ids = []
    for t in targets:
        if ID_RE.match(t):
            ids.append(t)
        elif _is_experiment_path(t):
            try:
                table = load_analysis_table(t)
            except ExperimentError as exc:
                _fail(str(exc), 2)
            if table.name not in known:
                _fail(f"no jobs of experiment {table.name!r} ({table.file}) in {r}; submit it "
                      f"first", 2)
            calls.append((table.name, table.scenario,
                          {"experiment": table.name, "experiment_file": table.file}))
        elif t in known:
            calls.append((t, None, {"experiment": t}))
        else:
            _fail(f"no experiment {t!r} in {r} (known: {', '.join(sorted(map(str, known)))})",
                  2)
    if not targets:
        calls = [(n, None, {"experiment": n}) for n in sorted(map(str, known))]
    if ids:
        calls.append((" ".join(ids), None, {"job_ids": ids}))
    by_id = {j.id: j for j in jobs}
    uses = settings_by_flag()
    for i, (label, scenario, kw) in enumerate(calls):
        if scenario is None:
            if "job_ids" in kw:
                first = by_id.get(kw["job_ids"][0])
                spec = first.spec if first is not None else {}
            else:
                spec = next(j.spec for j in jobs if j.spec.get("experiment") == kw["experiment"])
            scenario = spec.get("scenario") or "ucs"
        settings = {}
        for flag, text in flags.items():
            for sc, setting in uses.get(flag, ()):
                if sc == scenario:
                    try:
                        settings[setting.name] = setting.check(parse_text(text))
                    except ValueError as exc:
                        _fail(f"{flag} {exc}", 2)
        calls[i] = (label, scenario, dict(kw, settings=settings))
    scenarios = {sc for _, sc, _ in calls}
    for flag in flags:
        owners = sorted({sc for sc, _ in uses.get(flag, ())})
        if not scenarios & set(owners):
            _fail(f"{flag} is a setting of {' and '.join(owners)} analyses; the jobs analysed "
                  f"here are of {', '.join(sorted(scenarios))}", 2)
    outs = []
    for label, scenario, kw in calls:
        if scenario not in ANALYSES:
            _fail(f"{label}: no analysis for scenario {scenario!r} (only "
                  f"{', '.join(ANALYSES)})", 2)
        try:
            out = run_analysis(r, settings_source="command line", **kw)
            if "job_ids" in kw:
                mine = [by_id[i] for i in kw["job_ids"] if i in by_id]
            else:
                mine = [j for j in jobs if j.spec.get("experiment") == kw["experiment"]]
            figures = [plot_recorded(mine, name, col, against, out, label)
                       for name, col in wanted]
        except (ValueError, FileNotFoundError) as exc:
            _fail(f"{label}: {exc}" if "job_ids" in kw else str(exc), 2)
        outs.append((out, figures))
    for out, figures in outs:
        click.echo(f"== {out}")
        click.echo(summary_table(out))
        for f in figures:
            click.echo(f"plot: {f}")


if __name__ == "__main__":
    main()
