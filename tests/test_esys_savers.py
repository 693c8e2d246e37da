"""ESyS-Particle 2.3.5's particle, wall, triangle and triggered field savers, byte for byte.

Each case of tests/data/esys_savers/ is an ESyS script run through the compat layer; every file
it writes must equal, byte for byte, the one ESyS wrote (esys_files.txt.gz, recorded with
tests/data/esys_savers/record.py), and no other file may appear. Byte equality is the test even
where ESyS prints 6 significant digits (%g): the engine follows ESyS to round-off, so a value
could only print differently if it sat within ~1e-16 of a rounding boundary. The one exception
is a sum that cancels to round-off (a case's numeric.txt names such files and why): those are
compared number by number, to 1e-9 of the file's largest magnitude. What the scripts print
(the trigger messages) must match too.
"""
from __future__ import annotations

import gzip
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import run_esys_script

DATA = Path(__file__).parent / "data" / "esys_savers"
CASES = sorted(p.name for p in DATA.iterdir() if (p / "script.py").exists())


def _bundle(case: str) -> dict[str, bytes]:
    data = gzip.decompress((DATA / case / "esys_files.txt.gz").read_bytes())
    files, k = {}, 0
    while k < len(data):
        end = data.index(b"\n", k)
        tag, name, size = data[k:end].split(b" ")
        assert tag == b"==="
        files[name.decode()] = data[end + 1:end + 1 + int(size)]
        k = end + 1 + int(size)
    return files


def _written(d: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in d.iterdir()
            if f.suffix not in (".msh", ".py") and f.name != "numeric.txt"}


def _numeric(case: str) -> set[str]:
    """The files of a case compared number by number (numeric.txt: name and reason a line)."""
    f = DATA / case / "numeric.txt"
    if not f.exists():
        return set()
    return {ln.split()[0] for ln in f.read_text().splitlines() if ln.strip() and ln[0] != "#"}


def _close(ref: bytes, ours: bytes) -> bool:
    """The same words, and numbers within 1e-9 of the file's largest magnitude."""
    a, b = ref.decode().split("\n"), ours.decode().split("\n")
    if len(a) != len(b):
        return False
    nums = []
    for la, lb in zip(a, b):
        ta, tb = la.split(" "), lb.split(" ")
        if len(ta) != len(tb):
            return False
        for x, y in zip(ta, tb):
            if x != y:
                try:
                    nums.append((float(x), float(y)))
                except ValueError:
                    return False
    scale = max([abs(float(t)) for t in ref.decode().split() if t.lstrip("-")[:1].isdigit()],
                default=0.0)
    return all(abs(x - y) <= 1e-9 * scale for x, y in nums)


def _same_files(ref: dict[str, bytes], ours: dict[str, bytes], case: str) -> None:
    assert sorted(ours) == sorted(ref), (
        f"{case}: missing {sorted(set(ref) - set(ours))}, extra {sorted(set(ours) - set(ref))}")
    numeric = _numeric(case.split()[0])
    for name in sorted(ref):
        same = _close(ref[name], ours[name]) if name in numeric else ours[name] == ref[name]
        assert same, (
            f"{case}/{name} differs from ESyS's:\n--- ESyS\n{ref[name][:600].decode()}\n"
            f"--- dembatch\n{ours[name][:600].decode()}")


def test_cases_are_there():
    assert {"nrot_3d", "rot_2d", "trigger", "trimesh"} <= set(CASES)


@pytest.mark.parametrize("case", [c for c in CASES if c != "trigger"])
def test_saver_files_are_esys_files(case, tmp_path):
    out = run_esys_script(DATA / case / "script.py", tmp_path)
    _same_files(_bundle(case), _written(tmp_path), case)
    assert out == gzip.decompress((DATA / case / "esys_stdout.txt.gz").read_bytes()).decode()


def test_triggered_saver_files_are_esys_files(tmp_path):
    """MaxTriggerPrms: 290 files over several triggers, and the trigger messages."""
    out = run_esys_script(DATA / "trigger" / "script.py", tmp_path)
    _same_files(_bundle("trigger"), _written(tmp_path), "trigger")
    assert out == gzip.decompress((DATA / "trigger" / "esys_stdout.txt.gz").read_bytes()).decode()


