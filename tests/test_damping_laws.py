"""The damping and body-force laws of ESyS 2.3.5 beyond viscous damping: LocalDamping and
RotLocalDamping (engine/laws/local_damping.py), ABCDamping (engine/laws/abc_damping.py),
Buoyancy (engine/laws/buoyancy.py). Their trajectories against ESyS itself are
tests/data/esys/j_local_damping*, k_abc_damping and l_buoyancy; here:
the formula on single particles, the parameter checks, a bit-for-bit resume through a checkpoint
in a new process, and one rank against two."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import damping_models
import numpy as np
import pytest

from engine.checkpoint import save_checkpoint
from engine.laws import LAWS, Context

HERE = Path(__file__).parent
FIELDS = ("id", "pos", "vel", "angvel", "force", "torque", "pos_rebuild")
CTX = Context(dt=1e-3, two_d=False, periodic_x=False, lx=0.0)


class _P:
    """The particle arrays a damping law reads."""

    def __init__(self, vel, force):
        self.vel = np.array(vel, float)
        self.force = np.array(force, float)
        self.angvel = self.vel.copy()
        self.torque = self.force.copy()


@pytest.mark.parametrize("name", ["LocalDampingPrms", "RotLocalDampingPrms"])
def test_local_damping_opposes_the_velocity_with_a_fraction_of_the_force(name):
    p = _P([[1.0, -2.0, 0.0], [-0.5, 0.0, 3.0]], [[2.0, 4.0, -1.0], [-3.0, 5.0, -6.0]])
    LAWS[name].prms("d", 0.25).apply(p, CTX)
    got = p.force if name == "LocalDampingPrms" else p.torque
    # F_k - 0.25 |F_k| sign(v_k), unchanged where v_k == 0
    assert np.array_equal(got, [[1.5, 5.0, -1.0], [-2.25, 5.0, -7.5]])
    assert LAWS["RotLocalDampingPrms"].rotational_only and LAWS["RotLocalDampingPrms"].single


@pytest.mark.parametrize("name", ["LocalDampingPrms", "RotLocalDampingPrms"])
@pytest.mark.parametrize("args, match", [(("", 0.1), "name"), (("d", -0.1), "viscosity"),
                                         (("d", float("nan")), "viscosity"),
                                         (("d", "0.1"), "viscosity")])
def test_local_damping_parameters_are_checked(name, args, match):
    with pytest.raises(ValueError, match=match):
        LAWS[name].prms(*args)


def test_damping_prms_local_kinds_damp_nothing_as_in_esys(capsys):
    from engine.compat.lsm import DampingPrms
    rec = DampingPrms("LocalDamping", "d", 0.3, 100).record()
    assert type(rec).__name__ == "LocalDampingPrms" and rec.viscosity == 0.0
    rec = DampingPrms("RotLocalDamping", "r", 0.3).record()
    assert type(rec).__name__ == "RotLocalDampingPrms" and rec.viscosity == 0.0
    assert "read its viscosity as 0" in capsys.readouterr().err


def test_local_damping_settles_the_heap():
    sim = damping_models.local_damping()
    rows = []
    sim.savers[0].sink = type("Sink", (), {"write": lambda self, step, v: rows.append(
        float(np.atleast_1d(v)[0]))})()
    sim.run(2000)
    assert rows[-1] < 0.05 * max(rows)                       # damped to rest
    assert sim.particles.pos[:, 1].min() > 0.0                # held up by the floor


def _abc(**kw):
    from engine import ABCDampingPrms
    args = dict(type="ABCDamping", name="abc", viscosity=2.0, maxIterations=100,
                Vref=(0.1, 0, 0), pos=(-1, 0, 0), normal=(1, 0, 0), c1=0.5)
    return ABCDampingPrms(**dict(args, **kw))


def test_abc_damping_viscosity_decays_with_the_initial_distance_to_the_plane():
    class P:
        vel = np.array([[1.1, 0, 0], [1.1, 0, 0]])
        force = np.zeros((2, 3))
        inv_mass = np.array([1.0, 1.0])
        pos0 = np.array([[-1.0, 5, 5], [3.0, 0, 0]])      # distances 0 and 4
    _abc().apply(P, CTX)
    # converged v_rel solves v_rel = (v - Vref) / (1 + dt visc): F = -visc m v_rel
    for k, visc in enumerate((2.0, 2.0 * np.exp(-2.0))):
        assert P.force[k, 0] == pytest.approx(-visc * 1.0 / (1 + CTX.dt * visc), rel=1e-6)
    assert np.all(P.force[:, 1:] == 0)


@pytest.mark.parametrize("kw, match", [({"type": "Damping"}, "type"),
                                       ({"viscosity": -1.0}, "viscosity"),
                                       ({"maxIterations": 0}, "maxIterations"),
                                       ({"pos": (0, 0)}, "pos"), ({"c1": "x"}, "c1")])
def test_abc_damping_parameters_are_checked(kw, match):
    with pytest.raises(ValueError, match=match):
        _abc(**kw)


def test_damping_prms_abc_kind_is_a_one_line_error():
    from engine.compat.lsm import DampingPrms
    with pytest.raises(ValueError, match="use ABCDampingPrms"):
        DampingPrms("ABCDamping", "d", 0.3, 100).record()


@pytest.mark.parametrize("two_d", [False, True])
def test_buoyancy_is_the_weight_of_the_displaced_fluid(two_d):
    from engine import BuoyancyPrms

    class P:
        pos = np.array([[0, 5.0, 0], [0, 1.5, 0], [0, 0.5, 0], [0, -3.0, 0]])
        rad = np.ones(4)
        force = np.zeros((4, 3))
    BuoyancyPrms("b", (0, -2.0, 0), 3.0, 1.0).apply(P, Context(1e-3, two_d, False, 0.0))
    if two_d:
        th = 2 * np.arccos(0.5)
        vol = [0.0, 0.5 * (th - np.sin(th)), np.pi * (np.pi - 0.5 * (th - np.sin(th))), np.pi]
    else:
        cap = np.pi * 0.25 * (3 - 0.5) / 3                     # a cap 0.5 deep
        vol = [0.0, cap, 4 * np.pi / 3 - cap, 4 * np.pi / 3]
    assert np.allclose(P.force[:, 1], 6.0 * np.array(vol), rtol=1e-14, atol=0)
    assert np.all(P.force[:, [0, 2]] == 0)


@pytest.mark.parametrize("args, match", [(("b", (0, 0, 0), 1.0, 0.0), "acceleration"),
                                         (("b", (0, -1), 1.0, 0.0), "acceleration"),
                                         (("b", (0, -1, 0), -1.0, 0.0), "fluidDensity"),
                                         (("b", (0, -1, 0), 1.0, "x"), "fluidHeight")])
def test_buoyancy_parameters_are_checked(args, match):
    from engine import BuoyancyPrms
    with pytest.raises(ValueError, match=match):
        BuoyancyPrms(*args)


@pytest.mark.slow
@pytest.mark.parametrize("model", sorted(damping_models.MODELS))
def test_resumes_bit_for_bit_in_a_new_process(model, tmp_path):
    sim = damping_models.MODELS[model]()
    sim.run(300)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(300)
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(300)\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {FIELDS!r}}})\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in FIELDS:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f


def _run(model, steps, out, ranks=1):
    from dembatch.schedulers import mpiexec
    code = ("import sys, damping_models, mpi_driver\n"
            "mpi_driver.EXTRA.update(damping_models.MODELS)\n"
            f"sys.argv = ['mpi_driver', {model!r}, '{steps}', {str(out)!r}]\n"
            "mpi_driver.main()\n")
    cmd = [sys.executable, "-c", code]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), *sys.path])
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return dict(np.load(out))


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model", sorted(damping_models.MODELS))
def test_one_rank_against_two(model, tmp_path):
    from test_parallel import rel
    one = _run(model, 600, tmp_path / "one.npz")
    two = _run(model, 600, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    assert rel(one, two, "pos") < 1e-9 and rel(one, two, "vel") < 1e-9
    assert rel(one, two, "angvel") < 1e-9
