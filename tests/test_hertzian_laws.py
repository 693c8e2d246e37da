"""ESyS 2.3.5's Hertzian pair laws (engine/laws/hertzian_*.py, hertz_mindlin.py) beyond the
ESyS agreement cases (tests/data/esys/j_hertz*): serially in a packed heap of spinning
RotSpheres, through a checkpoint resumed in a new process (bit for bit), and on two MPI ranks
(tests/hertz_models.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import hertz_models
import numpy as np
import pytest
from helpers import rel_dev as _rel
from helpers import run_model

from engine.checkpoint import save_checkpoint
from engine.laws import law_of

HERE = Path(__file__).parent
FIELDS = ("id", "pos", "vel", "angvel", "force", "pos_rebuild")
LAWS = sorted(hertz_models.LAWS)


def _series(sim):
    rows = {}
    for s in sim.savers:
        s.sink = _Rows(rows.setdefault(s.name, []))
    return rows


class _Rows:
    def __init__(self, rows):
        self.rows = rows

    def write(self, step, value):
        self.rows.append(float(np.atleast_1d(value)[0]))


@pytest.mark.parametrize("law", LAWS)
def test_hertzian_law_holds_a_heap(law):
    sim = hertz_models.build(law)
    rows = _series(sim)
    sim.run(1500)
    p = sim.particles
    assert p.pos[:, 1].min() > 0.0                                   # held up by the floor
    g = sim.group("contacts")
    d = np.linalg.norm(p.pos[g.pi] - p.pos[g.pj], axis=1)
    overlap = p.rad[g.pi] + p.rad[g.pj] - d
    assert (overlap > 0).sum() > p.n // 2                            # a settled heap
    assert overlap.max() < 0.2 * p.rad.min()                         # and a stiff one
    ekin = np.array(rows["ekin"])
    if "Visco" in law:              # the visco-elastic laws dissipate (the spins stay: no torque)
        assert ekin[-1] < 0.25 * ekin.max()
    if law_of(g.prms).history:
        # touching pairs carry a (shear) force within the Coulomb limit; pairs apart carry none
        fs = np.linalg.norm(g.history[:, :3], axis=1)
        assert fs[overlap > 0].max() > 0
        # (one step of motion aside; the contact point columns stay, as in ESyS)
        assert np.all(g.history[overlap < -1e-3][:, :3] == 0)


def test_hertzian_parameters_are_checked():
    from engine import HertzianElasticPrms, HertzianViscoElasticFrictionPrms
    with pytest.raises(ValueError, match="nu must be in"):
        HertzianElasticPrms("h", 1e4, 0.5)
    with pytest.raises(ValueError, match="E must be > 0"):
        HertzianElasticPrms("h", 0.0, 0.3)
    with pytest.raises(ValueError, match="dynamicMu must be >= 0"):
        HertzianViscoElasticFrictionPrms("h", 0.01, 1e4, 0.3, -1.0, 100.0)


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_hertzian_law_resumes_bit_for_bit_in_a_new_process(law, tmp_path):
    sim = hertz_models.build(law)
    sim.run(400)
    ckpt = tmp_path / "c.h5"
    save_checkpoint(sim, ckpt)
    sim.run(400)
    out = tmp_path / "resumed.npz"
    code = (f"import numpy as np\n"
            f"from engine.checkpoint import load_checkpoint\n"
            f"s = load_checkpoint({str(ckpt)!r}); s.run(400)\n"
            f"np.savez({str(out)!r}, **{{f: getattr(s.particles, f) for f in {FIELDS!r}}}, "
            f"hist=s.group('contacts').history)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)), timeout=300)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    for f in FIELDS:
        assert np.array_equal(got[f], getattr(sim.particles, f)), f
    assert np.array_equal(got["hist"], sim.group("contacts").history)


def _run(model, steps, out, ranks=1):
    return run_model(HERE / "hertz_models.py", model, steps, out, ranks)



@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_hertzian_law_on_two_ranks(law, tmp_path):
    one = _run("hertz-" + law, 800, tmp_path / "one.npz")
    two = _run("hertz-" + law, 800, tmp_path / "two.npz", 2)
    assert int(two["ranks"]) == 2
    assert np.array_equal(one["id"], two["id"])
    for f in ("pos", "vel", "angvel"):
        assert _rel(one, two, f) < 1e-9, f
    assert np.array_equal(one["series_count"], two["series_count"])
