"""Measure ESyS-Particle 2.3.5's packers and GougeConfig for tests/test_esys_geometry.py.

Run with Debian's python3 and esys-particle (the geometry classes need no MPI):

    /usr/bin/python3 tests/data/esys_geometry/measure_esys.py > tests/data/esys_geometry/esys_stats.json

Each case is run with seedDefaultRng(1), (2), (3) (or the seeds its params list); per seed
it records the number of spheres, the porosity (solid volume over the container: box,
bounding sphere, or for GougeConfig the domain box) and the mean coordination number (pairs
whose surface gap is <= 1e-6, periodic x by minimum image), plus grains and connections where
there are some. CubicBoxPacker is
deterministic: its centres are recorded too. Pure Python (Debian's python3 has no numpy).
"""
import json
import math
import sys

from esys.lsm.geometry import (BoundingSphere, CubicBoxPacker, GougeConfig, GougeConfigPrms,
                               Grain, GrainRandomBoxPacker, GrainRndPackPrms,
                               ParticleRndPackPrms, RandomBoxPacker, RandomSpherePacker,
                               RndGrainGen, SimpleSphere)
from esys.lsm.geometry.SingleParticleGrainGen import SingleParticleGrainGen
from esys.lsm.util import BoundingBox, Vec3, seedDefaultRng

GAP = 1e-6
SEEDS = (1, 2, 3)
SEEDS_MORE = (1, 2, 3, 4, 5, 6, 7, 8)     # cases whose params list these seeds


class DimerGrainGen(RndGrainGen):
    """Two touching particles of half the grain radius along x (the same class is in the
    test: it exercises Python-defined grain generators)."""

    def __init__(self, minGRadius, maxGRadius):
        RndGrainGen.__init__(self, minGRadius, maxGRadius, 0.5 * minGRadius, 0.5 * maxGRadius)

    def getGrain(self, p):
        g = Grain()
        c, h = p.getPosn(), 0.5 * p.getRadius()
        g.createParticle(SimpleSphere(c - Vec3(h, 0, 0), h))
        g.createParticle(SimpleSphere(c + Vec3(h, 0, 0), h))
        return g


def spheres(coll):
    return [(s.getPos()[0], s.getPos()[1], s.getPos()[2], s.getRad()) for s in coll]


def coordination(P, lx=None):
    if not P:
        return 0.0
    rmax = max(p[3] for p in P)
    cs = 2 * rmax + GAP
    nx = max(1, int(math.floor(lx / cs))) if lx else None
    cells = {}
    for i, p in enumerate(P):
        cx = int(math.floor(p[0] / cs))
        if lx:
            cx %= nx
        cells.setdefault((cx, int(math.floor(p[1] / cs)), int(math.floor(p[2] / cs))),
                         []).append(i)
    pairs = set()
    for (a, b, c), members in cells.items():
        for da in (-1, 0, 1):
            aa = (a + da) % nx if lx else a + da
            for db in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    for j in cells.get((aa, b + db, c + dc), ()):
                        for i in members:
                            if j <= i:
                                continue
                            pi, pj = P[i], P[j]
                            dx = pj[0] - pi[0]
                            if lx:
                                dx -= lx * round(dx / lx)
                            d = math.sqrt(dx * dx + (pj[1] - pi[1]) ** 2 + (pj[2] - pi[2]) ** 2)
                            if d - pi[3] - pj[3] <= GAP:
                                pairs.add((i, j))
    return 2.0 * len(pairs) / len(P)


def solid(P, two_d):
    return sum(math.pi * p[3] ** 2 if two_d else 4.0 / 3.0 * math.pi * p[3] ** 3 for p in P)


def box_vol(lo, hi):
    s = [hi[i] - lo[i] for i in range(3)]
    return s[0] * s[1] if s[2] == 0 else s[0] * s[1] * s[2]


def bbox(lo, hi):
    return BoundingBox(Vec3(*lo), Vec3(*hi))


