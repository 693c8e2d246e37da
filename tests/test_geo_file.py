"""Tests for engine.geometry.geo_file (GenGeo / ESyS "LSMGeometry 1.2" .geo files).

Reference files in tests/data/geo/ were written by GenGeo 1.4 (Debian python3-gengeo) with
tests/data/geo/make_gengeo_files.py.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from engine.geometry.blocks import cubic_block
from engine.geometry.connections import find_connections
from engine.geometry.geo_file import read_geo, write_geo

DATA = Path(__file__).parent / "data" / "geo"
GENGEO_BLOCKS = ["gengeo_block_2d.geo", "gengeo_block_3d.geo"]
GENGEO_ALL = GENGEO_BLOCKS + ["gengeo_format_2d.geo", "gengeo_format_3d.geo"]
KEYS = {"pos", "rad", "id", "tag", "bond_id1", "bond_id2", "bond_tag", "bbox_min", "bbox_max",
        "periodic", "dim"}


def _header_counts(path):
    lines = path.read_text().splitlines()
    n = int(lines[lines.index("BeginParticles") + 2])
    m = int(lines[lines.index("BeginConnect") + 1])
    return lines, n, m


def _rewrite(d, path, **kw):
    write_geo(path, d["pos"], d["rad"], d["id"], d["tag"], d["bond_id1"], d["bond_id2"],
              d["bond_tag"], d["bbox_min"], d["bbox_max"], d["periodic"], d["dim"], **kw)


# ----------------------------------------------------------------------------------------------
# reading real GenGeo files
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", GENGEO_ALL)
def test_read_gengeo_files(name):
    path = DATA / name
    lines, n, m = _header_counts(path)
    d = read_geo(path)
    assert KEYS <= set(d)
    assert d["pos"].shape == (n, 3) and d["rad"].shape == (n,)
    assert d["id"].shape == d["tag"].shape == (n,)
    assert d["bond_id1"].shape == d["bond_id2"].shape == d["bond_tag"].shape == (m,)
    assert d["id"].dtype == d["bond_id1"].dtype == np.int64
    assert np.unique(d["id"]).size == n
    assert np.all(np.isin(d["bond_id1"], d["id"])) and np.all(np.isin(d["bond_id2"], d["id"]))
    assert np.all(d["bond_id1"] < d["bond_id2"])  # GenGeo writes id1 < id2, sorted
    key = d["bond_id1"] * (d["id"].max() + 1) + d["bond_id2"]
    assert np.all(np.diff(key) > 0)
    assert d["periodic"] == (False, False, False)
    assert d["dim"] == ("2D" if "2d" in name else "3D")
    assert np.all(d["rad"] > 0)
    # first particle line parsed verbatim
    first = lines[lines.index("Simple") + 2].split()
    np.testing.assert_array_equal(d["pos"][0], [float(v) for v in first[:3]])
    assert d["rad"][0] == float(first[3]) and d["id"][0] == int(first[4])
    assert d["tag"][0] == int(first[5])


def test_gengeo_block_contents():
    d2 = read_geo(DATA / "gengeo_block_2d.geo")
    assert 100 <= d2["pos"].shape[0] <= 300
    np.testing.assert_array_equal(d2["pos"][:, 2], 0.0)
    np.testing.assert_array_equal(d2["bbox_min"], [0, 0, 0])
    assert np.all(d2["tag"] == 0) and np.all(d2["bond_tag"] == 0)
    d3 = read_geo(DATA / "gengeo_block_3d.geo")
    assert 100 <= d3["pos"].shape[0] <= 300
    assert np.all(d3["tag"] == 1) and np.all(d3["bond_tag"] == 7)  # as in make_gengeo_files.py
    for d, nd in ((d2, 2), (d3, 3)):
        lo = (d["pos"] - d["rad"][:, None])[:, :nd]
        hi = (d["pos"] + d["rad"][:, None])[:, :nd]
        assert np.all(lo >= d["bbox_min"][:nd] - 1e-5) and np.all(hi <= d["bbox_max"][:nd] + 1e-5)
        # GenGeo generateBonds(tolerance=1e-5) bonds are all ConnectionFinder(maxDist=1e-5) pairs
        a, b = find_connections(d["pos"], d["rad"], d["id"], 1e-5)
        found = set(zip(a.tolist(), b.tolist()))
        assert set(zip(d["bond_id1"].tolist(), d["bond_id2"].tolist())) <= found


def test_read_format_file_values():
    d = read_geo(DATA / "gengeo_format_3d.geo")
    np.testing.assert_array_equal(d["id"], [10, 11, 12, 13])
    np.testing.assert_array_equal(d["tag"], [-1, 0, 1, 2])
    np.testing.assert_array_equal(d["pos"][0], [1e-5, -0.5, 0.3333333333])
    np.testing.assert_array_equal(d["bond_id1"], [10, 11])
    np.testing.assert_array_equal(d["bond_id2"], [13, 12])
    np.testing.assert_array_equal(d["bond_tag"], [-1, 3])
    np.testing.assert_array_equal(d["bbox_max"], [8, 8, 10.5])
    d2 = read_geo(DATA / "gengeo_format_2d.geo")
    assert d2["dim"] == "2D" and d2["bbox_min"].tolist() == [-2.0, -2.0, 0.0]


# ----------------------------------------------------------------------------------------------
# writing
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", GENGEO_ALL)
def test_write_reproduces_gengeo_bytes(name, tmp_path):
    d = read_geo(DATA / name)
    out = tmp_path / name
    _rewrite(d, out)
    assert out.read_bytes() == (DATA / name).read_bytes()


def test_write_format_from_raw_values_matches_gengeo(tmp_path):
    # the same spheres GenGeo was given in make_gengeo_files.py (full double precision)
    xyzr = np.array([(1e-5, -0.5, 1.0 / 3, 0.5), (1.0, 1.0, 1.0, 0.25), (2.0, 1.0, 1.0, 1.0 / 7),
                     (5.123456789012, 6.0, 7.0, 0.5)])
    ids = np.arange(10, 14)
    out = tmp_path / "f3.geo"
    write_geo(out, xyzr[:, :3], xyzr[:, 3], ids, ids - 11, [10, 11], [13, 12], [-1, 3],
              (-2, -2, -2), (8, 8, 10.5))
    assert out.read_bytes() == (DATA / "gengeo_format_3d.geo").read_bytes()
    pos2 = xyzr[:, :3].copy()
    pos2[:, 2] = 0.0
    out2 = tmp_path / "f2.geo"
    write_geo(out2, pos2, xyzr[:, 3], ids, ids - 10, [11], [12], [3], (-2, -2, 0), (8, 8, 0),
              dim="2D")
    assert out2.read_bytes() == (DATA / "gengeo_format_2d.geo").read_bytes()


def test_write_read_roundtrip_exact(tmp_path):
    rng = np.random.default_rng(11)
    n = 257
    pos = rng.normal(size=(n, 3)) * 10.0
    rad = rng.uniform(0.1, 0.9, n)
    ids = rng.permutation(5000)[:n]
    tags = rng.integers(-3, 5, n)
    b1 = ids[rng.integers(0, n, 40)]
    b2 = ids[rng.integers(0, n, 40)]
    keep = b1 != b2
    b1, b2 = b1[keep], b2[keep]
    bt = rng.integers(0, 9, b1.size)
    for dim, per in (("3D", (True, False, True)), ("2D", (False, True, False))):
        p = pos.copy()
        if dim == "2D":
            p[:, 2] = 0.0
        out = tmp_path / f"rt_{dim}.geo"
        write_geo(out, p, rad, ids, tags, b1, b2, bt, (-50.5, -40.25, 0.0), (50, 40, 0.0 + 1.5),
                  per, dim, precision=17)
        d = read_geo(out)
        np.testing.assert_array_equal(d["pos"], p)
        np.testing.assert_array_equal(d["rad"], rad)
        np.testing.assert_array_equal(d["id"], ids)
        np.testing.assert_array_equal(d["tag"], tags)
        np.testing.assert_array_equal(d["bond_id1"], b1)
        np.testing.assert_array_equal(d["bond_id2"], b2)
        np.testing.assert_array_equal(d["bond_tag"], bt)
        np.testing.assert_array_equal(d["bbox_min"], [-50.5, -40.25, 0.0])
        np.testing.assert_array_equal(d["bbox_max"], [50, 40, 1.5])
        assert d["periodic"] == per and d["dim"] == dim
        # and a second write of what was read is byte-identical
        out2 = tmp_path / f"rt2_{dim}.geo"
        _rewrite(d, out2, precision=17)
        assert out2.read_bytes() == out.read_bytes()


def test_write_cubic_block_with_connections(tmp_path):
    pos, rad = cubic_block([4, 4, 4], 0.5)
    ids = np.arange(64)
    b1, b2 = find_connections(pos, rad, ids, 0.005)
    out = tmp_path / "cube.geo"
    write_geo(out, pos, rad, bond_id1=b1, bond_id2=b2, bond_tag=1)
    d = read_geo(out)
    np.testing.assert_allclose(d["pos"], pos, rtol=5e-10, atol=1e-12)  # 10 digits
    np.testing.assert_array_equal(d["id"], ids)
    np.testing.assert_array_equal(d["tag"], 0)
    np.testing.assert_array_equal(d["bond_tag"], 1)
    np.testing.assert_allclose(d["bbox_min"], pos.min(axis=0) - 0.5, atol=1e-10)
    text = out.read_text().splitlines()
    assert text[:7] == ["LSMGeometry 1.2", text[1], "PeriodicBoundaries 0 0 0", "Dimension 3D",
                        "BeginParticles", "Simple", "64"]
    assert text[-1] == "EndConnect" and text[7 + 64: 7 + 66] == ["EndParticles", "BeginConnect"]


def test_write_empty_and_validation(tmp_path):
    out = tmp_path / "empty.geo"
    write_geo(out, np.zeros((0, 3)), np.zeros(0), bbox_min=(0, 0, 0), bbox_max=(1, 1, 1))
    d = read_geo(out)
    assert d["pos"].shape == (0, 3) and d["bond_id1"].shape == (0,)
    pos, rad = np.zeros((2, 3)), np.full(2, 0.5)
    pos[1, 0] = 1.0
    bad = [
        (dict(ids=[1, 1]), "ids"),
        (dict(ids=[0.0, 1.0]), "ids"),
        (dict(tags=[0]), "tags"),
        (dict(bond_id1=[0], bond_id2=[5]), "bond_id"),
        (dict(bond_id1=[0]), "bond_id"),
        (dict(bond_id1=[0], bond_id2=[1], bond_tag=[1, 2]), "bond_tag"),
        (dict(dim="1D"), "dim"),
        (dict(periodic=(0, 0)), "periodic"),
        (dict(bbox_min=(0, 0)), "bbox_min"),
        (dict(precision=0), "precision"),
    ]
    for kw, word in bad:
        with pytest.raises(ValueError, match=word):
            write_geo(tmp_path / "x.geo", pos, rad, **kw)
    with pytest.raises(ValueError, match="pos"):
        write_geo(tmp_path / "x.geo", np.zeros((2, 2)), rad)
    with pytest.raises(ValueError, match="rad"):
        write_geo(tmp_path / "x.geo", pos, np.array([0.5, np.nan]))


# ----------------------------------------------------------------------------------------------
# other accepted header versions
# ----------------------------------------------------------------------------------------------
GOOD = """LSMGeometry 1.2
BoundingBox 0 0 0 4 4 4
PeriodicBoundaries 1 0 0
Dimension 3D
BeginParticles
Simple
3
1 1 1 0.5 0 0
2 1 1 0.5 1 2
3 1 1 0.5 5 0
EndParticles
BeginConnect
2
0 1 3
1 5 3
EndConnect
"""
#: 1-based line numbers in GOOD
L_HEADER, L_BBOX, L_PER, L_DIM, L_BEGIN, L_TYPE, L_NP = 1, 2, 3, 4, 5, 6, 7
L_P0, L_P1, L_P2, L_ENDP, L_BEGC, L_NB, L_B0, L_B1, L_ENDC = range(8, 17)


def _write(tmp_path, text, name="bad.geo"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _replace_line(text, lineno, new):
    lines = text.split("\n")
    lines[lineno - 1] = new
    return "\n".join(lines)


def test_read_good_text_and_versions(tmp_path):
    d = read_geo(_write(tmp_path, GOOD, "good.geo"))
    assert d["periodic"] == (True, False, False) and d["dim"] == "3D"
    np.testing.assert_array_equal(d["id"], [0, 1, 5])
    np.testing.assert_array_equal(d["tag"], [0, 2, 0])
    np.testing.assert_array_equal(d["bond_id2"], [1, 5])
    # blank lines and extra whitespace are tolerated
    spaced = GOOD.replace("\n", "\n\n").replace(" ", "  \t")
    d2 = read_geo(_write(tmp_path, spaced, "spaced.geo"))
    np.testing.assert_array_equal(d2["pos"], d["pos"])
    # 1.1: no Dimension line, ESyS treats it as 2D
    v11 = GOOD.replace("LSMGeometry 1.2", "LSMGeometry 1.1").replace("Dimension 3D\n", "")
    assert read_geo(_write(tmp_path, v11, "v11.geo"))["dim"] == "2D"
    # 1.3: GengeoVersion line after Dimension
    v13 = GOOD.replace("LSMGeometry 1.2", "LSMGeometry 1.3").replace(
        "Dimension 3D\n", "Dimension 2d\nGengeoVersion 1.4 123\n")
    d13 = read_geo(_write(tmp_path, v13, "v13.geo"))
    assert d13["dim"] == "2D" and d13["pos"].shape == (3, 3)


# ----------------------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------------------
def _bad_cases():
    g = GOOD
    lines = g.split("\n")
    return [
        ("empty", "", 1, "end of file"),
        ("blank only", "\n\n  \n", 4, "end of file"),
        ("truncated in header", "\n".join(lines[:3]) + "\n", 4, "end of file"),
        ("truncated in particles", "\n".join(lines[:L_P1]) + "\n", L_P1 + 1, "end of file"),
        ("truncated mid-line", "\n".join(lines[:L_P1]) + "\n3 1 1", L_P2, "6 values"),
        ("truncated before EndConnect", "\n".join(lines[:L_B1]) + "\n", L_ENDC, "EndConnect"),
        ("no connect section", "\n".join(lines[:L_ENDP]) + "\n", L_BEGC, "BeginConnect"),
        ("unknown header", g.replace("LSMGeometry", "FooGeometry"), L_HEADER, "file type"),
        ("unknown version", g.replace("LSMGeometry 1.2", "LSMGeometry 2.0"), L_HEADER,
         "version"),
        ("non-numeric version", g.replace("LSMGeometry 1.2", "LSMGeometry x"), L_HEADER,
         "version"),
        ("header without version", g.replace("LSMGeometry 1.2", "LSMGeometry"), L_HEADER,
         "header"),
        ("missing BoundingBox", _replace_line(g, L_BBOX, "BoundBox 0 0 0 4 4 4"), L_BBOX,
         "BoundingBox"),
        ("short BoundingBox", _replace_line(g, L_BBOX, "BoundingBox 0 0 0 4 4"), L_BBOX,
         "6 value"),
        ("non-numeric BoundingBox", _replace_line(g, L_BBOX, "BoundingBox 0 0 0 4 four 4"),
         L_BBOX, "not a number"),
        ("bad periodic flag", _replace_line(g, L_PER, "PeriodicBoundaries 2 0 0"), L_PER,
         "0 or 1"),
        ("bad dimension", _replace_line(g, L_DIM, "Dimension 4D"), L_DIM, "2D or 3D"),
        ("missing dimension", g.replace("Dimension 3D\n", ""), L_DIM, "Dimension"),
        ("bad particle type", _replace_line(g, L_TYPE, "Rotational"), L_TYPE, "particle type"),
        ("non-numeric count", _replace_line(g, L_NP, "three"), L_NP, "not an integer"),
        ("negative count", _replace_line(g, L_NP, "-3"), L_NP, ">= 0"),
        ("count too large", _replace_line(g, L_NP, "4"), L_ENDP, "header says 4"),
        ("count too small", _replace_line(g, L_NP, "2"), L_P2, "EndParticles"),
        ("bond count too large", _replace_line(g, L_NB, "3"), L_ENDC, "header says 3"),
        ("bond count too small", _replace_line(g, L_NB, "1"), L_B1, "EndConnect"),
        ("non-numeric coordinate", _replace_line(g, L_P1, "2 1 abc 0.5 1 2"), L_P1,
         "z is not a number"),
        ("nan coordinate", _replace_line(g, L_P2, "nan 1 1 0.5 5 0"), L_P2, "x is not finite"),
        ("non-integer id", _replace_line(g, L_P1, "2 1 1 0.5 1.5 2"), L_P1,
         "particle id is not an integer"),
        ("non-integer tag", _replace_line(g, L_P2, "3 1 1 0.5 5 t"), L_P2, "tag is not an"),
        ("too many columns", _replace_line(g, L_P0, "1 1 1 0.5 0 0 9"), L_P0, "6 values"),
        ("negative radius", _replace_line(g, L_P1, "2 1 1 -0.5 1 2"), L_P1, "negative radius"),
        ("duplicate id", _replace_line(g, L_P2, "3 1 1 0.5 1 0"), L_P2, "duplicate"),
        ("bond to missing id", _replace_line(g, L_B1, "1 6 3"), L_B1, "missing particle id 6"),
        ("self bond", _replace_line(g, L_B0, "1 1 3"), L_B0, "itself"),
        ("non-numeric bond", _replace_line(g, L_B0, "0 x 3"), L_B0, "bond id2 is not an"),
        ("short bond line", _replace_line(g, L_B0, "0 1"), L_B0, "3 values"),
        ("trailing junk", g + "garbage\n", L_ENDC + 1, "after 'EndConnect'"),
    ]


@pytest.mark.parametrize("label, text, lineno, word", _bad_cases(),
                         ids=[c[0] for c in _bad_cases()])
def test_read_bad_input(tmp_path, label, text, lineno, word):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError) as exc:
        read_geo(path)
    msg = str(exc.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}:{lineno}: "), msg
    assert word in msg, msg


def test_read_missing_and_binary_file(tmp_path):
    missing = tmp_path / "nope.geo"
    with pytest.raises(ValueError, match=re.escape(str(missing))):
        read_geo(missing)
    binary = tmp_path / "bin.geo"
    binary.write_bytes(b"\xff\xfe\x00LSM")
    with pytest.raises(ValueError, match=re.escape(f"{binary}:1:")):
        read_geo(binary)
    with pytest.raises(ValueError, match="cannot read"):
        read_geo(tmp_path)  # a directory
