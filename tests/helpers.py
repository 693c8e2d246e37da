"""Plain helpers the workflow tests share (conftest.py offers them as fixtures too): run the
real CLI in a subprocess, read a job's series and state."""
from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py


def cli(*args, root=None, timeout=600, env=None, **kw) -> subprocess.CompletedProcess:
    """``python -m dembatch.cli ARGS [--root ROOT]``, output captured as text; ``env``: extra
    environment variables."""
    cmd = [sys.executable, "-m", "dembatch.cli", *map(str, args)]
    if root is not None:
        cmd += ["--root", str(root)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                          env=None if env is None else dict(os.environ, **env), **kw)


def popen(*args, root) -> subprocess.Popen:
    """The same, started in the background (stdout and stderr piped)."""
    return subprocess.Popen([sys.executable, "-m", "dembatch.cli", *map(str, args), "--root",
                             str(root)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def series(path) -> dict:
    """{series name: (steps, values)} of a series.h5, or of the one in a job directory."""
    path = Path(path)
    if path.is_dir():
        path = path / "series.h5"
    with h5py.File(path) as f:
        return {k: (f[k]["step"][()], f[k]["value"][()]) for k in f}


def state(job_dir) -> dict:
    return json.loads((Path(job_dir) / "state.json").read_text())


def run_esys_script(script: Path, cwd: Path) -> str:
    """Run an ESyS script in this process (cwd: where it runs, its input files .msh / .geo
    copied there first); returns what it printed."""
    from engine.compat.script import run_script

    for extra in script.parent.iterdir():  # input files the script reads (meshes, .geo)
        if extra.suffix in (".msh", ".geo"):
            shutil.copy(extra, cwd)
    buf = io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(buf):
            run_script(str(script))
    finally:
        os.chdir(old)
    return buf.getvalue()


def run_model(script, model: str, steps: int, out, ranks: int = 1) -> dict:
    """Run a model driver (``tests/*_models.py MODEL STEPS OUT``) in a new process, on
    ``ranks`` real MPI ranks when more than one; what it saved (an .npz) as a dict."""
    from dembatch.schedulers import mpiexec
    cmd = [sys.executable, str(script), model, str(steps), str(out)]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    import numpy as np
    return dict(np.load(out))


def rel_dev(a: dict, b: dict, field: str) -> float:
    """Largest |a - b| of ``field`` relative to the largest |a|."""
    import numpy as np
    return np.abs(a[field] - b[field]).max() / max(np.abs(a[field]).max(), 1e-300)
