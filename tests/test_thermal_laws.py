"""ESyS 2.3.5's thermal family (engine/thermal.py, engine/laws/rot_thermal_*.py) beyond the ESyS
agreement cases (tests/data/esys/n_thermal_*, o_thermal_*: there the temperatures never
change, as in ESyS's binary): the optional heat step against the source's formulas, the esys.lsm
RotThermalSphere, one-line errors, a checkpoint resumed in a new process (bit for bit) and two
MPI ranks (tests/thermal_models.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import thermal_models
from helpers import run_model

from engine import (
    Domain,
    RotThermalBondPrms,
    RotThermalElasticPrms,
    RotThermalFrictionPrms,
    Simulation,
)
from engine.checkpoint import load_checkpoint, save_checkpoint

HERE = Path(__file__).parent


def _pair(gap=0.5, r=(1.0, 0.6), temps=(10.0, 30.0), vel=((0, 0, 0), (0, 0, 0)), cp=(1.0, 2.0),
          expansion=0.0, two_d=False):
    lo, hi = ((-10, -10, 0), (10, 10, 0)) if two_d else ((-10,) * 3, (10,) * 3)
    sim = Simulation(Domain(lo, hi, two_d=two_d), 3.0, 1.0, 1e-3, "RotThermalSphere")
    x2 = r[0] + r[1] + gap
    sim.add_particles([(0, 0, 0), (x2, 0, 0)], np.array(r), mass=np.array([1.0, 0.5]),
                      vel=np.array(vel, float),
                      thermal={"temperature": np.array(temps), "temperature_ini":
                               np.array(temps), "heat_capacity": np.array(cp),
                               "expansion": [(0.0, expansion, 0.0)] * 2})
    return sim


def test_conduction_follows_the_source_formula():
    """Two spheres apart (but in the Verlet list): dT1 = dt 1.5 h (T2 - T1)/d^2 each step,
    h = diffusivity 2 rmin^2 (r1 + r2); the sum of the temperatures is kept."""
    sim = _pair()
    sim.add_interaction(RotThermalElasticPrms("e", 1000.0, 0.1))
    sim.heat_step = True
    d2 = (1.0 + 0.6 + 0.5) ** 2
    h = 0.1 * 2 * 0.6 ** 2 * 1.6
    t1, t2 = 10.0, 30.0
    for _ in range(50):
        sim.step_once()
        q = sim.dt * 1.5 * h * (t2 - t1) / d2
        t1, t2 = t1 + q, t2 - q
    p = sim.particles
    assert np.allclose(p.temperature, [t1, t2], rtol=0, atol=1e-12 * 30)
    assert abs(p.temperature.sum() - 40.0) < 1e-12
    assert np.array_equal(p.rad, [1.0, 0.6])          # no expansion coefficient


def test_frictional_heating_and_expansion_follow_the_source_formula():
    """A sliding contact: T_i += Q share_i / (m_i Cp_i) with Q = F_s . ds, shared r^3 : r'^3;
    then r = r_ini (1 + a1 (T - T_ini))."""
    sim = _pair(gap=-0.05, temps=(20.0, 20.0), vel=((0, 0, 0), (0, 3.0, 0)), expansion=1e-3)
    sim.add_interaction(RotThermalFrictionPrms("f", 1000.0, 0.3, 0.5, 4000.0, 0.0))
    sim.set_dt(1e-3)
    sim.heat_step = True
    p = sim.particles
    g = sim.group("f")
    slipped = 0
    for _ in range(20):
        before, (r1, r2) = p.temperature.copy(), p.rad.copy()
        sim.step_once()
        q = float(g.history[0, 0:3] @ g.history[0, 4:7]) if g.history[0, 3] else 0.0
        slipped += bool(g.history[0, 3])
        ratio = r1 ** 3 / (r1 ** 3 + r2 ** 3)
        expect = before + np.array([q * ratio / (1.0 * 1.0), q * (1 - ratio) / (0.5 * 2.0)])
        assert np.allclose(p.temperature, expect, rtol=0, atol=1e-12 * 20)
        assert np.allclose(p.rad, [1.0, 0.6] * (1 + 1e-3 * (p.temperature - 20.0)), rtol=1e-15)
    assert slipped > 5 and p.temperature.min() > 20.0


def test_binary_default_keeps_temperatures():
    sim = _pair(gap=-0.05, vel=((0, 0, 0), (0, 3.0, 0)), expansion=1e-3)
    sim.add_interaction(RotThermalFrictionPrms("f", 1000.0, 0.3, 0.5, 4000.0, 0.5))
    sim.set_dt(1e-3)
    sim.run(20)
    assert np.array_equal(sim.particles.temperature, [10.0, 30.0])
    assert np.array_equal(sim.particles.rad, [1.0, 0.6])


ESYS_SCRIPT = """
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="RotThermalSphere", gridSpacing=3.0, verletDist=0.3)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))
p = RotThermalSphere(id=0, posn=Vec3(0, 0, 0), radius=1.0, mass=2.0)
p.setTemperature(25.0); p.setEquilibTemperature(20.0); p.setCp(3.0); p.setExpansionCoeff1(1e-4)
p.setAngularVelocity(Vec3(0, 0, 1))
sim.createParticle(p)
sim.createParticle(NRotSphere(id=1, posn=Vec3(5, 0, 0), radius=0.5, mass=1.0))
try:
    sim.createParticle(RotSphere(id=2, posn=Vec3(-5, 0, 0), radius=0.5, mass=1.0))
