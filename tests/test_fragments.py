"""Fragments and cracks (engine/fragments.py) on constructed cases, and dembatch's grainextract /
fracextract against ESyS-Particle 2.3.5's own tools on recorded snapshots
(tests/data/esys_tools/, README.md there says how they were made)."""
import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dembatch.cli import main
from engine.compat import esys_tools as T
from engine.fragments import find_cracks, find_fragments

DATA = Path(__file__).parent / "data" / "esys_tools"


# --------------------------------------------------------------------------- constructed cases

def test_fragments_chain_and_singles():
    # ids 10-11-12 chain, 20-21 pair (its bond broken), 30 alone, a bond to an unknown id 99
    ids = [30, 12, 21, 10, 20, 11]
    bonds = [[10, 11], [11, 12], [20, 21], [30, 99]]
    masses = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    radii = [1.0, 1.0, 1.0, 0.5, 1.0, 1.0]
    f = find_fragments(ids, bonds, masses, radii, broken=[False, False, True, False])
    # numbered by smallest id: {10,11,12} 0, {20} 1, {21} 2, {30} 3
    assert f.n == 4
    assert f.label.tolist() == [3, 0, 2, 0, 1, 0]
    assert f.count.tolist() == [3, 1, 1, 1]
    assert np.allclose(f.mass, [2 + 4 + 6, 5, 3, 1])
    v1 = 4.0 / 3.0 * np.pi
    assert np.allclose(f.volume, [2 * v1 + v1 / 8, v1, v1, v1])
    assert f.largest_fraction() == pytest.approx(12 / 21)
    # breaking steps work as the mask: -1 intact
    g = find_fragments(ids, bonds, masses, radii, broken=[-1, 7, -1, -1])
    assert g.count.tolist() == [2, 1, 2, 1]  # {10,11} {12} {20,21} {30}


def test_fragments_empty_and_all_bonded():
    f = find_fragments([], np.zeros((0, 2)))
    assert f.n == 0 and np.isnan(f.largest_fraction())
    f = find_fragments([1, 2, 3], [[1, 2], [2, 3], [3, 1]], masses=[1, 1, 1])
    assert f.n == 1 and f.largest_fraction() == 1.0
    with pytest.raises(ValueError, match="unique"):
        find_fragments([1, 1], [])


def test_cracks_geometry():
    ids = [1, 2, 3]
    pos = [[0, 0, 0], [3, 0, 0], [0, 0, 4]]
    rad = [1.0, 2.0, 1.0]
    c = find_cracks(ids, pos, rad, [[1, 2], [3, 1], [2, 3]], [50, 70, -1], tags=[4, 5, 6])
    assert c.n == 2
    assert c.step.tolist() == [50, 70] and c.tag.tolist() == [4, 5]
    assert c.id1.tolist() == [1, 3] and c.id2.tolist() == [2, 1]
    # bond 1-2: centres 3 apart, radii 1:2 -> the point 1 from particle 1
    assert np.allclose(c.position[0], [1, 0, 0]) and np.allclose(c.normal[0], [1, 0, 0])
    assert c.size[0] == 1.5 and c.distance[0] == 3.0
    # bond 3-1: equal radii -> the mid-point, normal from 3 to 1
    assert np.allclose(c.position[1], [0, 0, 2]) and np.allclose(c.normal[1], [0, 0, -1])
    # a bond to a particle not there is left out
    assert find_cracks([1], [[0, 0, 0]], [1.0], [[1, 2]], [3]).n == 0


# --------------------------------------------------------------------------- ESyS's tools

def _unpack(case: str, tmp_path: Path) -> Path:
    d = tmp_path / case
    d.mkdir()
    for f in (DATA / case / "snapshots").glob("*.gz"):
        with gzip.open(f, "rb") as src, open(d / f.name[:-3], "wb") as dst:
            shutil.copyfileobj(src, dst)
    return d


def _esys(case: str, name: str) -> str:
    return gzip.open(DATA / case / "esys_output" / (name + ".gz"), "rt").read()


def _numbers(text: str) -> np.ndarray:
    return np.array([[float(v) for v in line.split()] for line in text.splitlines()])


