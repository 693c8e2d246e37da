"""ESyS's particle stress fields (engine/stress.py) beyond the byte-for-byte ESyS cases of
tests/data/esys_savers/sigma_*: a law that does not give its application points fails in one
line naming it; a saver created mid-run gets the recorded force pass; the cases on 2 ranks."""
from __future__ import annotations

import gzip
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import run_esys_script

DATA = Path(__file__).parent / "data" / "esys_savers"

HEAD = """from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
sim.createParticle(NRotSphere(id=0, posn=Vec3(0,0,0), radius=0.5, mass=1.0))
sim.createParticle(NRotSphere(id=1, posn=Vec3(0.9,0,0), radius=0.5, mass=1.0))
"""


def test_law_without_points_is_one_line_error(tmp_path):
    script = tmp_path / "script.py"
    script.write_text(HEAD + 'sim.createInteractionGroup(HertzMindlinViscoPrms(name="vw", '
                      'youngsModulus=1000.0, poissonsRatio=0.3, dynamicMu=0.4, restitution=0.8))\n'
                      'sim.createFieldSaver(ParticleScalarFieldSaverPrms("sigma_d", "f", "SUM", '
                      '0, 10, 1))\nsim.run()\n')
    with pytest.raises(ValueError) as exc:
        run_esys_script(script, tmp_path)
    text = str(exc.value)
    assert "'vw' (HertzMindlinViscoPrms) does not provide its forces' application points" in text
    assert "\n" not in text


def test_stress_of_a_pair_by_hand(tmp_path, monkeypatch):
    """Two NRotSpheres pressed together in x: s_00 = -F_x (c - x)_x on each, sigma_d as ESyS
    (squared Frobenius norm of s - tr(s) I); without a stress saver before the step a request
    is a one-line error (the groups kept no force records)."""
    from engine import fields
    from engine.compat import lsm
    from engine.compat.vec import BoundingBox, Vec3

    monkeypatch.chdir(tmp_path)             # the saver's file
    sim = lsm.LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
    sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
    sim.setTimeStepSize(0.001)
    sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))
    sim.createParticle(lsm.NRotSphere(id=0, posn=Vec3(0, 0, 0), radius=0.5, mass=1.0))
    sim.createParticle(lsm.NRotSphere(id=1, posn=Vec3(0.9, 0, 0), radius=0.5, mass=1.0))
    sim.createInteractionGroup(lsm.NRotElasticPrms(name="e", normalK=1000.0, scaling=False))
    sim.setNumTimeSteps(1)
    sim.run()
    eng = sim._engine()
    with pytest.raises(ValueError, match="needs the force records of interaction groups e") as e:
        fields.particle_field(eng, "sigma_xx_2d")        # no saver asked before the step
    assert "\n" not in str(e.value)
    sim = lsm.LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
    sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.2)
    sim.setTimeStepSize(0.001)
    sim.setSpatialDomain(BoundingBox(Vec3(-10, -10, -10), Vec3(10, 10, 10)))
    sim.createParticle(lsm.NRotSphere(id=0, posn=Vec3(0, 0, 0), radius=0.5, mass=1.0))
    sim.createParticle(lsm.NRotSphere(id=1, posn=Vec3(0.9, 0, 0), radius=0.5, mass=1.0))
    sim.createInteractionGroup(lsm.NRotElasticPrms(name="e", normalK=1000.0, scaling=False))
    sim.createFieldSaver(lsm.ParticleScalarFieldSaverPrms("sigma_d", "sd.dat", "SUM", 0, 1, 1))
    sim.setNumTimeSteps(1)
    sim.run()
    eng = sim._engine()
    sxx = fields.particle_field(eng, "sigma_xx_2d").values
    # at the force pass: x = 0 and 0.9, c = 0.45, F on particle 0 = -100 x
    expect = 100.0 * 0.45 / (np.pi * 0.25)     # s_00 -= F_x (c - x)_x
    assert np.allclose(sxx, [expect, expect], rtol=1e-12, atol=0)
    sd = fields.particle_field(eng, "sigma_d").values
    s00 = expect * np.pi * 0.25
    assert np.allclose(sd, 2 * s00 ** 2, rtol=1e-12)     # diag(s00,0,0) - s00 I: (0, s00, s00)
    assert eng.record_force_pass
    sim.setNumTimeSteps(2)
    sim.run()
    assert eng.force_pass[0] == eng.step


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("case", ["sigma_2d", "sigma_3d", "sigma_pairs_2d", "sigma_pairs_3d",
                                  "sigma_bonds_3d", "sigma_thermal_3d"])
def test_stress_on_two_ranks(case, mpiexec, tmp_path):
    """The cases on 2 ranks split at x = 0 (particles on both sides): the files ESyS wrote
    with 1 worker (and, measured, with 2)."""
    shutil.copy(DATA / case / "script.py", tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run([mpiexec, "-n", "2", sys.executable, "-m", "dembatch.cli", "esys",
                        "script.py"], cwd=tmp_path, env=dict(env, NW="2"), capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    data = gzip.decompress((DATA / case / "esys_files.txt.gz").read_bytes())
    k = 0
    while k < len(data):
        end = data.index(b"\n", k)
        _, name, size = data[k:end].split(b" ")
        assert (tmp_path / name.decode()).read_bytes() == data[end + 1:end + 1 + int(size)], name
        k = end + 1 + int(size)
