"""The ``dembatch`` command line (click). Exit codes: 0 success, 1 failure, 2 usage/input error."""
from __future__ import annotations

import os
import re
import sys
import traceback
from importlib import resources

import click

from dembatch import __version__

EXAMPLES = ("granular_pile", "two_particles")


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
    except UnsupportedEsysCall as exc:
        where = _script_line(exc, script)
        click.echo(f"error: {where + ': ' if where else ''}{exc}", err=True)
        sys.exit(1)
    except ValueError as exc:
        where = _script_line(exc, script)
        click.echo(f"error: {where + ': ' if where else ''}{exc}", err=True)
        sys.exit(1)
    except TypeError as exc:
        # a call into the ESyS API with missing or unknown arguments
        if not re.search(r"(missing \d+ required|unexpected keyword argument|positional argument)",
                         str(exc)):
            raise
        where = _script_line(exc, script)
        click.echo(f"error: {where + ': ' if where else ''}{exc}", err=True)
        sys.exit(1)
    except SystemExit:
        raise
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