except RuntimeError as e:
    print("refused", type(e).__name__)
sim.runTimeStep()
class V:
    def visitRotThermalSphere(self, q):
        print("visit", q.getId(), q.getTemperature())
sim.visitParticlesWithId([0, 1], V())
for q in sim.getParticleList():
    print(type(q).__name__, q.getId(), q.getTemperature(), q.getEquilibTemperature(), q.getCp(),
          q.getEquilibRadius(), q.getExpansionCoeff1(), q.getAngularVelocity().Z(),
          q.getAngularAcceleration().Z())
sim.exit()
"""


def test_esys_thermal_sphere(tmp_path):
    from helpers import run_esys_script
    script = tmp_path / "s.py"
    script.write_text(ESYS_SCRIPT)
    lines = run_esys_script(script, tmp_path).split("\n")
    assert lines[:3] == ["refused ParticleTypeError", "visit 0 25.0", "visit 1 0.0"]
    assert lines[3] == "RotThermalSphere 0 25.0 20.0 3.0 1.0 0.0001 1.0 0.0"
    assert lines[4] == "RotThermalSphere 1 0.0 0.0 0.0 0.5 0.0 0.0 0.0"
    sim = Simulation(Domain((-5,) * 3, (5,) * 3), 2.0, 0.2, 1e-3, "RotThermalSphere")
    sim.add_particles([(0, 0, 0)], 0.5, mass=2.0)
    assert sim.particles.inertia[0] == 0.5 * 2.0 * 0.25        # 0.5 m r^2, as ESyS


def test_parameters_are_checked():
    with pytest.raises(ValueError, match="RotThermalElasticPrms: normalK must be > 0"):
        RotThermalElasticPrms("e", -1.0, 0.1)
    with pytest.raises(ValueError, match="RotThermalFrictionPrms: staticMu must be >= 0"):
        RotThermalFrictionPrms("f", 1.0, 0.1, -0.5, 1.0, 0.1)
    with pytest.raises(ValueError, match="RotThermalBondPrms: shearBrkForce must be > 0"):
        RotThermalBondPrms("b", 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.1, 1)
    with pytest.raises(ValueError, match="RotThermalBondPrms: tag must be an integer"):
        RotThermalBondPrms("b", 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 1.5)
    sim = Simulation(Domain((-5,) * 3, (5,) * 3), 2.0, 0.2, 1e-3, "RotSphere")
    with pytest.raises(ValueError, match="needs particleType='RotThermalSphere'"):
        sim.add_interaction(RotThermalElasticPrms("e", 1.0, 0.1))
    hot = _pair(cp=(1.0, 0.0))
    hot.add_interaction(RotThermalElasticPrms("e", 1.0, 0.1))
    hot.heat_step = True
    with pytest.raises(ValueError, match="particle 1 has heat capacity Cp = 0.0"):
        hot.step_once()


@pytest.mark.slow
@pytest.mark.parametrize("model", ["thermal-friction", "thermal-bonded"])
def test_thermal_model_resumes_bit_for_bit_in_a_new_process(model, tmp_path):
    sim = thermal_models.build(model)
    sim.run(300)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    assert load_checkpoint(ckpt).group("contacts").law_dt == sim.dt
    sim.run(300)
    out = tmp_path / "resumed.npz"
    fields = thermal_models.FIELDS
    code = (f"import numpy as np\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(300)\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {fields!r}}}, "
            f"hist=s.group('contacts').history)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in fields:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f
    assert np.array_equal(got["hist"], sim.group("contacts").history)
    assert sim.particles.temperature.std() > 0 and np.isfinite(sim.particles.temperature).all()


def _run(model, steps, out, ranks=1):
    return run_model(HERE / "thermal_models.py", model, steps, out, ranks)


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model,steps", [("thermal-friction", 300), ("thermal-bonded", 400)])
def test_thermal_model_on_two_ranks(model, steps, tmp_path):
    """The ranks sum forces in another order: the runs part by round-off, which the contacts
    amplify (friction: 1e-13 after 50 steps, 2e-10 after 400), so the runs are kept short."""
    one = _run(model, steps, tmp_path / "one.npz")
    two = _run(model, steps, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    assert int(one["bonds"]) == int(two["bonds"])
    for f in ("pos", "vel", "angvel", "temperature", "rad"):
        err = np.abs(one[f] - two[f]).max() / max(np.abs(one[f]).max(), 1e-300)
        assert err < 1e-9, f"{f}: {err:.2e}"


def test_snapshot_of_a_thermal_bond_model_is_byte_identical_to_esys(tmp_path):
    """createCheckPointer data file of RotThermalSpheres (29 fields, as RotSphere) and a
    RotThermalBond group (named "RotThermBonded" there)."""
    from helpers import run_esys_script
    data = HERE / "data" / "esys_snapshots"
    run_esys_script(data / "thermal_bond.py", tmp_path)
    ref = (data / "thermal_bond_t=100_1.txt").read_text()
    assert "RotThermBonded" in ref
    assert (tmp_path / "snap_t=100_1.txt").read_text() == ref
