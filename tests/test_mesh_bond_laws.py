"""ESyS 2.3.5's soft bonded wall and bonded / elastic mesh laws beyond the ESyS agreement cases
(tests/data/esys/k_soft_bonded_wall_*, k_bonded_trimesh_*, k_linmesh_*): parameter checks, a
heap bonded to a wall or mesh, resumed from a checkpoint in a new process (bit for bit), and on
two MPI ranks (tests/mesh_bond_models.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mesh_bond_models
import numpy as np
import pytest
from helpers import rel_dev as _rel
from helpers import run_model

from dembatch.schedulers import mpiexec
from engine.checkpoint import save_checkpoint

HERE = Path(__file__).parent
FIELDS = ("id", "pos", "vel", "force", "pos_rebuild")
MODELS = sorted(mesh_bond_models.MODELS)


def test_soft_bonded_wall_parameters_are_checked():
    from engine import NRotSoftBondedWallPrms as P
    with pytest.raises(ValueError, match="NRotSoftBondedWallPrms: normalK must be > 0"):
        P("s", "w", 0.0, 1.0, 1, -1, True)
    with pytest.raises(ValueError, match="NRotSoftBondedWallPrms: shearK must be >= 0"):
        P("s", "w", 1.0, -1.0, 1, -1, True)
    with pytest.raises(ValueError, match="NRotSoftBondedWallPrms: tagMask must be an integer"):
        P("s", "w", 1.0, 1.0, 1, 1.5, True)
    with pytest.raises(ValueError, match="NRotSoftBondedWallPrms: scaling must be True or False"):
        P("s", "w", 1.0, 1.0, 1, -1, "yes")


def test_soft_bonded_wall_holds_the_bottom_layer():
    sim = mesh_bond_models.soft_wall()
    g = sim.group("soft")
    sim.run(400)
    p = sim.particles
    bonded = (p.tag & 1) == 1
    assert g.slots.shape[0] == bonded.sum() > 10
    assert np.array_equal(np.sort(g.slots), np.flatnonzero(bonded))
    # the servo keeps the bonds' pull along its direction at the target (within a step's drift)
    target = np.array([3.0, -10.0, 1.0])
    fh = target / np.linalg.norm(target)
    assert abs(sim.walls["floor"].force @ fh - np.linalg.norm(target)) < 0.5


def test_bonded_trimesh_parameters_are_checked():
    from engine.laws.bonded_trimesh import MeshGapBuildPrms, MeshTagBuildPrms
    from engine.laws.bonded_trimesh import NRotBondedTriMeshPrms as P
    with pytest.raises(ValueError, match="NRotBondedTriMeshPrms: breakDistance must be > 0"):
        P("b", "m", 1.0, 0.0, MeshTagBuildPrms(1, -1))
    with pytest.raises(ValueError, match="NRotBondedTriMeshPrms: buildPrms must be"):
        P("b", "m", 1.0, 0.1, 3)
    with pytest.raises(ValueError, match="MeshGapBuildPrms: maxDistance must be > 0"):
        MeshGapBuildPrms(-0.1)
    with pytest.raises(ValueError, match="MeshTagBuildPrms: mask must be an integer"):
        MeshTagBuildPrms(1, 0.5)
    sim = mesh_bond_models._heap()
    with pytest.raises(ValueError, match="NRotBondedTriMeshPrms: no mesh named 'm'"):
        sim.add_interaction(P("b", "m", 1.0, 0.1, MeshGapBuildPrms(0.1)))


def test_bonded_trimesh_bonds_each_particle_once_and_breaks():
    sim = mesh_bond_models.trimesh_gap()
    g = sim.group("mesh_bonds")
    p = sim.particles
    assert np.unique(g.b_pid).shape[0] == g.b_pid.shape[0] > 10
    gap = np.abs(p.pos[g.slots, 1] - p.rad[g.slots])
    assert gap.max() < 0.1
    sim.run(700)
    assert 0 < g.n_bonds < g.b_pid.shape[0]          # some broke
    assert np.array_equal(np.flatnonzero(g.b_broken == 0), g.rows)


def test_linmesh_parameters_are_checked():
    from engine.laws.bonded_linmesh import NRotBondedLinMeshPrms
    from engine.laws.bonded_trimesh import MeshTagBuildPrms
    from engine.laws.linmesh import NRotElasticLinMeshPrms, NRotElasticMesh2DPrms
    with pytest.raises(ValueError, match="NRotElasticLinMeshPrms: normalK must be > 0"):
        NRotElasticLinMeshPrms("e", "line", -1.0)
    with pytest.raises(ValueError, match="NRotElasticMesh2DPrms: meshName must be"):
        NRotElasticMesh2DPrms("e", "", 1.0)
    with pytest.raises(ValueError, match="NRotBondedLinMeshPrms: buildPrms must be"):
        NRotBondedLinMeshPrms("b", "line", 1.0, 0.1, None)
    sim = mesh_bond_models._heap(two_d=True)
    with pytest.raises(ValueError, match="NRotBondedLinMeshPrms: no 2D mesh named 'line'"):
        sim.add_interaction(NRotBondedLinMeshPrms("b", "line", 1.0, 0.1, MeshTagBuildPrms(1, 1)))


def _line_sim(pos, rad):
    from engine import Domain, Simulation
    from engine.laws.linmesh import NRotElasticLinMeshPrms
    sim = Simulation(Domain((-10, -10, -1), (10, 10, 1), two_d=True), 2.0, 0.2, 1e-3)
    sim.add_particles(np.array(pos, float), np.array(rad, float))
    mesh_bond_models._line_floor(sim)
    sim.add_interaction(NRotElasticLinMeshPrms("line_contact", "line", 100.0))
    sim.start()
    sim.compute_forces()
    return sim


def test_elastic_linmesh_edge_behind_edge_and_corner_forces():
    # over edge 0 (normal +y), behind it (pushed along +y too, as ESyS), past the end node
    sim = _line_sim([(-3.0, 0.4, 0), (-2.0, -0.3, 0), (4.3, 0.1, 0)], [0.5, 0.5, 0.5])
    f = sim.particles.force
    assert np.allclose(f[0], (0, 100.0 * 0.1, 0))
    assert np.allclose(f[1], (0, 100.0 * 0.2, 0))
    d = np.array([0.3, 0.1, 0.0])
    assert np.allclose(f[2], 100.0 * (0.5 - np.linalg.norm(d)) * d / np.linalg.norm(d))


def test_translating_a_2d_mesh_moves_its_corners_not_its_edges():
    sim = _line_sim([(-3.0, 0.4, 0)], [0.5])
    m = sim.meshes2d["line"]
    p0 = m.edge_p0.copy()
    m.move_by((0.0, 0.3, 0.0))
    assert np.array_equal(m.edge_p0, p0) and m.nodes[0, 1] == 0.3
    m.move_node(0, (0.0, 0.3, 0.0))                   # moving a node moves its edges' ends
    assert m.edge_p0[0, 1] == 0.3 and m.edge_normals[0, 0] != 0.0


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_mesh_bond_model_resumes_bit_for_bit_in_a_new_process(model, tmp_path):
    sim = mesh_bond_models.MODELS[model]()
    sim.run(300)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(500)
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(500)\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {FIELDS!r}}}, "
            f"walls=np.array([w.origin for w in s.walls.values()]), "
            f"meshes=np.concatenate([m.nodes.ravel() for m in list(s.meshes.values()) + "
            f"list(s.meshes2d.values())] + [np.zeros(0)]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in FIELDS:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f
    assert np.array_equal(got["walls"], np.array([w.origin for w in sim.walls.values()]))


def _run(model, steps, out, ranks=1):
    return run_model(HERE / "mesh_bond_models.py", model, steps, out, ranks)



@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_mesh_bond_model_on_two_ranks(model, tmp_path):
    one = _run(model, 800, tmp_path / "one.npz")
    two = _run(model, 800, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    for f in ("pos", "walls"):
        assert _rel(one, two, f) < 1e-9, f
    assert _rel(one, two, "vel") < 1e-6     # summation order: round-off grows (test_parallel)


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("model", ["trimesh_tag", "soft_wall", "linmesh_bonded"])
def test_two_rank_checkpoint_resumes_on_one_rank(model, tmp_path):
    """A checkpoint gathered from two ranks (bonds broken on either rank) resumes on one."""
    ckpt = tmp_path / "c.h5"
    cmd = [sys.executable, str(HERE / "mesh_bond_models.py"), model, "800",
           str(tmp_path / "two.npz"), "--checkpoint", "500", str(ckpt)]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run([mpiexec(), "-n", "2"] + cmd, capture_output=True, text=True,
                       timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    two = dict(np.load(tmp_path / "two.npz"))
    r = subprocess.run([sys.executable, str(HERE / "mesh_bond_models.py"), model, "800",
                        str(tmp_path / "one.npz"), "--resume", str(ckpt)],
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    one = dict(np.load(tmp_path / "one.npz"))
    for f in ("pos", "walls"):
        assert _rel(one, two, f) < 1e-9, f
    assert _rel(one, two, "vel") < 1e-6     # summation order: round-off grows (test_parallel)


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("case", ["k_bonded_trimesh_tag", "k_linmesh_bonded_gap",
                                  "k_soft_bonded_wall_servo"])
def test_esys_case_on_two_ranks(case, tmp_path):
    """The ESyS case run through the esys.lsm layer split over two ranks (mpiDimList [2,1,1];
    the particles lie on both sides of the cut) still agrees with what ESyS printed."""
    import gzip
    import shutil

    from test_esys_agreement import DATA, _rows
    src = DATA / case
    (tmp_path / "script.py").write_text((src / "script.py").read_text().replace(
        "mpiDimList=[1,1,1]", "mpiDimList=[2,1,1]"))
    for extra in src.glob("*.msh"):
        shutil.copy(extra, tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run([mpiexec(), "-n", "2", sys.executable, "-m", "dembatch.cli", "esys",
                        "script.py"], cwd=tmp_path, env=env, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    ref = _rows(gzip.open(src / "esys_stdout.txt.gz", "rt").read())
    ours = _rows(r.stdout)
    keys = sorted(ref)
    assert all(k in ours for k in keys)
    a = np.array([ref[k] for k in keys])
    b = np.array([ours[k] for k in keys])
    scale = np.concatenate([np.repeat(max(np.abs(a[:, c:c + 3]).max(), 1e-300), 3)
                            for c in range(0, a.shape[1], 3)])
    assert (np.abs(a - b) / scale).max() < 1e-9
