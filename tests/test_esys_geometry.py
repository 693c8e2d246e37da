"""esys.lsm.geometry / esys.lsm.util against ESyS-Particle 2.3.5 itself.

tests/data/esys_geometry/esys_stats.json was measured on Debian's esys-particle by
measure_esys.py beside it (the packers and GougeConfig on small cases, seedDefaultRng(1..3)):
sphere counts, porosity, mean coordination number, grains and connections. The same cases run
here through engine.compat.geometry (tests/esys_geometry_cases.py) and must agree within a few
percent on average over the seeds (the packings are random: ESyS's own seeds scatter by
2-5 %); CubicBoxPacker is deterministic and must agree exactly. ESyS is not needed.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import esys_geometry_cases as cases
import numpy as np
import pytest

import engine.compat.geometry as G
import engine.compat.util as U
from engine.compat import UnsupportedEsysCall
from engine.compat.vec import BoundingBox, BoundingSphere, Quaternion, Vec3

DATA = Path(__file__).parent / "data" / "esys_geometry"
NAMES = json.loads((DATA / "esys_names.json").read_text())
RANDOM_CASES = [k for k in cases.RECORD["cases"] if not k.startswith("cubic_box/")]
CUBIC_CASES = [k for k in cases.RECORD["cases"] if k.startswith("cubic_box/")]
# relative agreement of the seed-averaged statistics with ESyS's
TOL = {"n": 0.06, "porosity": 0.06, "coordination": 0.06, "grains": 0.06,
       "connections": 0.06}


@pytest.mark.parametrize("key", RANDOM_CASES)
def test_packing_statistics_match_esys(key):
    for stat, (esys, ours) in cases.compare(key).items():
        assert ours == pytest.approx(esys, rel=TOL[stat]), (key, stat, esys, ours)


@pytest.mark.parametrize("key", ["random_box/3d_rot_compress",
                                 "random_box/3d_rot_compress_fails1000"])
def test_rot_compress_packing_matches_esys_per_seed(key):
    """The ESyS tutorial's rot_compress.py block: the packers draw ESyS's random numbers in
    ESyS's order, so each seed gives ESyS's packing (up to the last few rounding-sensitive
    fits), not just the same statistics."""
    rec = cases.RECORD["cases"][key]["runs"]
    for seed, want in zip(cases.seeds(key), rec):
        got = cases.run(key, seed)
        assert got["n"] == pytest.approx(want["n"], rel=0.02), (seed, got["n"], want["n"])
        assert got["porosity"] == pytest.approx(want["porosity"], rel=0.02), seed


def test_default_generator_is_mt19937():
    from engine.geometry.fit_packer import rng_state, uniform
    st = rng_state(5489)                  # boost's / std's default seed
    for _ in range(9999):
        uniform(st)
    assert uniform(st) * 2.0 ** 32 == 4123659995.0    # the C++ standard's check value


@pytest.mark.parametrize("key", CUBIC_CASES)
def test_cubic_box_packer_is_esys_lattice(key):
    rec = cases.RECORD["cases"][key]["runs"][0]
    ours = cases.run(key, 1)
    assert ours["n"] == rec["n"]
    got, want = np.array(ours["centres"]), np.array(rec["centres"])
    c = cases.RECORD["cases"][key]["params"]
    if c["circ"][0]:        # ESyS keeps a centre at x = x0 + period, dembatch wraps it to x0
        lx = c["hi"][0] - c["lo"][0]
        want[:, 0] = c["lo"][0] + np.mod(want[:, 0] - c["lo"][0], lx)
    np.testing.assert_allclose(got, want, atol=1e-9)


def test_gouge_domain_and_tags_match_esys():
    key = "gouge/2d_periodic_10x12"
    rec = cases.RECORD["cases"][key]["runs"][0]
    ours = cases.run(key, 1)
    (lo, hi), (elo, ehi) = ours["domain"], rec["domain"]
    # the period (x) and the plane (z) are ESyS's exactly; y is the particles' extent
    assert (lo[0], hi[0], lo[2], hi[2]) == pytest.approx((elo[0], ehi[0], elo[2], ehi[2]))
    assert hi[1] == pytest.approx(ehi[1], abs=0.5) and lo[1] == pytest.approx(elo[1])
    assert set(ours["connection_tags"]) == set(rec["connection_tags"]) == {"0"}
    dimer = cases.run("gouge/2d_dimer_periodic_12x12", 1)
    assert set(dimer["connection_tags"]) == {"0", "7"}        # blocks 0, inside grains 7
    assert dimer["connection_tags"]["7"] == dimer["grains"]    # one bond per dimer


# ------------------------------------------------------------------------------ seeds
def _positions(packer):
    packer.generate()
    pos, rad, _i, _t = packer.getSimpleSphereCollection()._arrays()
    return np.column_stack([pos, rad])


def _rsp(**kw):
    return G.RandomSpherePacker(0.1, 0.3, 0.3, 200, BoundingSphere(Vec3(0, 0, 0), 1.2), **kw)


def test_seed_default_rng_makes_packings_reproducible():
    U.seedDefaultRng(7)
    a1, a2 = _positions(_rsp()), _positions(_rsp())
    U.seedDefaultRng(7)
    b1, b2 = _positions(_rsp()), _positions(_rsp())
    np.testing.assert_array_equal(a1, b1)
    np.testing.assert_array_equal(a2, b2)
    assert a1.shape != a2.shape or not np.array_equal(a1, a2)   # the stream moves on
    U.seedDefaultRng(8)
    assert not np.array_equal(_positions(_rsp())[:5], a1[:5])
    np.testing.assert_array_equal(_positions(_rsp(seed=3)), _positions(_rsp(seed=3)))


def test_grain_and_gouge_reproducible():
    def gouge():
        gg = G.SingleParticleGrainGen.SingleParticleGrainGen(0.2, 0.5)
        prms = G.GougeConfigPrms(BoundingBox(Vec3(0, 0, 0), Vec3(8, 10, 0)), 0.5,
                                 G.ParticleRndPackPrms(1.5, 0.2, 0.5),
                                 G.GrainRndPackPrms(3.0, gg, 1), 200, [True, False, False])
        g = G.GougeConfig(prms)
        g.generate()
        return g
    U.seedDefaultRng(3)
    g1 = gouge()
    U.seedDefaultRng(3)
    g2 = gouge()
    np.testing.assert_array_equal(g1.getParticleCollection()._arrays()[0],
                                  g2.getParticleCollection()._arrays()[0])
    assert [tuple(c) for c in g1.getConnectionList()] == [tuple(c) for c in g2.getConnectionList()]


# ------------------------------------------------------------------------------ the API
def test_every_esys_name_is_there():
    import engine.compat.geometry as geometry
    import engine.compat.util as util
    for mod, names in ((util, NAMES["esys.lsm.util"]), (geometry, NAMES["esys.lsm.geometry"])):
        missing = [n for n in names if n != "esys" and not hasattr(mod, n)]
        assert not missing, (mod.__name__, missing)


@pytest.mark.parametrize("call", [
    lambda: G.Packer(), lambda: G.BoxPacker(), lambda: G.GrainRndBoxPacker(),
    lambda: G.OptParse.LogOptionParser, lambda: U.PathSearcher(), lambda: G.process.Process,
    lambda: G.getLogger(), lambda: G.RandomBoxPacker(
        0.2, 0.5, 0.5, 10, BoundingBox(Vec3(0, 0, 0), Vec3(4, 4, 4)), [False, True, False]),
])
def test_unsupported_names_raise_one_line(call):
    with pytest.raises(UnsupportedEsysCall) as err:
        call()
    assert "\n" not in str(err.value) and "not supported by dembatch" in str(err.value)


def test_simple_sphere_and_collections():
    s = G.SimpleSphere(Vec3(1, 2, 3), 0.5)
    assert (s.getId(), s.getTag(), s.getMass()) == (0, 0, 0.125)     # ESyS's defaults
    s = G.SimpleSphere(centre=Vec3(1, 0, 0), radius=0.5, id=4, tag=2, mass=3.0)
    assert (s.getId(), s.getTag(), s.getMass(), tuple(s.getCentre())) == (4, 2, 3.0, (1, 0, 0))
    s.rotate(Vec3(0, 0, math.pi / 2), Vec3(0, 0, 0))                  # ESyS: (6e-17, -1, 0)
    assert tuple(s.getPos()) == pytest.approx((0, -1, 0))
    c = G.SimpleSphereCollection()
    assert str(c.getBBox()).startswith("1.79769e+308")                 # ESyS's empty box
    c.create(G.SimpleSphere(Vec3(1, 1, 1), 0.5, 9))
    assert (c.getNumSpheres(), len(c), str(c.getBBox())) == (1, 1, "0.5 0.5 0.5 1.5 1.5 1.5")
    for ss in c:
        ss.translate(Vec3(1, 0, 0))                                    # references, as ESyS
    assert tuple(next(iter(c)).getPos()) == (2, 1, 1)
    blk = G.SimpleBlock([2, 1, 1], 0.5)
    blk.rotate(Vec3(0, 0, math.pi / 2), Vec3(0, 0, 0))
    np.testing.assert_allclose([tuple(p.getPos()) for p in blk], [(0.5, -0.5, 0), (0.5, -1.5, 0)],
                               atol=1e-12)
    pc = G.ParticleCollection()
    pc.createParticle(G.SimpleSphere(Vec3(1, 1, 1), 0.5))
    assert (pc.getNumParticles(), str(pc.getParticleBBox())) == (1, "0.5 0.5 0.5 1.5 1.5 1.5")
    g = G.Grain()
    assert g.getId() == -1 and G.Grain(5).getId() == 5
    assert g.createParticle(G.SimpleSphere(Vec3(), 1.0)).getId() == 0 and len(g) == 1
    gc = G.GrainCollection()
    gc.createGrain().createParticle(G.SimpleSphere(Vec3(), 1.0))
    assert (gc.getNumGrains(), gc.getNumParticles(), len(list(gc.getGrainIterator()))) == (1, 1, 1)


def test_block_orientations_as_esys():
    # ESyS 2.3.5: CubicBlock([2, 2, 2], 0.5, Orientation.XYZ) / Orientation.YZX
    xyz = [(0, 0, 0), (1, 0, 0), (0.5, 0.866025, 0), (1.5, 0.866025, 0),
           (0, 0.57735, 0.816497), (1, 0.57735, 0.816497), (0.5, 1.44338, 0.816497),
           (1.5, 1.44338, 0.816497)]
    yzx = [(0, 0, 0), (0, 1, 0), (0, 0.5, 0.866025), (0, 1.5, 0.866025),
           (0.816497, 0, 0.57735), (0.816497, 1, 0.57735), (0.816497, 0.5, 1.44338),
           (0.816497, 1.5, 1.44338)]
    for o, want in ((G.Orientation.XYZ, xyz), (G.Orientation.YZX, yzx)):
        got = [tuple(p.getPos()) for p in G.CubicBlock([2, 2, 2], 0.5, o)]
        np.testing.assert_allclose(got, want, atol=1e-5)    # ESyS printed 6 digits
    assert int(G.Orientation.DEFAULT) == 0 and G.Orientation.values[6] is G.Orientation.ZYX
    assert len(G.HexagBlock()) == 0


def test_connection_finders_as_esys():
    ps = [G.SimpleSphere(Vec3(0, 0, 0), 0.5, 0), G.SimpleSphere(Vec3(1, 0, 0), 0.5, 1),
          G.SimpleSphere(Vec3(2.005, 0, 0), 0.5, 2)]
    cf = G.ConnectionFinder(0.01, 3, ps)                 # ESyS: [(0, 1, 3), (1, 2, 3)]
    assert [(c.getId1(), c.getId2(), c.getTag()) for c in cf] == [(0, 1, 3), (1, 2, 3)]
    assert (cf.getNumConnections(), cf.getNumParticles(), len(cf)) == (2, 3, 2)
    dc = G.DistConnections(maxDist=0.01, connTag=3, iterable=ps[:2])
    assert [tuple(c) for c in dc] == [(0, 1, 3)]
    dc.addParticles(ps[2:], connTag=5)
    assert [tuple(c) for c in dc] == [(0, 1, 3), (1, 2, 5)]
    nb = G.SimpleSphereNeighbours(0.1, BoundingBox(Vec3(-5, -5, -5), Vec3(5, 5, 5)), [False] * 3)
    pairs = nb.getNeighbours([G.SimpleSphere(Vec3(0, 0, 0), 0.5, 0),
                              G.SimpleSphere(Vec3(1.1, 0, 0), 0.5, 1),
                              G.SimpleSphere(Vec3(2.2000001, 0, 0), 0.5, 2),
                              G.SimpleSphere(Vec3(0, 0.95, 0), 0.5, 7)])
    assert [tuple(p) for p in pairs] == [(0, 1), (0, 7)]          # as ESyS found
    assert (nb.getNumIdPairs(), nb.getNumSpheres()) == (2, 4)
    t = G.TaggedIdConnection(1, 2, 3)
    assert (t.getId1(), t.getId2(), t.getTag(), tuple(t)) == (1, 2, 3, (1, 2, 3))


def test_value_types_as_esys():
    v = Vec3(1, 2, 3)
    v[0] = 5
    assert str(v) == "5 2 3" and str(Vec3(1, 2, 3) + 1) == "2 3 4"
    assert str(Vec3(1, 0, 0).rotate(Vec3(0, 0, math.pi / 2), Vec3(0, 0, 0))) == "6.12323e-17 -1 0"
    b = BoundingBox(Vec3(0, 0, 0), Vec3(1, 2, 3))
    assert (str(b.getCenter()), str(b.getSize())) == ("0.5 1 1.5", "1 2 3")
    assert b.intersectsWith(Vec3(0.5, 0.5, 0.5)) and not b.intersectsWith(Vec3(2, 0, 0))
    bs = BoundingSphere(centrePt=Vec3(1, 2, 3), radius=2.0)
    assert (str(bs), bs.getRadius(), str(BoundingSphere().getCentre())) == ("1 2 3 2", 2.0, "0 0 0")
    q = Quaternion()
    assert q.toList() == [1, 0, 0, 0] and len(q) == 4 and str(q) == "1 0 0 0"
    q = Quaternion(2, 0, 0, 2)
    q.normalise()
    assert q.toTuple() == pytest.approx((0.7071067811865475, 0, 0, 0.7071067811865475))
    assert str(q.asAngleAxis()) == "0 0 1.5708"
    assert str(G.SolidBox(Vec3(0, 0, 0), Vec3(1, 1, 1))) == "0 0 0 1 1 1"
    inside = G.SimpleSphere(Vec3(0.5, 0.5, 0.5), 0.1)
    assert G.SolidBox(Vec3(0, 0, 0), Vec3(1, 1, 1)).intersects(inside)
    assert not G.HollowBox(Vec3(0, 0, 0), Vec3(1, 1, 1)).intersects(inside)


def test_grain_generators():
    assert (G.RndGrainGen(1, 2, 0.1, 0.2).getMaxParticleRadius()) == 0.2
    with pytest.raises(TypeError):
        G.RndGrainGen(1, 2, 0.1, 0.2).getGrain(G.SimpleSphere(Vec3(), 1.0))
    gen = G.SphericalGrainGen.ScaledMinMaxGrainGen(0.8, 1.0, maxInsertFails=100)
    g = gen.getGrain(G.SimpleSphere(Vec3(0, 0, 0), 1.0))
    pos, rad, _i, _t = g._arrays()
    assert len(g) > 10 and np.all(np.linalg.norm(pos, axis=1) + rad <= 1.0 + 0.011)
    assert isinstance(G.SingleParticleGrainGen(0.1, 0.2), G.RndGrainGen)   # module called


# ------------------------------------------------------------------------------ a script
SCRIPT = """
from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox, seedDefaultRng
from esys.lsm.geometry import *

