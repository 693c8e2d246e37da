"""Small models for the bonded wall and mesh laws (tests/test_mesh_bond_laws.py): a heap of
NRotSpheres whose bottom layer is bonded to a wall or a mesh that is servoed, pulled and pushed.
Run as a script it is tests/mpi_driver.py with these models added
(``mesh_bond_models.py MODEL STEPS OUT.npz ...``)."""
from __future__ import annotations

import numpy as np


def _heap(two_d=False):
    from engine import Domain, Simulation
    from engine.geometry import random_box_pack
    if two_d:
        pos, rad = random_box_pack((-3.5, 0, 0), (3.5, 2.5, 0), 0.15, 0.3, max_insert_fails=300,
                                   seed=3, two_d=True)
    else:
        pos, rad = random_box_pack((-2, 0, -2), (2, 2.5, 2), 0.25, 0.45, max_insert_fails=300,
                                   seed=5)
    dom = Domain((-6, -4, -6), (6, 8, 6), two_d=two_d) if two_d else \
        Domain((-6, -4, -6), (6, 8, 6))
    sim = Simulation(dom, 1.2, 0.1, 5e-4, "NRotSphere")
    tags = np.where(pos[:, 1] - rad < 0.15, 1, 0) + np.where(pos[:, 1] - rad < 0.15, 2 * (
        np.arange(len(rad)) % 2), 0)          # bottom layer: tags 1 and 3 (both odd)
    sim.add_particles(pos, rad, tags=tags)
    return sim


def _common(sim, ground=True, gravity=(0, -9.81, 0)):
    from engine import GravityPrms, LinDampingPrms, NRotElasticPrms, NRotElasticWallPrms
    from engine.savers import Saver, Schedule
    if ground:
        sim.add_wall("ground", (0, 0, 0), (0, 1, 0))
        sim.add_interaction(NRotElasticWallPrms("ground_repel", "ground", 2000.0))
    sim.add_wall("top", (0, 3.2, 0), (0, -1, 0))
    sim.add_interaction(NRotElasticWallPrms("top_repel", "top", 2000.0))
    sim.add_interaction(NRotElasticPrms("contacts", 3000.0, True))
    sim.add_interaction(GravityPrms("gravity", gravity))
    sim.add_interaction(LinDampingPrms("damping", 0.05, 50))
    sim.savers.append(Saver("ekin", {"kind": "particle_scalar", "field": "e_kin"},
                            Schedule(0, 10 ** 9, 10), None))
    return sim


def soft_wall():
    """The bottom layer bonded to a soft bonded wall (normal not of unit length) that a servo
    pulls into the ground and sideways while the top wall comes down."""
    from engine import NRotSoftBondedWallPrms, ServoWallLoader, WallLoader
    sim = _heap()
    sim.add_wall("floor", (0, 0, 0), (0, 2, 0))
    sim.add_interaction(NRotSoftBondedWallPrms("soft", "floor", 300.0, 120.0, 1, 1, True))
    _common(sim)
    sim.pre_step.append(ServoWallLoader(sim, "soft", (3.0, -10.0, 1.0), 0, 200))
    sim.pre_step.append(WallLoader(sim, "top", (0, -0.5, 0), 0, 100))
    return sim


def _floor_mesh(sim, name="floor", half=3.0, cells=3):
    """A square triangle mesh at y = 0 facing +y, ``cells`` x ``cells`` squares of two
    triangles."""
    from engine.mesh import TriMesh, add_mesh
    xs = np.linspace(-half, half, cells + 1)
    nodes = np.array([(x, 0.0, z) for z in xs for x in xs])
    k = cells + 1
    tris = []
    for j in range(cells):
        for i in range(cells):
            a, b, c, d = j * k + i, j * k + i + 1, (j + 1) * k + i, (j + 1) * k + i + 1
            tris += [(a, b, c), (d, c, b)]
    return add_mesh(sim, TriMesh(name, nodes, tris))


def _trimesh(build):
    from engine import WallLoader
    from engine.laws.bonded_trimesh import NRotBondedTriMeshPrms
    from engine.laws.trimesh_wall import NRotElasticTriMeshPrms
    sim = _heap()
    _floor_mesh(sim)
    sim.add_interaction(NRotBondedTriMeshPrms("mesh_bonds", "floor", 400.0, 0.05, build))
    sim.add_interaction(NRotElasticTriMeshPrms("mesh_contact", "floor", 2000.0))
    _common(sim, ground=False, gravity=(6.0, -9.81, 2.0))     # shears the bottom layer
    sim.pre_step.append(WallLoader(sim, "top", (0, -0.5, 0), 0, 100))
    return sim


def trimesh_tag():
    """The bottom layer's tag-3 particles bonded by tag to a triangle mesh floor, the heap sheared
    sideways by a slanted gravity and pressed by the top wall: bonds stretch and break."""
    from engine.laws.bonded_trimesh import MeshTagBuildPrms
    return _trimesh(MeshTagBuildPrms(3, -1))


def trimesh_gap():
    """As trimesh_tag, bonded by gap (MeshGapBuildPrms(0.1))."""
    from engine.laws.bonded_trimesh import MeshGapBuildPrms
    return _trimesh(MeshGapBuildPrms(0.1))


def _line_floor(sim, name="line"):
    """A 2D line mesh floor at y ~ 0 from x = -4 to 4, its normals up, slightly kinked."""
    from engine.mesh import Mesh2D, add_mesh2d
    nodes = [(-4.0, 0.0, 0.0), (-1.5, 0.0, 0.0), (1.0, -0.05, 0.0), (4.0, 0.0, 0.0)]
    return add_mesh2d(sim, Mesh2D(name, nodes, [(0, 1), (1, 2), (2, 3)], [0, 1, 2, 3],
                                  [0, 0, 0, 0], [10, 11, 12], [0, 0, 0]))


def _linmesh(bonded):
    from engine import WallLoader
    from engine.laws.bonded_linmesh import NRotBondedLinMeshPrms
    from engine.laws.bonded_trimesh import MeshGapBuildPrms
    from engine.laws.linmesh import NRotElasticLinMeshPrms
    sim = _heap(two_d=True)
    _line_floor(sim)
    sim.add_interaction(NRotElasticLinMeshPrms("line_contact", "line", 2000.0))
    if bonded:
        sim.add_interaction(NRotBondedLinMeshPrms("line_bonds", "line", 400.0, 0.05,
                                                  MeshGapBuildPrms(0.1)))
    _common(sim, ground=False, gravity=(5.0, -9.81, 0.0))
    sim.pre_step.append(WallLoader(sim, "top", (0, -0.5, 0), 0, 100))
    return sim


def linmesh_elastic():
    """2D discs on an elastic 2D line mesh floor, sheared by a slanted gravity, pressed by the
    top wall."""
    return _linmesh(False)


def linmesh_bonded():
    """As linmesh_elastic, the bottom layer also bonded to the line mesh by gap: bonds stretch
    and break."""
    return _linmesh(True)


MODELS = {"soft_wall": soft_wall, "trimesh_tag": trimesh_tag, "trimesh_gap": trimesh_gap,
          "linmesh_elastic": linmesh_elastic, "linmesh_bonded": linmesh_bonded}


if __name__ == "__main__":
    import mpi_driver
    mpi_driver.EXTRA.update(MODELS)
    mpi_driver.main()