def _same(ours: str, theirs: str) -> None:
    """The same rows and numbers (to 1e-9 of each number; ESyS writes 6 digits, ours the same
    format, so in practice the texts are identical)."""
    a, b = _numbers(ours), _numbers(theirs)
    assert a.shape == b.shape
    assert np.allclose(a, b, rtol=1e-9, atol=0)
    assert ours == theirs


def _run(args, cwd: Path):  # noqa: ARG001 - cwd: the tools take no working directory
    r = CliRunner().invoke(main, args, catch_exceptions=False)
    return r


@pytest.fixture(scope="module")
def rot(tmp_path_factory):
    return _unpack("rot_crush", tmp_path_factory.mktemp("esys"))


@pytest.fixture(scope="module")
def nrot(tmp_path_factory):
    return _unpack("nrot_crush", tmp_path_factory.mktemp("esys"))


def test_grainextract_matches_esys(rot, tmp_path):
    for t in (0, 1000, 3000):
        o = {k: str(tmp_path / f"{k}_{t}") for k in ("oc", "om", "list", "ocp")}
        r = _run(["grainextract", "-i", str(rot / f"snap_t={t}_0.txt"), "-oc", o["oc"],
                  "-om", o["om"], "-list", o["list"], "-ocp", o["ocp"]], rot)
        assert r.exit_code == 0, r.output
        for k, path in o.items():
            _same(Path(path).read_text(), _esys("rot_crush", f"ge_{k}_{t}.txt"))
    assert "51 components found" in r.output
    d = tmp_path / "d"
    r = _run(["grainextract", "-i", str(rot / "snap_t=3000_0.txt"), "-dm", f"{d}m", "2.0", "0",
              "-dc", f"{d}c", "-dd", f"{d}d", "1.5", "1", "-ds", f"{d}s", "1.5", "-p", "50"], rot)
    assert r.exit_code == 0, r.output
    for k in "mcds":
        _same(Path(f"{d}{k}.p").read_text(), _esys("rot_crush", f"ge_d{k}_3000.txt.p"))
    assert "Diameter at 50 percentile mass : 1.31057" in r.output
    r = _run(["grainextract", "-i", str(rot / "snap_t=3000_0.txt"), "-btag", "3",
              "-oc", f"{d}b"], rot)
    _same(Path(f"{d}b").read_text(), _esys("rot_crush", "ge_oc_btag3_3000.txt"))


def test_grainextract_vtk_matches_esys(rot, tmp_path):
    r = _run(["grainextract", "-i", str(rot / "snap_t=3000_0.txt"), "-vtk",
              str(tmp_path / "ge_grain"), "0.1", "-avtk", str(tmp_path / "all.vtu")], rot)
    assert r.exit_code == 0, r.output
    theirs = sorted(p.name[:-3] for p in (DATA / "rot_crush" / "esys_output").glob("ge_grain.*"))
    assert sorted(p.name for p in tmp_path.glob("ge_grain.*")) == theirs and len(theirs) == 13
    for name in theirs:
        assert (tmp_path / name).read_text() == _esys("rot_crush", name), name
    assert (tmp_path / "all.vtu").read_text() == _esys("rot_crush", "ge_all_3000.vtu")


def test_grainextract_full_precision_agrees(rot):
    # our masses at full precision, rounded as ESyS prints them, are ESyS's numbers
    fr, pos = T.grainextract_fragments(T.read_frame(str(rot / "snap_t=3000_0.txt")))
    theirs = _numbers(_esys("rot_crush", "ge_om_3000.txt"))
    assert np.array_equal(theirs[:, 0], np.arange(fr.n))
    assert np.all(np.abs(fr.mass - theirs[:, 1]) <= 5e-6 * np.abs(theirs[:, 1]))
    assert fr.count.sum() == 126


@pytest.mark.parametrize("case,args,ref", [
    ("rot_crush", ["-rot", "-t", "0", "13", "250"], "fe.txt"),
    ("rot_crush", ["-rot", "-ip", "-t", "0", "13", "250"], "fe_ip.txt"),
    ("rot_crush", ["-rot", "-vtk", "-t", "0", "13", "250"], "fe.vtu"),
    ("nrot_crush", ["-t", "0", "11", "200"], "fe.txt"),
    ("nrot_crush", ["-tag", "1", "-t", "0", "11", "200"], "fe_tag1.txt"),
    ("nrot_crush", ["-vtk", "-t", "0", "11", "200"], "fe.vtu"),
])
def test_fracextract_matches_esys(case, args, ref, rot, nrot, tmp_path):
    d = rot if case == "rot_crush" else nrot
    out = tmp_path / ref
    r = _run(["fracextract", "-i", str(d / "snap"), "-o", str(out), *args], d)
    assert r.exit_code == 0, r.output
    theirs = _esys(case, ref)
    if ref.endswith(".vtu"):
        assert out.read_text() == theirs
    else:
        _same(out.read_text(), theirs)