seedDefaultRng(42)
grains = SingleParticleGrainGen.SingleParticleGrainGen(minGRadius=0.2, maxGRadius=0.5)
prms = GougeConfigPrms(bBox=BoundingBox(Vec3(0, 0, 0), Vec3(10, 12, 0)), padRadius=0.5,
                       rndBlockPrms=ParticleRndPackPrms(size=2.0, minRadius=0.2, maxRadius=0.5),
                       rndGougePrms=GrainRndPackPrms(size=4.0, grainGenerator=grains, connTag=1),
                       maxInsertFails=300, circDimList=[True, False, False])
gouge = GougeConfig(prms)
gouge.generate()
gouge.tagRndBlockParticles(1)
gouge.tagDrivingPlateParticles(lowDrivingTag=2, highDrivingTag=3, distanceFromBBoxEdge=0.6)

sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=1.2, verletDist=0.05)
sim.setNumTimeSteps(20)
sim.setTimeStepSize(1e-4)
sim.force2dComputations(True)
sim.setSpatialDomain(gouge.getDomainBBox(), circDimList=gouge.getCircDimList())
sim.createParticles(gouge.getParticleCollection())
sim.createConnections(gouge.getConnectionList())
sim.createInteractionGroup(NRotBondPrms(name="bonds", normalK=1000.0, breakDistance=0.5,
                                        tag=0, scaling=True))
