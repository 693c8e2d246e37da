"""The law registry (engine/laws/registry.py): every place that needs to know the laws reads it,
so a law that dembatch does not ship — tests/plugin_law.py, one file with one ``@law`` line —
runs serially, through a checkpoint in a new process, on two MPI ranks, and from an ESyS
script, with nothing else edited."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import plugin_law
import pytest

from engine.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from engine.laws import LAWS, law, law_of

HERE = Path(__file__).parent
FIELDS = ("id", "pos", "vel", "force", "pos_rebuild")


def test_every_shipped_law_is_registered_once_with_its_esys_name():
    import engine
    import engine.compat.lsm as lsm
    for name, rec in LAWS.items():
        assert rec.name == name == rec.prms.__name__
        assert getattr(engine, name, rec.prms) is rec.prms
        assert name not in lsm.UNSUPPORTED_NAMES
    for name in ("NRotElasticPrms", "NRotFrictionPrms", "FrictionPrms", "RotFrictionPrms",
                 "RotElasticPrms", "NRotBondPrms", "BrittleBeamPrms", "NRotElasticWallPrms",
                 "NRotBondedWallPrms", "NRotElasticTriMeshPrms", "GravityPrms",
                 "LinDampingPrms", "RotDampingPrms"):
        assert name in LAWS and hasattr(lsm, name)
    assert LAWS["NRotFrictionPrms"].history[:3] == ("shear_force_x", "shear_force_y",
                                                    "shear_force_z")
    assert LAWS["RotFrictionPrms"].rotational_only and LAWS["RotDampingPrms"].single


def test_the_worked_example_of_docs_extending_is_this_law():
    """docs/extending.md shows tests/plugin_law.py's kernel and record as they are."""
    import re
    doc = (HERE.parent / "docs" / "extending.md").read_text(encoding="utf-8")
    section = doc.split("## Add an interaction law\n", 1)[1].split("\n## ", 1)[0]
    (block,) = re.findall(r"^```python\n(.*?)^```$", section, flags=re.M | re.S)
    assert "@law(" in block and block in Path(plugin_law.__file__).read_text(encoding="utf-8")


def test_registration_is_checked():
    with pytest.raises(ValueError, match="category"):
        law("pairs")
    with pytest.raises(ValueError, match="wall law must say"):
        law("wall")
    with pytest.raises(ValueError, match="unsupported interaction parameters object"):
        law_of(object())


def _run(sim, steps):
    rows = {}
    for s in sim.savers:
        s.sink = _Rows(rows.setdefault(s.name, []))
    sim.run(steps)
    return rows


class _Rows:
    def __init__(self, rows):
        self.rows = rows

    def write(self, step, value):
        self.rows.append((step, float(np.atleast_1d(value)[0])))


def test_plugin_law_runs_serially():
    sim = plugin_law.build()
    rows = _run(sim, 1500)
    g = sim.group("contacts")
    assert law_of(g.prms).history == ("delta_max",)
    assert g.history.shape == (g.pi.shape[0], 1)
    touching = np.array([v for _, v in rows["touching"]])
    assert touching[-1] > 2 * sim.particles.n                        # a packed heap
    # every touching pair remembers its largest overlap; pairs apart have none
    p = sim.particles
    d = np.linalg.norm(p.pos[g.pi] - p.pos[g.pj], axis=1)
    overlap = p.rad[g.pi] + p.rad[g.pj] - d
    assert np.all(g.history[overlap > 0, 0] >= overlap[overlap > 0] - 1e-3)
    assert np.all(g.history[overlap < -1e-3, 0] == 0)
    assert p.pos[:, 1].min() > 0.0                                    # held up by the floor
    ekin = np.array([v for _, v in rows["ekin"]])
    assert ekin[-1] < 0.05 * ekin.max()                               # contacts dissipate


def test_plugin_law_resumes_bit_for_bit_in_a_new_process(tmp_path):
    sim = plugin_law.build()
    sim.run(700)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(600)
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np, plugin_law\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(600)\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {FIELDS!r}}}, "
            f"age=s.group('contacts').history)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), *sys.path]))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in FIELDS:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f
    assert np.array_equal(got["age"], sim.group("contacts").history)


def test_checkpoint_of_an_unknown_law_is_a_one_line_error(tmp_path):
    sim = plugin_law.build()
    sim.run(5)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    saved = LAWS.pop("WaltonBraunPrms")
    try:
        with pytest.raises(CheckpointError, match="unknown interaction law 'WaltonBraunPrms'"):
            load_checkpoint(ckpt)
    finally:
        LAWS["WaltonBraunPrms"] = saved


def test_plugin_law_from_an_esys_script(tmp_path):
    script = tmp_path / "walton_braun.py"
    script.write_text(
        "from esys.lsm import *\n"
        "from esys.lsm.util import Vec3, BoundingBox\n"
        "from plugin_law import WaltonBraunPrms\n"
        "sim = LsmMpi(numWorkerProcesses=1, mpiDimList=[1, 1, 1])\n"
        "sim.initNeighbourSearch(particleType='NRotSphere', gridSpacing=2.5, verletDist=0.1)\n"
        "sim.setNumTimeSteps(300)\n"
        "sim.setTimeStepSize(1e-3)\n"
        "sim.setSpatialDomain(BoundingBox(Vec3(-5, -5, -5), Vec3(5, 5, 5)))\n"
        "sim.createParticle(NRotSphere(id=0, posn=Vec3(-0.9, 0, 0), radius=1.0))\n"
        "p = NRotSphere(id=1, posn=Vec3(0.9, 0, 0), radius=1.0)\n"
        "p.setLinearVelocity(Vec3(-0.1, 0, 0))\n"
        "sim.createParticle(p)\n"
        "sim.createInteractionGroup(WaltonBraunPrms('contacts', 100.0, 400.0))\n"
        "sim.run()\n"
        "print('x1 %.6f' % sim.getParticleList()[1].getPosn()[0])\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), *sys.path]))
    r = subprocess.run([sys.executable, "-m", "dembatch.cli", "esys", str(script)],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout.split()[-1]) > 0.9          # pushed apart by the contact


@pytest.mark.mpi
@pytest.mark.slow
def test_plugin_law_on_two_ranks(tmp_path):
    from test_parallel import rel, run
    # 500 steps: the grains have landed (at 600, chaos has grown a 1e-14 difference to 1e-9)
    one = run("plugin_walton_braun", 500, tmp_path / "one.npz")
    two = run("plugin_walton_braun", 500, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    assert rel(one, two, "pos") < 1e-9 and rel(one, two, "vel") < 1e-9
    assert np.array_equal(one["series_touching"], two["series_touching"])