CASES = {
    "random_sphere": [
        dict(name="3d_R3_r0.2-0.5", minRadius=0.2, maxRadius=0.5, cubicPackRadius=0.5,
             maxInsertFails=1000, centre=(0, 0, 0), R=3.0, tolerance=0.001, do2d=False),
        dict(name="3d_R2_r0.1-0.3", minRadius=0.1, maxRadius=0.3, cubicPackRadius=0.3,
             maxInsertFails=500, centre=(1, 2, 3), R=2.0, tolerance=0.001, do2d=False),
        dict(name="2d_R5_r0.2-0.5", minRadius=0.2, maxRadius=0.5, cubicPackRadius=0.5,
             maxInsertFails=1000, centre=(0, 0, 0), R=5.0, tolerance=0.001, do2d=True),
        dict(name="2d_R4_r0.1-0.4_cpr0.8", minRadius=0.1, maxRadius=0.4, cubicPackRadius=0.8,
             maxInsertFails=500, centre=(0, 0, 0), R=4.0, tolerance=0.01, do2d=True),
    ],
    "cubic_box": [
        dict(name="3d_5cube_r0.5", radius=0.5, lo=(0, 0, 0), hi=(5, 5, 5), circ=[False] * 3),
        dict(name="2d_6x4_r0.5", radius=0.5, lo=(0, 0, 0), hi=(6, 4, 0), circ=[False] * 3),
        dict(name="3d_offset_r0.4", radius=0.4, lo=(1, 2, 3), hi=(7.3, 6.1, 8.2),
             circ=[False] * 3),
        dict(name="2d_periodic_r0.5", radius=0.5, lo=(0, 0, 0), hi=(6, 4, 0),
             circ=[True, False, False]),
    ],
    "grain_box": [
        dict(name="3d_single_6cube", gen="single", gmin=0.2, gmax=0.5, cubicPackRadius=0.5,
             maxInsertFails=500, lo=(0, 0, 0), hi=(6, 6, 6), circ=[False] * 3),
        dict(name="2d_single_10x10", gen="single", gmin=0.1, gmax=0.4, cubicPackRadius=0.4,
             maxInsertFails=1000, lo=(0, 0, 0), hi=(10, 10, 0), circ=[False] * 3),
        dict(name="2d_single_periodic", gen="single", gmin=0.2, gmax=0.5, cubicPackRadius=0.5,
             maxInsertFails=1000, lo=(0, 0, 0), hi=(12, 8, 0), circ=[True, False, False]),
        dict(name="3d_dimer_5cube", gen="dimer", gmin=0.3, gmax=0.6, cubicPackRadius=0.6,
             maxInsertFails=300, lo=(0, 0, 0), hi=(5, 5, 5), circ=[False] * 3),
    ],
    "random_box": [
        dict(name="3d_10cube_r0.2-0.5", minRadius=0.2, maxRadius=0.5, cubicPackRadius=0.5,
             maxInsertFails=1000, lo=(0, 0, 0), hi=(10, 10, 10), circ=[False] * 3,
             tolerance=0.001),
        dict(name="2d_20x10_r0.1-0.5_periodic", minRadius=0.1, maxRadius=0.5,
             cubicPackRadius=0.5, maxInsertFails=1000, lo=(0, 0, 0), hi=(20, 10, 0),
             circ=[True, False, False], tolerance=0.001),
        dict(name="3d_8x6x4_r0.25-1.0", minRadius=0.25, maxRadius=1.0, cubicPackRadius=1.0,
             maxInsertFails=2000, lo=(-4, 0, -2), hi=(4, 6, 2), circ=[False] * 3,
             tolerance=0.0025),
        # the ESyS tutorial's rot_compress.py (maxInsertFails=5000 there), and with 1000
        dict(name="3d_rot_compress", minRadius=0.4, maxRadius=2.0, cubicPackRadius=2.2,
             maxInsertFails=5000, lo=(-5, 0, -5), hi=(5, 20, 5), circ=[False] * 3,
             tolerance=1.0e-5, seeds=SEEDS_MORE),
        dict(name="3d_rot_compress_fails1000", minRadius=0.4, maxRadius=2.0,
             cubicPackRadius=2.2, maxInsertFails=1000, lo=(-5, 0, -5), hi=(5, 20, 5),
             circ=[False] * 3, tolerance=1.0e-5, seeds=SEEDS_MORE),
    ],
    "gouge": [
        dict(name="2d_periodic_10x12", lo=(0, 0, 0), hi=(10, 12, 0), padRadius=0.5,
             block=(2.0, 0.2, 0.5), gouge=(4.0, "single", 0.2, 0.5, 1), maxInsertFails=500,
             circ=[True, False, False]),
        dict(name="2d_16x16", lo=(0, 0, 0), hi=(16, 16, 0), padRadius=0.5,
             block=(3.0, 0.25, 0.5), gouge=(5.0, "single", 0.15, 0.5, 2), maxInsertFails=1000,
             circ=[False] * 3),
        dict(name="3d_periodic_6x8x4", lo=(0, 0, 0), hi=(6, 8, 4), padRadius=0.5,
             block=(1.5, 0.25, 0.5), gouge=(2.5, "single", 0.25, 0.5, 1), maxInsertFails=300,
             circ=[True, False, False]),
        dict(name="2d_dimer_periodic_12x12", lo=(0, 0, 0), hi=(12, 12, 0), padRadius=0.5,
             block=(2.0, 0.2, 0.5), gouge=(4.0, "dimer", 0.3, 0.6, 7), maxInsertFails=500,
             circ=[True, False, False]),
    ],
}