sim.createInteractionGroup(NRotElasticPrms(name="elastic", normalK=1000.0, scaling=True))
sim.createExclusion("bonds", "elastic")

box = GrainRandomBoxPacker(SingleParticleGrainGen.SingleParticleGrainGen(0.2, 0.4), 0.4, 100,
                           BoundingBox(Vec3(0, 20, 0), Vec3(4, 22, 0)))
box.generate()
print("grains", box.getNumGrains(), box.getNumSpheres() == box.getNumGrains())
sim.run()
print("particles", sim.getNumParticles(), gouge.getNumParticles(), gouge.getNumGrains(),
      len(gouge.getConnectionList()))
"""


def test_gouge_script_runs_through_dembatch_esys(tmp_path):
    (tmp_path / "gouge.py").write_text(SCRIPT)
    env = dict(os.environ)
    r = subprocess.run([sys.executable, "-m", "dembatch.cli", "esys", "gouge.py"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    g = lines[0].split()
    assert g[0] == "grains" and int(g[1]) > 10 and g[2] == "True"
    p = lines[-1].split()
    assert p[0] == "particles" and p[1] == p[2] and int(p[3]) > 50 and int(p[4]) > 100


# ------------------------------------------------------------------------------ validity
def _worst_overlap(pos, rad, lx=None):
    d = pos[:, None, :] - pos[None, :, :]
    if lx:
        d[..., 0] -= lx * np.round(d[..., 0] / lx)
    dist = np.sqrt((d ** 2).sum(-1)) + np.eye(len(rad)) * 1e9
    return float((rad[:, None] + rad[None, :] - dist).max())


@pytest.mark.parametrize("periodic", [False, True])
def test_packers_respect_tolerance_and_container(periodic):
    tol = 1e-3
    lo, hi = (0.0, 0.0, 0.0), (5.0, 4.0, 3.0)
    p = G.RandomBoxPacker(0.2, 0.5, 0.5, 300, BoundingBox(Vec3(*lo), Vec3(*hi)),
                          [periodic, False, False], tol, seed=2)
    p.generate()
    pos, rad, ids, _t = p.getSimpleSphereCollection()._arrays()
    assert list(ids) == list(range(len(ids)))              # ESyS: ids in insertion order
    assert _worst_overlap(pos, rad, 5.0 if periodic else None) <= tol + 1e-9
    axes = [1, 2] + ([] if periodic else [0])
    for a in axes:
        assert np.all(pos[:, a] - rad >= lo[a] - tol - 1e-12)
        assert np.all(pos[:, a] + rad <= hi[a] + tol + 1e-12)
    if periodic:
        assert np.all((pos[:, 0] >= 0.0) & (pos[:, 0] < 5.0))
    s = G.RandomSpherePacker(0.1, 0.3, 0.3, 300, BoundingSphere(Vec3(1, 2, 3), 1.5), tol,
                             seed=4)
    s.generate()
    pos, rad, _i, _t = s.getSimpleSphereCollection()._arrays()
    assert _worst_overlap(pos, rad) <= tol + 1e-9
    assert np.all(np.linalg.norm(pos - (1, 2, 3), axis=1) + rad <= 1.5 + tol + 1e-12)
    assert np.all(rad >= 0.1) and np.all(rad <= 0.3)


def test_gouge_write_is_esys_geo(tmp_path):
    from engine.geometry import read_geo
    gg = G.SingleParticleGrainGen.SingleParticleGrainGen(0.2, 0.5)
    prms = G.GougeConfigPrms(BoundingBox(Vec3(0, 0, 0), Vec3(10, 12, 0)), 0.5,
                             G.ParticleRndPackPrms(2.0, 0.2, 0.5), G.GrainRndPackPrms(4.0, gg, 1),
                             200, [True, False, False])
    g = G.GougeConfig(prms)
    g.generate()
    g.write(str(tmp_path / "g.geo"))
    text = (tmp_path / "g.geo").read_text()
    # ESyS 2.3.5 wrote these first lines for the same prms (then its own random particles)
    assert text.splitlines()[:8] == [
        "LSMGeometry 1.2", "BoundingBox 0 0 -0.501 10.001 12.2593 0.502",
        "PeriodicBoundaries 1 0 0", "Dimension 2D", "BeginParticles", "Simple",
        str(g.getNumParticles()), "0.5 0.5 0 0.5 0 0"]
    assert text.endswith("EndConnect")
    geo = read_geo(tmp_path / "g.geo")
    assert geo["pos"].shape[0] == g.getNumParticles()
    assert geo["bond_id1"].shape[0] == len(g.getConnectionList())
    g.tagGougeParticles(3)
    g.tagRndBlockParticles(4)
    tags = [p.getTag() for p in g.getParticleCollection()]
    assert tags.count(3) == g.getNumGrains() and tags.count(4) > 0 and 0 in tags
    g.writeVtkXml(str(tmp_path / "g.vtu"))
    assert (tmp_path / "g.vtu").read_text().startswith("<?xml")


def test_simple_sphere_overloads_and_copies():
    """ESyS's three SimpleSphere constructors; getters hand out copies (Vec3 is mutable);
    geometry's Python submodules import as in ESyS."""
    from engine.compat.script import install_esys_modules, restore_modules
    saved = install_esys_modules()
    try:
        ns: dict = {}
        exec("from esys.lsm.geometry import SimpleSphere\n"
             "from esys.lsm.geometry.SingleParticleGrainGen import SingleParticleGrainGen\n"
             "import esys.lsm.geometry.SphericalGrainGen as SGG\n"
             "from esys.lsm.util import Vec3\n"
             "a = SimpleSphere(3, Vec3(1, 2, 3), 0.5, 2.0)\n"
             "b = SimpleSphere(id=4, posn=Vec3(0, 0, 1), radius=1.0, mass=1.0)\n"
             "c = SimpleSphere(Vec3(5, 5, 5), 0.25, id=7, tag=2)\n"
             "d = SimpleSphere(a)\n"
             "v = a.getPosn(); v[0] = 9.0\n", ns)
    finally:
        restore_modules(saved)
    a, b, c, d = ns["a"], ns["b"], ns["c"], ns["d"]
    assert (a.getId(), list(a.getPosn()), a.getRadius(), a.getMass()) == (3, [1, 2, 3], 0.5, 2.0)
    assert (b.getId(), list(b.getPosn()), b.getMass()) == (4, [0, 0, 1], 1.0)
    assert (c.getId(), c.getTag(), c.getRadius(), c.getMass()) == (7, 2, 0.25, 0.25 ** 3)
    assert (d.getId(), list(d.getPosn()), d.getMass()) == (3, [1, 2, 3], 2.0)
    assert ns["SingleParticleGrainGen"].__name__ == "SingleParticleGrainGen"
    assert hasattr(ns["SGG"], "ScaledMinMaxGrainGen")