@pytest.mark.mpi
@pytest.mark.slow
def test_gathered_fields_on_two_ranks(mpiexec, tmp_path):
    """nrot_3d on 2 ranks (the box split in x, particles on both sides): the per-particle
    files are gathered in id order and written once, by the root, as ESyS wrote them (ESyS
    wrote the same files with 1 and 2 workers)."""
    shutil.copy(DATA / "nrot_3d" / "script.py", tmp_path)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    r = subprocess.run([mpiexec, "-n", "2", sys.executable, "-m", "dembatch.cli", "esys",
                        "script.py"], cwd=tmp_path, env=dict(env, NW="2"), capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    _same_files(_bundle("nrot_3d"), _written(tmp_path), "nrot_3d on 2 ranks")


# ---------------------------------------------------------------------------- one-line errors
HEAD = """from esys.lsm import *
from esys.lsm.util import Vec3, BoundingBox
sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1,1,1])
sim.initNeighbourSearch(particleType="{ptype}", gridSpacing=2.5, verletDist=0.2)
sim.setNumTimeSteps(10)
sim.setTimeStepSize(0.001)
sim.setSpatialDomain(BoundingBox(Vec3(-10,-10,-10), Vec3(10,10,10)))
sim.createParticle({ptype}(id=0, posn=Vec3(0,0,0), radius=0.5, mass=1.0))
"""

CFS = "sim.createFieldSaver"
ARGS = '"f", "SUM", 0, 10, 1'

BAD = [
    ("NRotSphere", f'{CFS}(ParticleScalarFieldSaverPrms("e_kin_rot", {ARGS}))',
     "ParticleScalarFieldSaverPrms: fieldName 'e_kin_rot' is not a scalar field of NRotSphere"),
    ("RotSphere", f'{CFS}(ParticleScalarFieldSaverPrms("speed", {ARGS}))',
     "fieldName 'speed' is not a scalar field of RotSphere particles; valid: id, tag, radius"),
    ("NRotSphere", f'{CFS}(ParticleVectorFieldSaverPrms("position", "f", "RAW", 0, 10, 1))',
     "ParticleVectorFieldSaverPrms: fileFormat 'RAW' is not supported (ESyS 2.3.5 writes "
     "nothing for it here); valid: SUM, MAX, RAW_SERIES, RAW2, RAW_WITH_ID, DX"),
    ("NRotSphere",
     f'{CFS}(TaggedParticleScalarFieldSaverPrms("v_abs", "f", "CSV", 0, 10, 1, 1, 1))',
     "TaggedParticleScalarFieldSaverPrms: fileFormat 'CSV' is not supported; valid: SUM, MAX"),
    ("NRotSphere",
     f'{CFS}(MaxTriggerPrms(1.0, 0.5, 2, 1), ParticleScalarFieldSaverPrms("v_abs", {ARGS}))',
     "createFieldSaver(MaxTriggerPrms, prms) needs ParticleVectorFieldSaverPrms or "
     "TaggedParticleVectorFieldSaverPrms, got ParticleScalarFieldSaverPrms"),
    ("NRotSphere",
     f'{CFS}(MaxTriggerPrms(1.0, 0.5, 0, 1), ParticleVectorFieldSaverPrms("velocity", {ARGS}))',
     "MaxTriggerPrms: buffer_size must be >= 1, got 0"),
    ("NRotSphere", 'sim.addVectorTriangleSaveField(TriangleVectorFieldSaverPrms("floor", '
                   '"force", "f", "RAW", 0, 10, 1))',
     "TriangleVectorFieldSaverPrms: meshName 'floor' is not a triangle mesh (meshes: none)"),
    ("NRotSphere", f'{CFS}(TriangleScalarFieldSaverPrms("floor", "pressure", "f", "RAW", 0, 10, '
                   f'1))',
     "createFieldSaver does not take TriangleScalarFieldSaverPrms (as in ESyS): use "
     "LsmMpi.addScalarTriangleSaveField(prms)"),
    ("NRotSphere", f'{CFS}(ParticleVectorFieldSaverPrms("force", "f", "SUM", 0, 10, 1.5))',
     "ParticleVectorFieldSaverPrms: timeStepIncr must be an integer, got 1.5"),
]


@pytest.mark.parametrize("ptype, line, message", BAD, ids=range(len(BAD)))
def test_bad_saver_is_one_line_error(ptype, line, message, tmp_path):
    script = tmp_path / "script.py"
    script.write_text(HEAD.format(ptype=ptype) + line + "\n")
    with pytest.raises(ValueError) as exc:
        run_esys_script(script, tmp_path)
    text = str(exc.value)
    assert message in text and "\n" not in text


# ---------------------------------------------------------------------------- the spec kinds
def test_spec_kinds_give_the_fields():
    """The engine's spec kinds (engine/savers.py) on a small RotSphere simulation."""
    from engine.domain import Domain
    from engine.savers import make_quantity, quantity_width
    from engine.simulation import Simulation

    sim = Simulation(Domain((-10.0, -10.0, -10.0), (10.0, 10.0, 10.0)), 2.5, 0.2, 0.001,
                     "RotSphere")
    sim.add_particles(pos=[[1, 0, 0], [0, 1, 0], [0, 0, 1]], rad=[0.5, 0.6, 0.7],
                      mass=[1.0, 2.0, 3.0], ids=[5, 2, 9], tags=[1, 2, 3],
                      vel=[[1, 0, 0], [0, 2, 0], [0, 0, 3]], angvel=[[0, 0, 1]] * 3)
    sim.start()

    def q(**spec):
        return make_quantity(spec)(sim)

    assert q(kind="particle_scalar", field="id", reduce="none").tolist() == [2, 5, 9]
    assert q(kind="particle_scalar", field="v_abs", reduce="max") == 3.0
    assert q(kind="particle_scalar", field="e_kin_linear", tag=1, mask=1) == 0.5 + 13.5
    assert q(kind="particle_vector", field="velocity").tolist() == [1, 2, 3]
    assert q(kind="particle_vector", field="velocity", reduce="max").tolist() == [0, 0, 3]
    assert q(kind="particle_vector", field="position", reduce="none", tag=2,
             mask=2).tolist() == [0, 1, 0, 0, 0, 1]
    assert quantity_width(sim, {"kind": "particle_vector", "field": "force",
                                "reduce": "none"}) == 9
    assert quantity_width(sim, {"kind": "particle_scalar", "field": "radius", "tag": 3}) == 1
    with pytest.raises(ValueError, match="reduce must be one of sum, max, none"):
        make_quantity({"kind": "particle_scalar", "field": "id", "reduce": "mean"})
    with pytest.raises(ValueError, match="not a vector field"):
        make_quantity({"kind": "particle_vector", "field": "spin"})
