"""ESyS-Particle 2.3.5's interaction field savers (engine/compat/fieldsavers.py, the fields in
engine/laws/fields.py and each law's file).

The recorded cases tests/data/esys_isavers/<case>/ hold an ESyS script and every file ESyS wrote
for it (esys_files.txt.gz: "=== <name>" then the file's text, for each file). The script runs
here through the compat layer and every file must be ESyS's byte for byte; the per-interaction
files of unbonded groups (RAW, RAW2, RAW_WITH_ID, RAW_WITH_POS_ID, DX) list their interactions in
the order of ESyS's neighbour search, which dembatch does not reproduce, so those compare as sets
of lines (the DX header exactly). Bond groups keep ESyS's order (the connections' order).
SUM files (%.10e) that are not byte-equal must agree to 1e-9 of each value (the Hertz laws'
pow(dn, 1.5) and unit vectors round differently from ESyS's in the 11th digit: hertzfric3d);
every other file is byte for byte.
"""
from __future__ import annotations

import gzip
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import run_esys_script

from dembatch.schedulers import mpiexec

HERE = Path(__file__).parent
CASES = sorted(p.parent.name for p in (HERE / "data" / "esys_isavers").glob("*/script.py"))
#: interaction groups of the cases that are bonded (their files keep ESyS's order)
BONDED = {"bonds", "bb"}


MPI_CASES = sorted(p.parent.name for p in
                   (HERE / "data" / "esys_isavers_mpi").glob("*/script.py"))


def esys_files(case: str, where: str = "esys_isavers") -> dict[str, str]:
    text = gzip.decompress((HERE / "data" / where / case /
                            "esys_files.txt.gz").read_bytes()).decode()
    out = {}
    for chunk in text.split("=== ")[1:]:
        name, _, body = chunk.partition("\n")
        out[name] = body
    return out


def _close(ours: str, theirs: str, rel: float = 1e-9) -> bool:
    a, b = ours.split(), theirs.split()
    if len(a) != len(b) or ours.count("\n") != theirs.count("\n"):
        return False
    x, y = np.array(a, float), np.array(b, float)
    return bool(np.all(np.abs(x - y) <= rel * np.maximum(np.abs(x), np.abs(y))))


def _same(name: str, ours: str, theirs: str) -> bool:
    if ours == theirs:
        return True
    if name.endswith(".txt"):
        return _close(ours, theirs)
    if name.split("_")[0] in BONDED:
        return False
    a, b = ours.splitlines(), theirs.splitlines()
    head = 10 if name.endswith(".dx") else 0
    return a[:head] == b[:head] and sorted(a[head:]) == sorted(b[head:])


