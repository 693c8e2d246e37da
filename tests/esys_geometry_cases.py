"""dembatch's side of tests/data/esys_geometry: run a recorded ESyS case (same arguments) on
engine.compat.geometry and measure it as measure_esys.py measured ESyS (spheres, porosity,
mean coordination at a surface gap <= 1e-6 with minimum-image x, grains, connections)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

import engine.compat.geometry as G
from engine.compat.util import seedDefaultRng
from engine.compat.vec import BoundingBox, BoundingSphere, Vec3
from engine.geometry import find_connections

DATA = Path(__file__).parent / "data" / "esys_geometry"
RECORD = json.loads((DATA / "esys_stats.json").read_text())
GAP = RECORD["gap"]


class DimerGrainGen(G.RndGrainGen):
    """Two touching particles of half the grain radius along x (as in measure_esys.py)."""

    def __init__(self, minGRadius, maxGRadius):
        G.RndGrainGen.__init__(self, minGRadius, maxGRadius, 0.5 * minGRadius,
                               0.5 * maxGRadius)

    def getGrain(self, p):
        g = G.Grain()
        c, h = p.getPosn(), 0.5 * p.getRadius()
        g.createParticle(G.SimpleSphere(c - Vec3(h, 0, 0), h))
        g.createParticle(G.SimpleSphere(c + Vec3(h, 0, 0), h))
        return g


def _gen(kind, gmin, gmax):
    if kind == "single":
        return G.SingleParticleGrainGen.SingleParticleGrainGen(gmin, gmax)
    return DimerGrainGen(gmin, gmax)


def _bbox(lo, hi):
    return BoundingBox(Vec3(*lo), Vec3(*hi))


def _box_vol(lo, hi):
    s = [hi[i] - lo[i] for i in range(3)]
    return s[0] * s[1] if s[2] == 0 else s[0] * s[1] * s[2]


def measure(pos, rad, vol, two_d, lx=None) -> dict:
    n = len(rad)
    solid = np.sum(np.pi * rad ** 2) if two_d else np.sum(4.0 / 3.0 * np.pi * rad ** 3)
    a, _b = find_connections(pos, rad, np.arange(n), GAP, periodic_x=lx is not None,
                             lx=lx or 0.0)
    return {"n": n, "porosity": float(1.0 - solid / vol),
            "coordination": 2.0 * a.size / n if n else 0.0}


def run(key: str, seed: int) -> dict:
    """One run of a recorded case after seedDefaultRng(seed)."""
    case = RECORD["cases"][key]
    kind, c = case["kind"], case["params"]
    seedDefaultRng(seed)
    extra = {}
    if kind == "random_sphere":
        p = G.RandomSpherePacker(c["minRadius"], c["maxRadius"], c["cubicPackRadius"],
                                 c["maxInsertFails"], BoundingSphere(Vec3(*c["centre"]), c["R"]),
                                 c["tolerance"], c["do2d"])
        p.generate()
        two_d = c["do2d"]
        vol = math.pi * c["R"] ** 2 if two_d else 4.0 / 3.0 * math.pi * c["R"] ** 3
        lx = None
        coll = p.getSimpleSphereCollection()
    elif kind in ("cubic_box", "random_box", "grain_box"):
        lo, hi, circ = c["lo"], c["hi"], c["circ"]
        if kind == "cubic_box":
            p = G.CubicBoxPacker(c["radius"], _bbox(lo, hi), circ, 0.001)
        elif kind == "random_box":
            p = G.RandomBoxPacker(c["minRadius"], c["maxRadius"], c["cubicPackRadius"],
                                  c["maxInsertFails"], _bbox(lo, hi), circ, c["tolerance"])
        else:
            p = G.GrainRandomBoxPacker(_gen(c["gen"], c["gmin"], c["gmax"]),
                                       c["cubicPackRadius"], c["maxInsertFails"],
                                       _bbox(lo, hi), circ, 0.001)
        p.generate()
        if kind == "grain_box":
            extra["grains"] = p.getNumGrains()
        two_d = hi[2] == lo[2]
        vol = _box_vol(lo, hi)
        lx = (hi[0] - lo[0]) if circ[0] else None
        coll = p.getSimpleSphereCollection()
    else:
        size, gen, gmin, gmax, tag = c["gouge"]
        prms = G.GougeConfigPrms(_bbox(c["lo"], c["hi"]), c["padRadius"],
                                 G.ParticleRndPackPrms(*c["block"]),
                                 G.GrainRndPackPrms(size, _gen(gen, gmin, gmax), tag),
                                 c["maxInsertFails"], c["circ"])
        p = G.GougeConfig(prms)
        p.generate()
        dom = p.getDomainBBox()
        lo, hi = list(dom.getMinPt()), list(dom.getMaxPt())
        two_d = prms.is2d()
        vol = _box_vol(lo, hi)
        lx = (hi[0] - lo[0]) if c["circ"][0] else None
        conns = p.getConnectionList()
        tags = {}
        for k in conns:
            tags[str(k.getTag())] = tags.get(str(k.getTag()), 0) + 1
        extra.update(grains=p.getNumGrains(), connections=len(conns), connection_tags=tags,
                     domain=[lo, hi])
        coll = p.getParticleCollection()
    pos, rad, _ids, _tags = coll._arrays()
    out = measure(pos, rad, vol, two_d, lx)
    out.update(extra)
    if kind == "cubic_box":
        out["centres"] = pos.tolist()
    return out


def seeds(key: str) -> list:
    """The seeds a recorded case was run with, in the order of its runs."""
    case = RECORD["cases"][key]
    return list(case["params"].get("seeds", RECORD["seeds"]))[:len(case["runs"])]


def compare(key: str) -> dict:
    """Means over the recorded seeds: {stat: (esys, dembatch)}."""
    rec = RECORD["cases"][key]["runs"]
    ours = [run(key, s) for s in seeds(key)]
    out = {}
    for stat in ("n", "porosity", "coordination", "grains", "connections"):
        if stat in rec[0]:
            out[stat] = (float(np.mean([r[stat] for r in rec])),
                         float(np.mean([r[stat] for r in ours])))
    return out


if __name__ == "__main__":
    for key in RECORD["cases"]:
        cmp = compare(key)
        print(key, "  ".join(f"{k} {a:.4g}/{b:.4g} ({100 * (b - a) / a:+.1f}%)"
                             for k, (a, b) in cmp.items() if a))
