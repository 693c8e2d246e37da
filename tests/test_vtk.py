"""VTK output (dembatch/vtk.py) read back with the VTK library's own reader
(vtkXMLUnstructuredGridReader; PyPI ``vtk``, the ``test`` extra): a job's snapshots as .vtu/.pvd
with the point counts, field names and values of the job's state; ``dembatch dump2vtk`` on ESyS
snapshot files against ESyS-Particle's own dump2vtk (tests/data/esys_dump2vtk, README there):
the same points, fields, values and bonds to 1e-9; one-line errors."""
from __future__ import annotations

import gzip
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner
from helpers import cli
from test_snapshots import TINY, chain

from dembatch.cli import main
from dembatch.vtk import job_to_vtk
from engine import Domain, Simulation
from engine.checkpoint import load_checkpoint
from engine.laws.nrot_bond import NRotBondPrms
from engine.snapshots import SnapshotFile, SnapshotReader
from jobs.jobdir import JobDir

DATA = Path(__file__).parent / "data" / "esys_dump2vtk"
POINT_FIELDS = ["radius", "particleTag", "particleMass", "Id", "velocity", "angular velocity",
                "displacement", "initial position"]


@pytest.fixture
def read_vtu():
    io = pytest.importorskip("vtkmodules.vtkIOXML", reason="the VTK library is not installed "
                             "(pip install vtk, or pip install -e '.[test]')")
    from vtkmodules.util.numpy_support import vtk_to_numpy

    def read(path) -> dict:
        r = io.vtkXMLUnstructuredGridReader()
        r.SetFileName(str(path))
        r.Update()
        if r.GetErrorCode():
            raise AssertionError(f"VTK cannot read {path}")
        g = r.GetOutput()
        pd, cd = g.GetPointData(), g.GetCellData()
        cells = [(g.GetCellType(c), tuple(g.GetCell(c).GetPointId(i) for i in range(
            g.GetCell(c).GetNumberOfPoints()))) for c in range(g.GetNumberOfCells())]
        return {"points": vtk_to_numpy(g.GetPoints().GetData()) if g.GetNumberOfPoints()
                else np.zeros((0, 3)),
                "point": {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k))
                          for k in range(pd.GetNumberOfArrays())},
                "cell": {cd.GetArrayName(k): vtk_to_numpy(cd.GetArray(k))
                         for k in range(cd.GetNumberOfArrays())},
                "cells": cells}
    return read


def _pvd(path) -> list[tuple[float, str]]:
    root = ET.parse(path).getroot()
    assert root.attrib["type"] == "Collection"
    return [(float(d.attrib["timestep"]), d.attrib["file"]) for d in root.iter("DataSet")]


def _fake_job(tmp_path, sim, steps, every) -> JobDir:
    d = tmp_path / "job7"
    d.mkdir()
    (d / "spec.json").write_text(json.dumps({"scenario": "ucs", "params": {}, "run": {}}))
    snaps = SnapshotFile(d / "snapshots.h5", every)
    sim.start()
    snaps.take(sim)
    for _ in range(steps):
        sim.step_once()
        if sim.step % every == 0:
            snaps.take(sim)
    snaps.commit()
    return JobDir(d)


def rot_chain() -> Simulation:
    n = 10
    sim = Simulation(Domain((-20, -5, -5), (20, 5, 5)), 2.5, 0.2, 1e-3, "RotSphere")
    x = np.arange(n) * 2.0 - n + 1.0
    vel = np.zeros((n, 3))
    vel[:, 0] = np.linspace(-1.0, 1.0, n) ** 3 * 4.0
    angvel = np.c_[np.linspace(0, 1, n), np.zeros(n), np.linspace(1, 0, n)]
    sim.add_particles(np.c_[x, np.zeros(n), np.zeros(n)], 1.0, vel=vel, angvel=angvel,
                      tags=np.arange(n) % 2 + 4)
    sim.add_connections(np.arange(n - 1), np.arange(1, n), 3)
    sim.add_interaction(NRotBondPrms("bonds", 10.0, 0.05, 3))
    return sim