@pytest.mark.parametrize("case", CASES)      # all nine together: ~4 s
def test_interaction_savers_match_esys(case, tmp_path):
    run_esys_script(HERE / "data" / "esys_isavers" / case / "script.py", tmp_path)
    want = esys_files(case)
    got = {p.name for p in tmp_path.iterdir()}
    assert got == set(want), (sorted(got - set(want))[:5], sorted(set(want) - got)[:5])
    bad = [n for n, body in sorted(want.items())
           if not _same(n, (tmp_path / n).read_text(), body)]
    assert not bad, f"{len(bad)} of {len(want)} files differ from ESyS's, e.g. {bad[:5]}"


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("case", MPI_CASES)
def test_interaction_savers_on_two_ranks_match_esys_on_two_workers(case, tmp_path):
    """tests/data/esys_isavers_mpi: the script on two workers; ESyS's files gathered from its
    two workers, ours from two ranks (measured: byte for byte, in the same order)."""
    script = HERE / "data" / "esys_isavers_mpi" / case / "script.py"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    env["PYTHONPATH"] = os.pathsep.join([str(HERE.parent)] + sys.path)
    code = "import sys; from dembatch.cli import main; sys.argv[0] = 'dembatch'; main()"
    r = subprocess.run([mpiexec(), "-n", "2", sys.executable, "-c", code, "esys", str(script)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    want = esys_files(case, "esys_isavers_mpi")
    bad = [n for n, body in sorted(want.items())
           if not (tmp_path / n).exists() or not _same(n, (tmp_path / n).read_text(), body)]
    assert not bad, f"{len(bad)} of {len(want)} files differ from ESyS's, e.g. {bad[:5]}"


def _run(steps, out, ranks=1):
    cmd = [sys.executable, str(HERE / "isaver_models.py"), "isavers", str(steps), str(out)]
    if ranks > 1:
        cmd = [mpiexec(), "-n", str(ranks)] + cmd
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    env["PYTHONPATH"] = os.pathsep.join([str(HERE.parent)] + sys.path)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return dict(np.load(out))


@pytest.mark.mpi
@pytest.mark.slow
def test_interaction_fields_on_two_ranks(tmp_path):
    """Summed fields (each interaction once over the ranks) and gathered per-interaction records
    agree between one process and two ranks."""
    one = _run(300, tmp_path / "one.npz")
    two = _run(300, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    for name in ("nbonds", "epot", "touching", "fric_epot", "fric_force", "bond_strain",
                 "fric_slipping_tagged"):
        a, b = one["series_" + name], two["series_" + name]
        scale = max(np.abs(a).max(), 1e-300)
        assert np.abs(a - b).max() <= 1e-9 * scale, name
    for name in ("bond_force_raw", "fric_slipping_raw"):
        a, b = one["series_" + name], two["series_" + name]
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        ok = ~np.isnan(a)
        assert np.isfinite(a).sum() > 100, name
        assert np.abs(a[ok] - b[ok]).max() <= 1e-9 * np.abs(a[ok]).max(), name


# ------------------------------------------------------------------ one-line errors
def _model():
    from engine.compat import lsm
    from engine.compat.vec import BoundingBox, Vec3
    sim = lsm.LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])
    sim.initNeighbourSearch(particleType="NRotSphere", gridSpacing=2.5, verletDist=0.3)
    sim.setTimeStepSize(0.001)
    sim.setSpatialDomain(BoundingBox(Vec3(-5, -5, -5), Vec3(5, 5, 5)))
    for i, x in enumerate((-1.0, 0.95)):
        sim.createParticle(lsm.NRotSphere(id=i, posn=Vec3(x, 0, 0), radius=1.0, mass=1.0))
    sim.createInteractionGroup(lsm.NRotElasticPrms(name="el", normalK=1000.0))
    sim.createInteractionGroup(lsm.NRotFrictionPrms(name="fr", normalK=1000.0, dynamicMu=0.5,
                                                    shearK=100.0))
    return lsm, sim


@pytest.mark.parametrize("make, words", [
    (lambda m: m.InteractionScalarFieldSaverPrms("el", "slipping", "f", "SUM", 0, 10, 1),
     ("no scalar field 'slipping'", "count, potential_energy")),
    (lambda m: m.InteractionScalarFieldSaverPrms("el", "count", "f", "MAX", 0, 10, 1),
     ("fileFormat 'MAX'", "SUM, RAW")),
    (lambda m: m.InteractionScalarFieldSaverPrms("nope", "count", "f", "SUM", 0, 10, 1),
     ("no interaction group named 'nope'",)),
    (lambda m: m.InteractionVectorFieldSaverPrms("el", "force", "f", "RAW", 0, 10, 1),
     ("fileFormat 'RAW'", "writes nothing")),
    (lambda m: m.InteractionVectorFieldSaverPrms("el", "normal_force", "f", "SUM", 0, 10, 1),
     ("no vector field 'normal_force'", "force")),
    (lambda m: m.CheckedInteractionScalarFieldSaverPrms("el", "f_fric", "f", "SUM", 0, 10, 1),
     ("no checked scalar field 'f_fric'", "none")),
    (lambda m: m.CheckedInteractionScalarFieldSaverPrms("fr", "f_fric", "f", "RAW_WITH_POS_ID",
                                                        0, 10, 1), ("RAW_WITH_POS_ID",)),
    (lambda m: m.CheckedInteractionVectorFieldSaverPrms("fr", "force", "f", "SUM", 0, 10, 1),
     ("no checked vector interaction fields",)),
])
def test_bad_interaction_savers_fail_in_one_line(make, words, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    lsm, sim = _model()
    with pytest.raises(ValueError) as e:
        sim.createFieldSaver(make(lsm))
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_wall_damping_and_body_groups_have_no_interaction_fields(tmp_path, monkeypatch):
    """ESyS 2.3.5 refuses interaction savers of wall, mesh, damping and body-force groups ("No
    interaction named ... has been created in this model", measured): a one-line error."""
    monkeypatch.chdir(tmp_path)
    lsm, sim = _model()
    from engine.compat.vec import Vec3
    sim.createWall(name="w", posn=Vec3(0, -1.5, 0), normal=Vec3(0, 1, 0))
    sim.createInteractionGroup(lsm.NRotElasticWallPrms(name="wel", wallName="w", normalK=1e3))
    sim.createInteractionGroup(lsm.LinDampingPrms(name="damp", viscosity=0.1, maxIterations=50))
    sim.createInteractionGroup(lsm.GravityPrms(name="g", acceleration=Vec3(0, -9.81, 0)))
    for grp in ("wel", "damp", "g"):
        with pytest.raises(ValueError) as e:
            sim.createFieldSaver(lsm.InteractionScalarFieldSaverPrms(grp, "count", "f", "SUM",
                                                                     0, 10, 1))
        assert "\n" not in str(e.value) and "only for particle-pair and bond" in str(e.value)


def test_tagged_interaction_saver_needs_tag_and_mask():
    from engine.compat import lsm
    with pytest.raises(TypeError):
        lsm.TaggedInteractionScalarFieldSaverPrms("fr", "count", "f", "SUM", 0, 10, 1)
    with pytest.raises(ValueError, match="tag must be an integer"):
        lsm.TaggedInteractionScalarFieldSaverPrms("fr", "count", "f", "SUM", 0, 10, 1, "a", 1)


def test_every_declared_field_is_vectorised_over_a_group():
    """Each field of each law with declared fields evaluates over a group with contacts and
    gives one finite value per interaction (the spec-dict interface the jobs layer records)."""
    from engine.savers import field_names, make_quantity, quantity_width
    lsm, sim = _model()
    eng = sim._engine()
    eng.start()
    eng.step_once()
    for g in ("el", "fr"):
        group = eng.group(g)
        for kind, spec_kind in (("scalar", "interaction_scalar"),
                                ("checked", "interaction_checked"),
                                ("vector", "interaction_vector")):
            for f in field_names(group, kind):
                total = make_quantity({"kind": spec_kind, "group": g, "field": f})(eng)
                width = quantity_width(eng, {"kind": spec_kind, "group": g, "field": f})
                assert np.size(total) == width and np.all(np.isfinite(total)), (g, f)
                rec = make_quantity({"kind": "interaction_raw", "group": g, "field": f,
                                     "value": kind})(eng)
                assert rec["id1"].shape[0] == rec["value"].shape[0] <= 1


def test_a_checkpoint_with_a_narrower_history_fails_in_one_line(tmp_path):
    """Checkpoints of an engine whose friction law kept only F_s (3 columns) cannot continue."""
    import h5py

    from engine.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
    _, sim = _model()
    eng = sim._engine()
    eng.start()
    eng.step_once()
    path = tmp_path / "ck.h5"
    save_checkpoint(eng, path)
    with h5py.File(path, "r+") as f:
        for k in f["groups"]:
            g = f["groups"][k]
            if "history" in g and '"fr"' in g.attrs["prms"]:
                old = g["history"][()][:, :3]
                del g["history"]
                g.create_dataset("history", data=old)
    with pytest.raises(CheckpointError, match="per-pair history of 3 columns") as e:
        load_checkpoint(path)
    assert "\n" not in str(e.value)