def test_fracextract_list_profile_dist_match_esys(nrot, rot, tmp_path):
    r = _run(["fracextract", "-i", str(nrot / "snap"), "-o", str(tmp_path / "x"), "-list",
              str(tmp_path / "l"), "-t", "0", "6", "200"], nrot)
    assert r.exit_code == 0, r.output
    _same((tmp_path / "x").read_text(), _esys("nrot_crush", "fe_x.txt"))
    for s in (200, 400, 600, 800, 1000):
        name = f"l_t={s}_0.txt"
        _same((tmp_path / name).read_text(), _esys("nrot_crush", f"fe_list_t={s}_0.txt"))
    r = _run(["fracextract", "-i", str(nrot / "snap"), "-prof", str(tmp_path / "p"), "0", "6",
              "6", "-t", "0", "11", "200"], nrot)
    assert r.exit_code == 0, r.output
    _same((tmp_path / "p").read_text(), _esys("nrot_crush", "fe_prof.txt"))
    for case, d, t in (("nrot_crush", nrot, ["-t", "0", "11", "200"]),
                       ("rot_crush", rot, ["-rot", "-t", "0", "13", "250"])):
        r = _run(["fracextract", "-i", str(d / "snap"), "-dist", str(tmp_path / "d"), "0", "6",
                  "12", *t], d)
        assert r.exit_code == 0, r.output
        assert (tmp_path / "d").read_text() == _esys(case, "fe_dist.txt"), case


@pytest.mark.slow
def test_fracextract_vtu_reads_back_with_vtk(rot, tmp_path):
    vtk = pytest.importorskip("vtk")
    out = tmp_path / "f.vtu"
    assert _run(["fracextract", "-i", str(rot / "snap"), "-o", str(out), "-vtk", "-rot", "-t",
                 "0", "13", "250"], rot).exit_code == 0
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(out))
    reader.Update()
    g = reader.GetOutput()
    c = T.fracextract(str(rot / "snap"), 0, 13, 250, rot=True)
    assert g.GetNumberOfPoints() == c.n == 189
    pd = g.GetPointData()
    names = {pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())}
    assert names == {"time", "radius", "distance", "normal", "tag"}
    from vtk.util.numpy_support import vtk_to_numpy
    assert np.array_equal(vtk_to_numpy(pd.GetArray("time")), c.step)
    pts = vtk_to_numpy(g.GetPoints().GetData())
    assert np.allclose(pts, c.position, rtol=5e-6, atol=1e-5)


