"""ESyS CheckPointer snapshots: the files we write are byte-identical to ESyS's for the
tutorial's bingle_chk set-up (data files recorded from ESyS-Particle 2.3.5)."""
from pathlib import Path

import numpy as np
import pytest

from engine.compat.lsm import LsmMpi, NRotElasticPrms, NRotSphere
from engine.compat.snapshot import CheckPointPrms, read_snapshot
from engine.compat.vec import BoundingBox, Vec3

DATA = Path(__file__).parent / "data" / "esys_snapshots"


def _bingle(prefix):
    sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
    sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
    sim.setNumTimeSteps(10000)
    sim.setTimeStepSize(0.001)
    sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))
    p = NRotSphere(id=0, posn=Vec3(-5, 5, -5), radius=1.0, mass=1.0)
    p.setLinearVelocity(Vec3(1.0, -1.0, 1.0))
    sim.createParticle(p)
    p = NRotSphere(id=1, posn=Vec3(5, 5, 5), radius=1.5, mass=2.0)
    p.setLinearVelocity(Vec3(-1.0, -1.0, -1.0))
    sim.createParticle(p)
    sim.createInteractionGroup(NRotElasticPrms(name="elastic_repulsion", normalK=10000.0,
                                               scaling=True))
    sim.createCheckPointer(CheckPointPrms(fileNamePrefix=prefix, beginTimeStep=0,
                                          endTimeStep=10000, timeStepIncr=100))
    sim.run()


def test_bingle_snapshots_byte_identical_to_esys(tmp_path):
    _bingle(str(tmp_path / "bingle_data"))
    written = sorted(tmp_path.glob("bingle_data_t=*_1.txt"))
    assert len(written) == 101
    for ref in sorted(DATA.glob("bingle_data_t=*_1.txt")):
        assert (tmp_path / ref.name).read_text() == ref.read_text(), ref.name
    header = (tmp_path / "bingle_data_t=5000_0.txt").read_text().splitlines()
    assert header[0] == "V 3" and header[1] == "10000" and header[3] == "5000"
    assert header[5] == "BoundingBox -20 -20 -20 20 20 20"
    assert header[-1] == "bingle_data_t=5000_1.txt"


def test_read_snapshot_roundtrip(tmp_path):
    _bingle(str(tmp_path / "b"))
    s = read_snapshot(tmp_path / "b_t=0_1.txt")
    assert s["id"].tolist() == [0, 1]
    assert np.allclose(s["pos"], [[-5, 5, -5], [5, 5, 5]])
    assert s["tag"].tolist() == [-1, -1]


def test_checkpointprms_validates():
    with pytest.raises(ValueError, match="timeStepIncr"):
        CheckPointPrms("x", 0, 10, 0)
    with pytest.raises(ValueError, match="endTimeStep"):
        CheckPointPrms("x", 10, 5, 1)
    assert CheckPointPrms("x", 0, 95, 10).is_save_step(95)


def test_particle_list_before_checkpointer_keeps_step_zero(tmp_path):
    sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
    sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.5)
    sim.setNumTimeSteps(10)
    sim.setTimeStepSize(0.001)
    sim.setSpatialDomain(BoundingBox(Vec3(-20, -20, -20), Vec3(20, 20, 20)))
    sim.createParticle(NRotSphere(id=0, posn=Vec3(0, 0, 0), radius=1.0, mass=1.0))
    assert len(sim.getParticleList()) == 1
    sim.createCheckPointer(CheckPointPrms(fileNamePrefix=str(tmp_path / "c"), beginTimeStep=0,
                                          endTimeStep=10, timeStepIncr=5))
    sim.run()
    assert sorted(p.name for p in tmp_path.glob("c_t=*_1.txt")) == [
        "c_t=0_1.txt", "c_t=10_1.txt", "c_t=5_1.txt"]


def test_brittle_beam_snapshot_byte_identical_to_esys(tmp_path):
    """ESyS names a BrittleBeam group "RotBonded" in its snapshots."""
    from helpers import run_esys_script
    run_esys_script(DATA / "brittle_beam.py", tmp_path)
    ref = (DATA / "brittle_beam_t=10_1.txt").read_text()
    assert "RotBonded" in ref
    assert (tmp_path / "snap_t=10_1.txt").read_text() == ref
