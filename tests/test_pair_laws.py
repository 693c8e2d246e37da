"""The pair laws HertzMindlinVisco, LinearDashpot and VWFriction and the elastic sphere body
(engine/laws/hertz_mindlin_visco.py, linear_dashpot.py, vw_friction.py, elastic_sphere_body.py)
beyond their ESyS agreement cases (tests/data/esys/j_hertz_mindlin_visco, j_linear_dashpot*,
j_vw_friction*, j_sphere_body*): in a settling heap, through a checkpoint resumed in a new
process (bit for bit), and on two MPI ranks (tests/pair_models.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pair_models
import pytest
from helpers import rel_dev as _rel
from helpers import run_model

from engine.checkpoint import load_checkpoint, save_checkpoint

HERE = Path(__file__).parent
FIELDS = ("id", "pos", "vel", "angvel", "force", "pos_rebuild")
LAWS = sorted(pair_models.LAWS)


def _state(sim):
    g = sim.group("contacts")
    out = {f: getattr(sim.particles, f) for f in FIELDS}
    if getattr(g, "history", None) is not None:
        out["hist"] = g.history
    for name, b in sim.sphere_bodies.items():
        out["body_" + name] = np.concatenate([b.centre, b.force])
    return out


@pytest.mark.parametrize("law", LAWS)
def test_law_settles_a_heap(law):
    sim = pair_models.build(law)
    p = sim.particles

    def kinetic():
        return float((p.mass * (p.vel ** 2).sum(axis=1)).sum())
    sim.run(500)
    early = kinetic()
    sim.run(1000)
    assert p.pos[:, 1].min() > 0.0                                  # held up by the floor
    assert kinetic() < 0.25 * early                                 # and settling (a single
    # rattler's speed is chaotic: the whole heap's kinetic energy is not)
    if law == "NRotElasticSphereBodyPrms":
        b = sim.sphere_body("ball")
        gap = np.linalg.norm(p.pos - b.centre, axis=1) - b.radius - p.rad
        assert gap.min() > -0.1 * p.rad.min()                       # the body keeps them out
        assert b.force[1] > 0 and (gap < 0).sum() > 0              # it holds some up
    elif law.startswith("VWFriction"):
        g = sim.group("contacts")
        assert np.linalg.norm(g.history, axis=1).max() > 0          # shear forces (dt set)


def test_parameters_are_checked():
    from engine import (
        HertzMindlinViscoPrms,
        LinearDashpotPrms,
        NRotElasticSphereBodyPrms,
        VWFrictionPrms,
    )
    for make, msg in (
            (lambda: HertzMindlinViscoPrms("h", 1e4, 0.3, 0.4, 0.0), "restitution must be in"),
            (lambda: HertzMindlinViscoPrms("h", 1e4, 0.5, 0.4, 0.5), "poissonsRatio must be in"),
            (lambda: LinearDashpotPrms("d", -1.0, 1.0), "damp must be >= 0"),
            (lambda: LinearDashpotPrms("d", 1.0, 0.0), "cutoff must be > 0"),
            (lambda: VWFrictionPrms("v", 1e3, 0.5, 1e2, -0.1), "alpha must be >= 0"),
            (lambda: VWFrictionPrms("v", 0.0, 0.5, 1e2, 0.1), "normalK must be > 0"),
            (lambda: NRotElasticSphereBodyPrms("s", "", 1.0), "sphereName must be"),
            (lambda: NRotElasticSphereBodyPrms("s", "b", -1.0), "normalK must be > 0")):
        with pytest.raises(ValueError, match=msg) as e:
            make()
        assert "\n" not in str(e.value)


def test_vw_friction_weakens_with_slip_speed():
    """velocity_weakening=True: a pair sliding at |v_t| feels mu = staticMu / (1 + 2 alpha
    |v_t|) times the normal force; the default (ESyS 2.3.5) has no shear force until the time
    step is set after the group exists, and then mu = staticMu."""
    from engine import Domain, Simulation, VWFrictionPrms

    def shear(set_dt=False, **kw):
        sim = Simulation(Domain((-5, -5, -5), (5, 5, 5)), 2.5, 0.1, 1e-3)
        sim.add_particles([(0, 0, 0), (0, 1.9, 0)], [1.0, 1.0], mass=[1.0, 1.0],
                          vel=[(0, 0, 0), (2.0, 0, 0)])
        sim.add_interaction(VWFrictionPrms("vw", 1e3, 0.5, 1e5, 0.25, **kw))
        if set_dt:
            sim.set_dt(1e-3)
        sim.run(1)
        f = sim.particles.force[0]
        return abs(f[0]) / abs(f[1])           # |F_s| / |F_n| (the shear spring is stiff)
    assert shear(velocity_weakening=True) == pytest.approx(0.5 / (1 + 2 * 0.25 * 2.0), 1e-3)
    assert shear() == 0.0
    assert shear(set_dt=True) == pytest.approx(0.5, 1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_law_resumes_bit_for_bit_in_a_new_process(law, tmp_path):
    sim = pair_models.build(law)
    sim.run(400)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(400)
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np, sys\n"
            f"sys.path.insert(0, {str(HERE)!r})\n"
            f"from test_pair_laws import _state\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(400)\n"
            f"np.savez({str(out)!r}, **_state(s))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got, want = np.load(out), _state(sim)
    assert sorted(got.files) == sorted(want)
    for f in want:
        assert np.array_equal(got[f], want[f]), f


def test_sphere_body_and_vw_time_step_in_a_checkpoint(tmp_path):
    from engine import Domain, NRotElasticSphereBodyPrms, Simulation, VWFrictionPrms
    sim = Simulation(Domain((-5, -5, -5), (5, 5, 5)), 2.5, 0.1, 1e-3)
    sim.add_particles([(0, 1.45, 0), (3.8, 0, 0)], [0.5, 0.5])
    sim.add_sphere_body("ball", (0, 0, 0), 1.0).move_by((0.0, 0.1, 0.0))
    sim.add_interaction(NRotElasticSphereBodyPrms("b", "ball", 100.0))
    sim.add_interaction(VWFrictionPrms("vw", 1e3, 0.5, 1e2, 0.1))
    sim.set_dt(2e-3)
    sim.run(3)
    save_checkpoint(sim, tmp_path / "c.h5")
    s = load_checkpoint(tmp_path / "c.h5")
    a, b = sim.sphere_body("ball"), s.sphere_body("ball")
    for f in ("centre", "centre0", "force"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert b.radius == 1.0 and b.force[1] > 0
    assert s.group("vw").shear_dt == 2e-3
    assert np.array_equal(s.group("b").candidates, [0])


def _run(model, steps, out, ranks=1):
    return run_model(HERE / "pair_models.py", model, steps, out, ranks)



@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_law_on_two_ranks(law, tmp_path):
    # the frictional heaps are chaotic: the round-off of the ranks' other summation order
    # grows about 30-fold per 100 steps (as for NRotFrictionPrms in the same heap)
    steps = 300 if law.startswith("VWFriction") else 800
    one = _run("pair-" + law, steps, tmp_path / "one.npz")
    two = _run("pair-" + law, steps, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    for f in ("pos", "vel", "angvel", "series_floor_force"):
        assert _rel(one, two, f) < 1e-9, f
    if "series_count" in one:
        assert np.array_equal(one["series_count"], two["series_count"])
    if one["sphere_bodies"].size:
        assert _rel(one, two, "sphere_bodies") < 1e-9
        assert np.abs(one["sphere_bodies"][0, 3:]).max() > 0


def test_sphere_body_calls_of_the_esys_layer(tmp_path):
    script = tmp_path / "s.py"
    script.write_text(
        "from esys.lsm import *\n"
        "from esys.lsm.util import Vec3, BoundingBox\n"
        "sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])\n"
        "sim.initNeighbourSearch(particleType='NRotSphere', gridSpacing=2.5, verletDist=0.2)\n"
        "sim.setTimeStepSize(0.001)\n"
        "sim.setSpatialDomain(BoundingBox(Vec3(-5,-5,-5), Vec3(5,5,5)))\n"
        "sim.createParticle(NRotSphere(id=0, posn=Vec3(0, 1.4, 0), radius=0.5, mass=1.0))\n"
        "sim.createSphereBody(name='ball', posn=Vec3(0, 0, 0), radius=1.0)\n"
        "sim.createInteractionGroup(NRotElasticSphereBodyPrms(name='b', sphereName='ball',"
        " normalK=100.0))\n"
        "sim.runTimeStep()\n"
        "print(sim.getSphereBodyForce('ball'))\n"
        "sim.moveSphereBodyBy(sphereName='ball', d=Vec3(0.0, 0.5, 0.0))\n"
        "print(sim.getSphereBodyPosition(name='ball'))\n"
        "for call in (lambda: sim.removeInteractionGroup('b'),\n"
        "             lambda: sim.getSphereBodyPosition('nothing'),\n"
        "             lambda: sim.createInteractionGroup(\n"
        "                 NRotElasticSphereBodyPrms('c', 'x', 1.0))):\n"
        "    try:\n"
        "        call()\n"
        "    except ValueError as e:\n"
        "        print('error:', e)\n")
    from helpers import run_esys_script
    out = run_esys_script(script, tmp_path).splitlines()
    f = [float(v) for v in out[0].split()]
    assert f[0] == 0.0 and f[2] == 0.0
    assert f[1] == pytest.approx(3.141592654 * 0.5 * 100.0 * 0.1, 1e-5)  # pi r k (r - dist)
    assert [float(v) for v in out[1].split()] == [0.0, 0.5, 0.0]
    assert "sphere body groups neither" not in out[2] and "'b'" in out[2]
    assert "no sphere body named 'nothing'" in out[3]
    assert "no sphere body named 'x'" in out[4]