def test_job_snapshots_read_back_with_vtk(tmp_path, read_vtu):
    sim = rot_chain()
    job = _fake_job(tmp_path, sim, 120, 30)
    pvd = job_to_vtk(job)
    entries = _pvd(pvd)
    assert [t for t, _ in entries] == pytest.approx([0.0, 0.03, 0.06, 0.09, 0.12])
    last = read_vtu(pvd.parent / entries[-1][1])
    p = sim.particles
    n, g = p.n, sim.bond_groups[0]
    assert last["points"].shape == (n, 3) and np.array_equal(last["points"], p.pos)
    assert list(last["point"]) == POINT_FIELDS + ["orientation", "broken bonds"]
    pt = last["point"]
    assert np.array_equal(pt["radius"], p.rad) and np.array_equal(pt["Id"], p.id)
    assert np.array_equal(pt["particleTag"], p.tag) and np.array_equal(pt["velocity"], p.vel)
    assert np.array_equal(pt["angular velocity"], p.angvel)
    assert np.array_equal(pt["orientation"], p.quat)
    assert np.array_equal(pt["displacement"], p.pos - p.pos0)
    assert np.allclose(pt["initial position"], p.pos0, rtol=0, atol=1e-12)
    assert g.n_broken > 0 and pt["broken bonds"].sum() == 2 * g.n_broken
    # cells: every particle as a vertex, then the intact bonds as lines
    assert len(last["cells"]) == n + g.n
    assert last["cells"][:n] == [(1, (k,)) for k in range(n)]
    assert sorted(c for t, c in last["cells"][n:] if t == 3) == sorted(
        zip(g.id1.tolist(), g.id2.tolist()))       # (ids are the slots here: 0..n-1)
    assert list(last["cell"]) == ["bondStrain", "bondTag"]
    assert (last["cell"]["bondTag"][n:] == 3).all() and (last["cell"]["bondTag"][:n] == -1).all()
    d = np.linalg.norm(p.pos[g.id1] - p.pos[g.id2], axis=1)
    r = p.rad[g.id1] + p.rad[g.id2]
    strain = dict(zip(zip(g.id1.tolist(), g.id2.tolist()), (d - r) / r))
    got = [strain[c] for _, c in last["cells"][n:]]
    assert np.allclose(last["cell"]["bondStrain"][n:], got, rtol=0, atol=1e-14)
    first = read_vtu(pvd.parent / entries[0][1])
    assert len(first["cells"]) == n + 9 and not first["point"]["broken bonds"].any()