def grain_gen(kind, gmin, gmax):
    return SingleParticleGrainGen(gmin, gmax) if kind == "single" else DimerGrainGen(gmin, gmax)


def run(kind, c):
    two_d = False
    if kind == "random_sphere":
        two_d = c["do2d"]
        p = RandomSpherePacker(c["minRadius"], c["maxRadius"], c["cubicPackRadius"],
                               c["maxInsertFails"], BoundingSphere(Vec3(*c["centre"]), c["R"]),
                               c["tolerance"], c["do2d"])
        p.generate()
        P = spheres(p.getSimpleSphereCollection())
        vol = math.pi * c["R"] ** 2 if two_d else 4.0 / 3.0 * math.pi * c["R"] ** 3
        return P, vol, None, {}
    if kind == "cubic_box":
        p = CubicBoxPacker(c["radius"], bbox(c["lo"], c["hi"]), c["circ"], 0.001)
        p.generate()
        P = spheres(p.getSimpleSphereCollection())
        lx = (c["hi"][0] - c["lo"][0]) if c["circ"][0] else None
        return P, box_vol(c["lo"], c["hi"]), lx, {"centres": [list(q[:3]) for q in P]}
    if kind == "random_box":
        p = RandomBoxPacker(c["minRadius"], c["maxRadius"], c["cubicPackRadius"],
                            c["maxInsertFails"], bbox(c["lo"], c["hi"]), c["circ"],
                            c["tolerance"])
        p.generate()
        P = spheres(p.getSimpleSphereCollection())
        lx = (c["hi"][0] - c["lo"][0]) if c["circ"][0] else None
        return P, box_vol(c["lo"], c["hi"]), lx, {}
    if kind == "grain_box":
        gen = grain_gen(c["gen"], c["gmin"], c["gmax"])    # ESyS keeps no reference to it
        p = GrainRandomBoxPacker(gen, c["cubicPackRadius"], c["maxInsertFails"],
                                 bbox(c["lo"], c["hi"]), c["circ"], 0.001)
        p.generate()
        P = spheres(p.getSimpleSphereCollection())
        lx = (c["hi"][0] - c["lo"][0]) if c["circ"][0] else None
        return P, box_vol(c["lo"], c["hi"]), lx, {"grains": p.getNumGrains()}
    # gouge
    size, gen, gmin, gmax, tag = c["gouge"]
    gg = grain_gen(gen, gmin, gmax)
    fp = ParticleRndPackPrms(*c["block"])
    gpp = GrainRndPackPrms(size, gg, tag)
    prms = GougeConfigPrms(bbox(c["lo"], c["hi"]), c["padRadius"], fp, gpp,
                           c["maxInsertFails"], c["circ"])
    g = GougeConfig(prms)
    g.generate()
    P = spheres(g.getParticleCollection())
    dom = g.getDomainBBox()
    lo, hi = list(dom.getMinPt()), list(dom.getMaxPt())
    lx = (hi[0] - lo[0]) if c["circ"][0] else None
    conns = g.getConnectionList()
    tags = {}
    for k in conns:
        tags[str(k.getTag())] = tags.get(str(k.getTag()), 0) + 1
    return P, box_vol(lo, hi), lx, {"grains": g.getNumGrains(), "connections": len(conns),
                                   "connection_tags": tags, "domain": [lo, hi]}


def main():
    out = {"esys_version": "2.3.5 (Debian)", "gap": GAP, "seeds": list(SEEDS), "cases": {}}
    for kind, cases in CASES.items():
        for c in cases:
            rows = []
            for seed in c.get("seeds", SEEDS):
                seedDefaultRng(seed)
                P, vol, lx, extra = run(kind, c)
                two_d = all(q[2] == P[0][2] for q in P) and (
                    kind != "random_sphere" or c["do2d"])
                row = {"n": len(P), "porosity": 1.0 - solid(P, two_d) / vol,
                       "coordination": coordination(P, lx)}
                row.update(extra)
                rows.append(row)
                if kind == "cubic_box":
                    break
            out["cases"][f"{kind}/{c['name']}"] = {"kind": kind, "params": c, "runs": rows}
            print(kind, c["name"], [(r["n"], round(r["porosity"], 4),
                                     round(r["coordination"], 3)) for r in rows],
                  file=sys.stderr)
    json.dump(out, sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