def test_tools_bad_input_one_line(rot, tmp_path):
    out = tmp_path / "o.txt"
    cases = [
        (["fracextract", "-i", str(rot / "snap"), "-o", str(out), "-rot", "-t", "0", "14",
          "250"], "step 3250 missing"),
        (["fracextract", "-i", str(rot / "snap"), "-o", str(out), "-t", "0", "3", "250"],
         "give -rot"),
        (["fracextract", "-i", str(rot / "snap"), "-o", str(out), "-t", "0", "1", "250"],
         "N must be >= 2"),
        (["fracextract", "-i", str(rot / "snap"), "-o", str(out), "-pl", "-t", "0", "2",
          "250"], "-pl is not implemented"),
        (["grainextract", "-i", str(rot / "nothere_t=0_0.txt"), "-oc", str(out)],
         "cannot read"),
        (["grainextract", "-i", str(rot / "snap_t=0_0.txt"), "-dm", str(out), "1.0", "0"],
         "BASE must be > 1"),
    ]
    for args, msg in cases:
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 2, (args, r.output)
        lines = [ln for ln in r.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and msg in lines[0], r.output
        assert not out.exists() and not list(tmp_path.glob("*.tmp"))
    # a data file named by a header missing: the step and the file named
    d = tmp_path / "partial"
    shutil.copytree(rot, d)
    (d / "snap_t=500_1.txt").unlink()
    r = CliRunner().invoke(main, ["fracextract", "-i", str(d / "snap"), "-o", str(out), "-rot",
                                  "-list", str(tmp_path / "l"), "-t", "0", "4", "250"])
    assert r.exit_code == 2 and "snap_t=500_1.txt" in r.output and "step 500" in r.output
    assert not out.exists() and not list(tmp_path.glob("l_t=*"))
    r = CliRunner().invoke(main, ["grainextract", "-i", str(d / "snap_t=500_0.txt"), "-oc",
                                  str(out)])
    assert r.exit_code == 2 and "snap_t=500_1.txt" in r.output and "step 500" in r.output
    assert len(r.output.strip().splitlines()) == 1 and not out.exists()


# --------------------------------------------------------------------------- UCS analysis

def _chain_snapshots(path) -> tuple[int, list[int]]:
    """snapshots.h5 of test_snapshots' pulled 12-sphere chain; returns (broken bonds, fragment
    sizes) at the end, counted along the chain."""
    from test_snapshots import chain

    from engine.snapshots import SnapshotFile
    sim = chain()
    snaps = SnapshotFile(path, 50)
    sim.start()
    snaps.take(sim)
    for _ in range(200):
        sim.step_once()
        if snaps.due(sim.step, 200):
            snaps.take(sim)
    snaps.commit()
    g = sim.bond_groups[0]
    intact = {(min(a, b), max(a, b)) for a, b in zip(g.id1.tolist(), g.id2.tolist())}
    sizes, run = [], 1
    for k in range(11):
        if (k, k + 1) in intact:
            run += 1
        else:
            sizes.append(run)
            run = 1
    sizes.append(run)
    return 11 - len(intact), sizes


def test_ucs_analysis_fragment_columns_from_snapshots(tmp_path):
    # the per-job analysis (the figures: test_ucs_analysis_of_a_real_job_with_snapshots)
    from test_analysis_ucs import make_job

    from dembatch import analysis
    job = make_job(tmp_path, "job1")
    broken, sizes = _chain_snapshots(job / "snapshots.h5")
    assert broken >= 2, "the chain should break"
    row = analysis.analyse_job(job)
    m = row["metrics"]
    assert m["n_fragments"] == len(sizes) == broken + 1
    assert m["largest_fragment_fraction"] == pytest.approx(max(sizes) / 12, rel=1e-12)
    assert row["note"] is None
    fr = row["fracture"]
    assert fr.cracks.n == broken and fr.step == 200
    assert fr.cracks.tag.tolist() == [1] * broken   # the bond group's tag
    strain, n = row["cracks_curve"]
    assert len(strain) == len(n) and n[0] == 0 and n[-1] == broken
    row2 = analysis.analyse_job(make_job(tmp_path, "job2"))      # no snapshots.h5
    assert row2["metrics"]["n_fragments"] is None and row2["cracks_curve"] is None
    assert "snapshot_every" in row2["note"] and row2["metrics"]["ucs"] > 0


def _csv(path):
    import csv
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


TINY_UCS = """
[experiment]
name = "frag"
scenario = "ucs"
[parameters]
"sample.width" = 3.0
"sample.height" = 6.0
"sample.depth" = 3.0
"packing.min_radius" = 0.3
"packing.max_radius" = 0.6
"packing.max_insert_fails" = 300
"walls.speed" = 2.0
"walls.ramp_steps" = 200
"time.dt" = 2e-6
"time.steps" = 3000
"time.save_every" = 10
"bond.cohesion" = 20.0
[run]
checkpoint_every = 1000
snapshot_every = 500
"""


@pytest.mark.slow
def test_ucs_analysis_of_a_real_job_with_snapshots(tmp_path):
    from helpers import cli, series

    from engine.snapshots import SnapshotReader
    exp = tmp_path / "frag"
    exp.mkdir()
    (exp / "experiment.toml").write_text(TINY_UCS)
    root = tmp_path / "jobs"
    assert cli("submit", str(exp), "--scheduler", "none", root=root).returncode == 0
    r = cli("run", "job1", root=root)
    assert r.returncode == 0, r.stderr
    # a copy without snapshots: empty cells and a note, not a failure
    shutil.copytree(root / "job1", root / "job2")
    spec = (root / "job2" / "spec.json")
    spec.write_text(spec.read_text().replace('"job1"', '"job2"'))
    (root / "job2" / "snapshots.h5").unlink()
    r = cli("analyse", "frag", root=root)
    assert r.returncode == 0, r.stderr
    out = root / "analysis" / "frag"
    rows = {x["job_id"]: x for x in _csv(out / "results.csv")}
    assert rows["job2"]["n_fragments"] == "" and "snapshot_every" in rows["job2"]["note"]
    # independent check on the last snapshot: union-find over the intact bonds
    rd = SnapshotReader(root / "job1" / "snapshots.h5")
    assert rd.steps.tolist() == [0, 500, 1000, 1500, 2000, 2500, 3000]
    s = rd.snapshot(3000)
    parent = {int(i): int(i) for i in s["id"]}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b, k in zip(s["bond_id1"], s["bond_id2"], s["bond_broken"]):
        if k < 0:
            parent[find(int(a))] = find(int(b))
    roots = {}
    for i, m in zip(s["id"], s["mass"]):
        roots[find(int(i))] = roots.get(find(int(i)), 0.0) + float(m)
    r1 = rows["job1"]
    assert int(r1["n_fragments"]) == len(roots) > 1
    assert float(r1["largest_fragment_fraction"]) == pytest.approx(
        max(roots.values()) / sum(roots.values()), rel=1e-12)
    # the cracks against strain agree with the bond_count series at every saved step
    from dembatch.analysis.fracture import cracks_at, job_fracture
    fr, _ = job_fracture(root / "job1")
    steps, counts = series(root / "job1")["bond_count"]
    assert np.array_equal(cracks_at(fr.cracks, steps), counts[0, 0] - counts[:, 0])
    assert float(r1["bonds_broken_end"]) == pytest.approx(fr.cracks.n / fr.n_bonds, rel=1e-12)
    for f in ("cracks_strain.png", "jobs/job1/crack_map.png", "jobs/job1/fragment_sizes.png"):
        assert (out / f).read_bytes().startswith(b"\x89PNG"), f
    hist = _csv(out / "jobs" / "job1" / "fragments_history.csv")
    assert [int(h["step"]) for h in hist] == rd.steps.tolist()
    assert int(hist[-1]["n_fragments"]) == len(roots) and hist[0]["n_fragments"] == "1"
    assert int(hist[-1]["cracks"]) == fr.cracks.n
    frags = _csv(out / "jobs" / "job1" / "fragments.csv")
    assert sum(int(x["particles"]) for x in frags) == len(s["id"]) and len(frags) == len(roots)
    assert len(_csv(out / "jobs" / "job1" / "cracks.csv")) == fr.cracks.n
    assert (out / "jobs" / "job1" / "cracks.vtu").read_text().count("\n") > fr.cracks.n
    assert not (out / "jobs" / "job2").exists()


@pytest.mark.slow
def test_tools_on_snapshots_written_by_dembatch_esys(tmp_path):
    # the nrot_crush script run by `dembatch esys` (to step 800, where its trajectory still
    # agrees with ESyS's to the 6 digits the tools print): the same cracks as ESyS's tools
    # found on ESyS's own snapshots, and grainextract reads them
    from helpers import cli
    script = (DATA / "nrot_crush" / "script.py").read_text().replace("N = 2000", "N = 800")
    (tmp_path / "script.py").write_text(script)
    r = cli("esys", "script.py", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = cli("fracextract", "-i", "snap", "-o", "fe.txt", "-t", "0", "5", "200", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    theirs = [ln for ln in _esys("nrot_crush", "fe.txt").splitlines()
              if int(ln.split()[4]) <= 800]
    ours = (tmp_path / "fe.txt").read_text().splitlines()
    assert len(ours) == len(theirs) == 77
    a, b = _numbers("\n".join(ours)), _numbers("\n".join(theirs))
    assert np.array_equal(a[:, [4, 8, 9]], b[:, [4, 8, 9]])      # steps and ids
    assert np.allclose(a, b, rtol=2e-5, atol=2e-5)               # 6 printed digits
    r = cli("grainextract", "-i", "snap_t=800_0.txt", "-oc", "oc.txt", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    counts = _numbers((tmp_path / "oc.txt").read_text())
    assert counts[:, 1].sum() == 126