def test_vtk_every_and_out(tmp_path, read_vtu):
    job = _fake_job(tmp_path, chain(), 60, 10)
    out = tmp_path / "elsewhere"
    r = CliRunner().invoke(main, ["vtk", str(job.path), "--every", "3", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert [f for _, f in _pvd(out / "job7.pvd")] == ["job7_0000000000.vtu",
                                                     "job7_0000000030.vtu",
                                                     "job7_0000000060.vtu"]
    v = read_vtu(out / "job7_0000000030.vtu")
    snap = SnapshotReader(job.snapshots_path).snapshot(30)
    assert np.array_equal(v["points"], snap["pos"])
    assert "angular velocity" not in v["point"] and "orientation" not in v["point"]
    assert not list(out.glob(".*.tmp"))


def test_vtk_without_snapshots_says_how_to_enable_them(tmp_path):
    d = tmp_path / "job3"
    d.mkdir()
    (d / "spec.json").write_text("{}")
    r = CliRunner().invoke(main, ["vtk", str(d)])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "no snapshots" in lines[0] and "snapshot_every" in lines[0]
    r = CliRunner().invoke(main, ["vtk", "job9", "--root", str(tmp_path)])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1


def _unpack(case: str, dest: Path) -> Path:
    dest.mkdir()
    for f in (DATA / case).glob("*.gz"):
        (dest / f.name[:-3]).write_bytes(gzip.decompress(f.read_bytes()))
    return dest


@pytest.mark.parametrize("case, rot, steps", [("rot_compress", True, (0, 5, 1000)),
                                               ("nrot_bonds", False, (0, 4, 500)),
                                               ("nrot_bonds_dembatch", False, (0, 4, 500))])
def test_dump2vtk_matches_esys_dump2vtk(case, rot, steps, tmp_path, read_vtu, monkeypatch):
    d = _unpack(case, tmp_path / case)
    monkeypatch.chdir(d)
    args = ["dump2vtk", "-i", "snapshot", "-o", "ours_", *(["-rot"] if rot else []),
            "-t", *map(str, steps)]
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    n_bonds = []
    for frame in range(steps[1]):
        esys, ours = read_vtu(d / f"esys_vtk_{frame}.vtu"), read_vtu(d / f"ours_{frame}.vtu")
        assert esys["points"].shape[0] > 0                  # (the recorded files are not empty)
        assert list(ours["point"]) == list(esys["point"])
        assert list(ours["cell"]) == list(esys["cell"]) == ["bondStrain", "bondTag"]
        assert np.allclose(ours["points"], esys["points"], rtol=0, atol=1e-9)
        for name, want in esys["point"].items():
            assert ours["point"][name].dtype == want.dtype, name
            assert ours["point"][name].shape == want.shape, name
            assert np.allclose(ours["point"][name], want, rtol=0, atol=1e-9), name
        assert ours["cells"] == esys["cells"]               # the same bonds, in ESyS's order
        for name, want in esys["cell"].items():
            assert np.allclose(ours["cell"][name], want, rtol=0, atol=1e-9), name
        n_bonds.append(len(esys["cells"]))
    assert n_bonds[0] > n_bonds[-1]                          # bonds broke
    assert [f for _, f in _pvd(d / "ours_.pvd")] == [f"ours_{k}.vtu" for k in range(steps[1])]
    assert _pvd(d / "ours_.pvd")[1][0] == pytest.approx(steps[2] * (2e-6 if rot else 1e-4))


def test_dump2vtk_missing_step_is_named_and_nothing_written(tmp_path):
    d = _unpack("nrot_bonds", tmp_path / "x")
    (d / "snapshot_t=1000_0.txt").unlink()
    r = CliRunner().invoke(main, ["dump2vtk", "-i", str(d / "snapshot"), "-o",
                                  str(d / "out_"), "-t", "0", "4", "500"])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "step 1000" in lines[0] and "snapshot_t=1000_0.txt" in lines[0]
    assert not list(d.glob("out_*"))
    (d / "snapshot_t=500_1.txt").unlink()                    # a header without its data file
    r = CliRunner().invoke(main, ["dump2vtk", "-i", str(d / "snapshot"), "-o",
                                  str(d / "out_"), "-t", "0", "2", "500"])
    assert r.exit_code == 2 and "step 500" in r.output and "snapshot_t=500_1.txt" in r.output
    assert len(r.output.strip().splitlines()) == 1


@pytest.mark.slow
def test_vtk_of_a_real_job_has_the_jobs_state(tmp_path, read_vtu):
    exp = tmp_path / "snap"
    exp.mkdir()
    (exp / "experiment.toml").write_text(TINY.replace('"time.steps" = 6000',
                                                      '"time.steps" = 2000'))
    root = tmp_path / "jobs"
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    assert cli("run", "job1", root=root).returncode == 0
    r = cli("vtk", "job1", root=root)
    assert r.returncode == 0, r.stderr
    job = root / "job1"
    entries = _pvd(job / "vtk" / "job1.pvd")
    assert len(entries) == 9 and entries[-1] == (pytest.approx(2000 * 2e-6),
                                                 "job1_0000002000.vtu")
    final = load_checkpoint(sorted(job.glob("ckpt_*.h5"))[-1])
    assert final.step == 2000
    v = read_vtu(job / "vtk" / entries[-1][1])
    p = final.particles
    assert v["points"].shape == (p.n, 3) and np.array_equal(v["points"], p.pos)
    for name, want in (("Id", p.id), ("radius", p.rad), ("velocity", p.vel),
                       ("angular velocity", p.angvel), ("orientation", p.quat),
                       ("displacement", p.pos - p.pos0), ("particleMass", p.mass)):
        assert np.array_equal(v["point"][name], want), name
    g = final.bond_groups[0]
    assert len(v["cells"]) == p.n + g.n
    assert v["point"]["broken bonds"].sum() == 2 * g.broken_step.shape[0]
    with h5py.File(job / "snapshots.h5") as f:
        assert f["step"][()].tolist() == list(range(0, 2001, 250))


@pytest.mark.parametrize("cmd", ["vtk", "dump2vtk"])
def test_help(cmd):
    r = CliRunner().invoke(main, [cmd, "--help"])
    assert r.exit_code == 0 and "Usage" in r.output
