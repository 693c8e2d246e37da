"""Triangle meshes: the .msh reader and the NRotElasticTriMesh law (ESyS semantics, see
engine/laws/trimesh_wall.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine import Domain, NRotElasticWallPrms, Simulation
from engine.laws.trimesh_wall import NRotElasticTriMeshPrms
from engine.mesh import TriMesh, add_mesh, read_msh

# Mesh contacts: k_eff = r k in 3D, measured on ESyS-Particle 2.3.5 (the source reads pi r k;
# the Debian binary has no pi: tests/data/esys/j_drop_mesh_* replay ESyS's trajectories)
PI = 1.0
WALL_PI = 3.141592654
K = 1e4
R = 0.5

# the tutorial's floorMesh.msh (Appendix A.1.13), verbatim
FLOOR_MSH = """Triangle
3D-Nodes 6
0 0 0 -5.0 0.0 0.0
1 1 0 -5.0 0.0 5.0
2 2 0 0.0 0.0 -5.0
3 3 0 0.0 0.0 0.0
4 4 0 5.0 0.0 -5.0
5 5 0 5.0 0.0 5.0
Tri3 4
0 0 0 3 1
1 0 1 3 5
2 0 5 3 4
3 0 3 2 4
"""


@pytest.fixture
def floor_path(tmp_path):
    path = tmp_path / "floor_mesh.msh"
    path.write_text(FLOOR_MSH)
    return path


def make_sim(floor_path, pos, vel=None, two_d=False, k=K):
    if two_d:
        dom = Domain((-20, -20, 0), (20, 20, 0), two_d=True)
    else:
        dom = Domain((-20, -20, -20), (20, 20, 20))
    sim = Simulation(dom, 2.5, 0.1, 1e-4)
    pos = np.atleast_2d(pos)
    sim.add_particles(pos=pos, rad=[R] * len(pos), mass=[1.0] * len(pos), vel=vel)
    add_mesh(sim, read_msh(floor_path))
    group = sim.add_interaction(NRotElasticTriMeshPrms("floor", "floor_mesh", k))
    return sim, group


def k_eff(r=R):
    return PI * r * K


# ------------------------------------------------------------------ reader
def test_read_floor_mesh(floor_path):
    m = read_msh(floor_path)
    assert m.name == "floor_mesh"
    assert read_msh(floor_path, name="floor_mesh_wall").name == "floor_mesh_wall"
    assert m.nodes.shape == (6, 3) and m.nodes.dtype == np.float64
    np.testing.assert_array_equal(m.nodes[1], [-5.0, 0.0, 5.0])
    np.testing.assert_array_equal(m.node_ids, np.arange(6))
    np.testing.assert_array_equal(m.node_tags, np.zeros(6))
    assert m.triangles.dtype == np.int64
    np.testing.assert_array_equal(m.triangles, [[0, 3, 1], [1, 3, 5], [5, 3, 4], [3, 2, 4]])
    np.testing.assert_array_equal(m.tri_ids, [0, 1, 2, 3])
    np.testing.assert_array_equal(m.tri_tags, [0, 0, 0, 0])
    # normal = unit((v2 - v0) x (v1 - v0)): the tutorial's floor faces up
    np.testing.assert_allclose(m.normals, [[0, 1, 0]] * 4, atol=0)
    # 9 distinct edges, in ascending node-id order; interior edges have two triangles
    assert m.edges.shape == (9, 2)
    assert m.edges.tolist()[:3] == [[0, 1], [0, 3], [1, 3]]
    assert m.edge_triangles.tolist()[2] == [0, 1]
    assert int((m.edge_triangles[:, 1] >= 0).sum()) == 3
    # node 3 is used by all four triangles
    assert m.corner_start[4] - m.corner_start[3] == 4


def test_node_ids_are_mapped_to_indices(tmp_path):
    path = tmp_path / "ids.msh"
    path.write_text("Triangle\n3D-Nodes 3\n10 0 7 0 0 0\n20 0 7 1 0 0\n30 0 7 0 0 1\n"
                    "Tri3 1\n5 3 10 30 20\n")
    m = read_msh(path)
    np.testing.assert_array_equal(m.triangles, [[0, 2, 1]])
    np.testing.assert_array_equal(m.node_tags, [7, 7, 7])
    assert m.tri_ids.tolist() == [5] and m.tri_tags.tolist() == [3]
    np.testing.assert_allclose(m.normals[0], [0, -1, 0])


BAD_FILES = {
    "truncated nodes": ("Triangle\n3D-Nodes 6\n0 0 0 -5 0 0\n1 1 0 -5 0 5\n", 5,
                        "unexpected end of file"),
    "truncated triangles": (FLOOR_MSH.rsplit("\n", 3)[0] + "\n", 12, "unexpected end of file"),
    "no triangle section": ("\n".join(FLOOR_MSH.splitlines()[:8]) + "\n", 9,
                            "unexpected end of file"),
    "unknown header": ("Quadrilateral\n" + FLOOR_MSH.split("\n", 1)[1], 1, "unknown header"),
    "empty file": ("", 1, "unexpected end of file"),
    "node id out of range": (FLOOR_MSH.replace("3 0 3 2 4", "3 0 3 2 9"), 13, "node id 9"),
    "non-numeric coordinate": (FLOOR_MSH.replace("5.0 0.0 -5.0", "5.0 abc -5.0"), 7, "'abc'"),
    "non-numeric triangle field": (FLOOR_MSH.replace("1 0 1 3 5", "1 0 1 x 5"), 11, "'x'"),
    "non-numeric count": (FLOOR_MSH.replace("Tri3 4", "Tri3 four"), 9, "'four'"),
    "float node id": (FLOOR_MSH.replace("2 2 0 0.0", "2.5 2 0 0.0"), 5, "'2.5'"),
    "nan coordinate": (FLOOR_MSH.replace("-5.0 0.0 5.0", "-5.0 nan 5.0"), 4, "'nan'"),
    "missing field": (FLOOR_MSH.replace("4 4 0 5.0 0.0 -5.0", "4 4 0 5.0 0.0"), 7, "6 fields"),
    "too few nodes": (FLOOR_MSH.replace("3D-Nodes 6", "3D-Nodes 7"), 9, "after 6 of the 7"),
    "extra content": (FLOOR_MSH + "4 0 3 2 4\n", 14, "unexpected content"),
    "duplicate node id": (FLOOR_MSH.replace("5 5 0 5.0", "4 5 0 5.0"), 8, "duplicate node id"),
    "degenerate triangle": (FLOOR_MSH.replace("3 0 3 2 4", "3 0 3 2 2"), 13, "degenerate"),
    "negative count": (FLOOR_MSH.replace("3D-Nodes 6", "3D-Nodes -1"), 2, ">= 0"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_file_is_value_error_with_file_and_line(tmp_path, case):
    text, line, what = BAD_FILES[case]
    path = tmp_path / "bad.msh"
    path.write_text(text)
    with pytest.raises(ValueError) as exc:
        read_msh(path)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}: line {line}: "), msg
    assert what in msg, msg


def test_missing_file_and_binary_file(tmp_path):
    missing = tmp_path / "nope.msh"
    with pytest.raises(ValueError, match="cannot open mesh file") as exc:
        read_msh(missing)
    assert str(missing) in str(exc.value)
    binary = tmp_path / "bin.msh"
    binary.write_bytes(b"Triangle\n\xff\xfe\n")
    with pytest.raises(ValueError, match=r"bin\.msh: line 2: not a text file"):
        read_msh(binary)


def test_trimesh_validation_and_move(floor_path):
    with pytest.raises(ValueError, match="outside"):
        TriMesh("m", [[0, 0, 0], [1, 0, 0], [0, 0, 1]], [[0, 1, 3]])
    with pytest.raises(ValueError, match="degenerate"):
        TriMesh("m", [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])
    m = read_msh(floor_path)
    m.move_by([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(m.nodes[0], [-4.0, 2.0, 3.0])
    np.testing.assert_allclose(m.normals[:, 1], 1.0)
    assert m.has_moved_by(3.7) and not m.has_moved_by(3.8)
    m.reset_displacement()
    assert not m.has_moved_by(1e-9)
    with pytest.raises(ValueError):
        m.move_by([1.0, float("nan"), 0.0])


def test_add_mesh_and_prms_validation(floor_path):
    sim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 2.5, 0.1, 1e-4)
    add_mesh(sim, read_msh(floor_path))
    with pytest.raises(ValueError, match="already exists"):
        add_mesh(sim, read_msh(floor_path))
    for bad in (0.0, -1.0, float("nan"), "1e4", True):
        with pytest.raises(ValueError, match="normalK"):
            NRotElasticTriMeshPrms("floor", "floor_mesh", bad)
    with pytest.raises(ValueError, match="name"):
        NRotElasticTriMeshPrms("", "floor_mesh", 1e4)
    with pytest.raises(ValueError, match="meshName"):
        NRotElasticTriMeshPrms("floor", "", 1e4)
    with pytest.raises(ValueError, match="no mesh named 'other'"):
        sim.add_interaction(NRotElasticTriMeshPrms("floor", "other", 1e4))
    g = sim.add_interaction(NRotElasticTriMeshPrms("floor", "floor_mesh", 1e4))
    assert g.category == "pair" and g.name == "floor" and g in sim.pair_groups


# ------------------------------------------------------------------ forces
def test_face_contact_matches_planar_wall(floor_path):
    """Inside one triangle the mesh is an elastic wall: r k (r - d) for the mesh equals the
    planar wall's pi r k' (r - d) with k' = k / pi."""
    start = [-2.0, 0.45, 1.5]
    sim, _ = make_sim(floor_path, start, vel=[[0.3, -0.5, 0.2]])
    wsim = Simulation(Domain((-20, -20, -20), (20, 20, 20)), 2.5, 0.1, 1e-4)
    wsim.add_particles(pos=[start], rad=[R], mass=[1.0], vel=[[0.3, -0.5, 0.2]])
    wsim.add_wall("floor", (0, 0, 0), (0, 1, 0))
    wsim.add_interaction(NRotElasticWallPrms("floor_wall", "floor", K / WALL_PI))
    sim.run(1)
    wsim.run(1)
    np.testing.assert_allclose(sim.particles.force[0], [0, k_eff() * 0.05, 0], rtol=1e-12)
    np.testing.assert_allclose(sim.particles.force, wsim.particles.force, rtol=1e-12, atol=0)
    sim.run(200)
    wsim.run(200)
    np.testing.assert_allclose(sim.particles.pos, wsim.particles.pos, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(sim.meshes["floor_mesh"].force, wsim.wall("floor").force,
                               rtol=1e-12, atol=1e-12)


def test_shared_edge_gives_two_face_forces(floor_path):
    """ESyS makes one interaction per triangle: above the edge shared by triangles 0 and 1 the
    particle projects into both and gets both face forces."""
    sim, g = make_sim(floor_path, [-2.5, 0.45, 2.5])
    sim.run(1)
    np.testing.assert_allclose(sim.particles.force[0], [0, 2 * k_eff() * 0.05, 0], rtol=1e-12)
    tf = sim.meshes["floor_mesh"].triangle_force
    np.testing.assert_allclose(tf[:2, 1], -k_eff() * 0.05, rtol=1e-12)
    np.testing.assert_array_equal(tf[2:], 0.0)


def test_edge_contact_direction_and_magnitude(floor_path):
    # beyond the mesh border x = -5 (edge of nodes 0-1, triangle 0 only)
    x = np.array([-5.3, 0.2, 2.0])
    sim, g = make_sim(floor_path, x)
    sim.run(1)
    off = x - np.array([-5.0, 0.0, 2.0])
    dist = float(np.sqrt(off @ off))
    expected = k_eff() * (R - dist) * off / dist
    np.testing.assert_allclose(sim.particles.force[0], expected, rtol=1e-12)
    assert sim.particles.force[0, 0] < 0 < sim.particles.force[0, 1]
    np.testing.assert_allclose(sim.meshes["floor_mesh"].triangle_force[0], -expected, rtol=1e-12)


def test_vertex_contact_direction_and_magnitude(floor_path):
    # outside the mesh, past corner node 0 at (-5, 0, 0)
    x = np.array([-5.2, 0.1, -0.2])
    sim, g = make_sim(floor_path, x)
    sim.run(1)
    off = x - np.array([-5.0, 0.0, 0.0])
    sep = float(np.sqrt(off @ off))
    np.testing.assert_allclose(sep, 0.3)
    np.testing.assert_allclose(sim.particles.force[0], k_eff() * (R - sep) * off / sep,
                               rtol=1e-12)


def test_edge_and_corner_forces_add_up_as_in_esys(floor_path):
    """ESyS's 3D TriMesh does not register edges with corners, so an edge contact does not
    suppress the corner contact (only the adjacent triangles do)."""
    x = np.array([-5.1, 0.05, 0.1])
    sim, g = make_sim(floor_path, x)
    sim.run(1)
    e_off = x - np.array([-5.0, 0.0, 0.1])
    c_off = x - np.array([-5.0, 0.0, 0.0])
    e, c = float(np.sqrt(e_off @ e_off)), float(np.sqrt(c_off @ c_off))
    expected = k_eff() * ((R - e) * e_off / e + (R - c) * c_off / c)
    np.testing.assert_allclose(sim.particles.force[0], expected, rtol=1e-12)


def test_no_edge_or_corner_force_over_a_face(floor_path):
    # over triangle 0 near its corner node 0: face force only
    sim, g = make_sim(floor_path, [-4.9, 0.3, 0.1])
    sim.run(1)
    assert g.n_interactions[1] >= 2 and g.n_interactions[2] >= 1  # candidates exist
    np.testing.assert_allclose(sim.particles.force[0], [0, k_eff() * 0.2, 0], rtol=1e-12)


def test_particle_bounces_off_mesh(floor_path):
    sim, g = make_sim(floor_path, [-2.0, 0.6, 1.5], vel=[[0.0, -1.0, 0.0]])
    min_y = 1.0
    for _ in range(20):
        sim.run(100)
        min_y = min(min_y, sim.particles.pos[0, 1])
    v = sim.particles.vel[0]
    assert v[1] > 0.99 and abs(v[0]) < 1e-12 and abs(v[2]) < 1e-12
    assert 0.4 < min_y < 0.5
    assert sim.particles.pos[0, 1] > R


def test_mesh_pushes_along_its_normal_from_below_too(floor_path):
    """Debian's ESyS 2.3.5 does not turn a face's normal towards the particle (its source
    does): a particle just below the floor, within the neighbour reach, is pushed up through
    it by k (r - d), d its signed distance (measured: y = -0.58, r = 0.5 gets v = +1.08 after
    one step of k_eff = 1000, dt = 0.001); one beyond the reach feels nothing."""
    sim, g = make_sim(floor_path, [[-2.0, -0.58, 1.5], [2.0, -0.7, -1.5]])
    sim.run(1)
    np.testing.assert_allclose(sim.particles.force[0], [0, k_eff() * (R + 0.58), 0],
                               rtol=1e-12)
    np.testing.assert_array_equal(sim.particles.force[1], 0.0)


def test_mesh_force_is_sum_of_particle_forces(floor_path):
    pos = [[-2.0, 0.45, 1.5], [-2.5, 0.4, 2.5], [-5.3, 0.2, 2.0], [-5.2, 0.1, -0.2],
           [-5.1, 0.05, 0.1], [3.0, 0.3, -4.0], [1.0, 2.0, 1.0]]
    sim, g = make_sim(floor_path, pos, vel=[[0.1, -0.2, 0.05]] * len(pos))
    m = sim.meshes["floor_mesh"]
    for _ in range(5):
        sim.run(7)
        np.testing.assert_allclose(m.force, sim.particles.force.sum(axis=0), rtol=1e-12)
        np.testing.assert_allclose(m.triangle_force.sum(axis=0), -m.force, rtol=1e-12)
    assert m.force[1] > 0


def test_two_d_stiffness_is_normal_k(floor_path):
    sim, g = make_sim(floor_path, [-2.0, 0.45, 0.0], two_d=True)
    sim.run(1)
    np.testing.assert_allclose(sim.particles.force[0], [0, K * 0.05, 0], rtol=1e-12)


def test_moving_mesh_refreshes_interactions(floor_path):
    sim, g = make_sim(floor_path, [-2.0, 0.8, 1.5])
    sim.run(1)
    assert g.n_interactions == (0, 0, 0)
    sim.meshes["floor_mesh"].move_by([0.0, 0.4, 0.0])
    sim.run(1)
    assert g.n_interactions[0] >= 1
    np.testing.assert_allclose(sim.particles.force[0, 1], k_eff() * 0.1, rtol=1e-9)


def test_two_groups_on_one_mesh_sum_into_mesh_force(floor_path):
    sim, g = make_sim(floor_path, [-2.0, 0.45, 1.5])
    sim.add_interaction(NRotElasticTriMeshPrms("another", "floor_mesh", K))
    m = sim.meshes["floor_mesh"]
    for _ in range(3):
        y = sim.particles.pos[0, 1]
        sim.run(1)
        np.testing.assert_allclose(m.force, [0, 2 * k_eff() * (R - y), 0], rtol=1e-12)
        assert math.isclose(sim.particles.force[0, 1], m.force[1], rel_tol=1e-14)
