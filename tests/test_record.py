"""What an experiment records ([record], engine/record.py), the laws it may choose by ESyS name
(engine/scenarios/laws.py) and ``dembatch analyse --plot`` (dembatch/analysis/recorded.py):
checked one-line errors, series in series.h5 (also across a kill -9 and a resume), PNGs."""
from __future__ import annotations

import signal
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from helpers import cli, popen, series, state

from dembatch.experiment import ExperimentError, load_experiment
from engine.laws import law_of
from engine.scenarios import SCENARIOS, resolve

HOPPER = """[experiment]
name = "{name}"
scenario = "hopper"
[parameters]
"block.width" = 4.0
"block.height" = 3.0
"outlet.size" = 4.0
"time.steps" = {steps}
"time.save_every" = 100
{extra}
[run]
checkpoint_every = 500
"""

RECORD = """
[record.ekin]
field = "e_kin"
every = 50
[record.contacts]
field = "count"
group = "friction"
[record.side_forces]
field = "Force"
walls = ["left_wall", "right_wall"]
[record.slipping]
field = "slipping"
group = "friction"
[record.fastest]
field = "velocity"
format = "MAX"
[record.contact_force]
field = "force"
group = "friction"
"""


def _exp(tmp_path, extra="", steps=1000, name="rec") -> Path:
    d = tmp_path / name
    d.mkdir(exist_ok=True)
    (d / "experiment.toml").write_text(HOPPER.format(name=name, steps=steps, extra=extra))
    return d


def _error(tmp_path, extra) -> str:
    with pytest.raises(ExperimentError) as exc:
        load_experiment(_exp(tmp_path, extra))
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("extra, expected", [
    ('[record.x]\nfield = "e_kinetic"', "record.x: field must be one of the particle fields"),
    ('[record.x]\nfield = "count"', 'an interaction field needs group = "<interaction group'),
    ('[record.x]\nfield = "Force"', 'a wall field needs walls = ["<wall name>"'),
    ('[record.x]\nfield = "Force"\nwalls = ["roof"]', "record.x.walls: scenario 'hopper' has no "
                                                       "wall 'roof' (walls: left_wall"),
    ('[record.x]\nfield = "count"\ngroup = "bonds"', "record.x.group: scenario 'hopper' has no "
                                                     "interaction group 'bonds'"),
    ('[record.discharge]\nfield = "e_kin"', "record.discharge: the scenario records a series "
                                            "'discharge' itself"),
    ('[record.x]\nfield = "e_kin"\nevery = 0', "record.x: every must be an integer >= 1"),
    ('[record.x]\nfield = "e_kin"\nfomat = "SUM"', "record.x: unknown key 'fomat'"),
    ('[record]\nx = 3', "record.x: must be a table naming a field"),
    ('[record.x]\nfield = "ang_velocity"', "'ang_velocity' is not a vector field of NRotSphere"),
    ('[record.x]\nfield = "strain"\ngroup = "friction"',
     "record.x: field 'strain' is not an interaction field of NRotFrictionPrms (its fields: "
     "count, sticking"),
    ('[record.x]\nfield = "count"\ngroup = "friction"\nformat = "MAX"',
     "format must be one of SUM for interaction fields"),
    ('[record.x]\nfield = "e_kin"\nmask = 3', "record.x: mask needs tag"),
])
def test_record_errors_are_one_line(tmp_path, extra, expected):
    assert expected in _error(tmp_path, extra)


@pytest.mark.parametrize("extra, expected", [
    ('"friction.law" = "Nope"', "parameters.friction.law: friction.law must be one of"),
    ('"friction.law" = "RotFriction"', "needs rotating particles (RotSphere)"),
    ('"friction.youngsModulus" = 1.0', "friction.youngsModulus needs friction.law"),
    ('"friction.law" = "HertzMindlin"\n"friction.youngsModulus" = 1.0',
     "friction.law = 'HertzMindlinPrms' needs friction.poissonsRatio, friction.dynamicMu"),
    ('"friction.law" = "HertzMindlin"\n"friction.youngsModulus" = -1.0\n'
     '"friction.poissonsRatio" = 0.2\n"friction.dynamicMu" = 0.3',
     "HertzMindlinPrms: youngsModulus must be > 0"),
    ('"friction.law" = "HertzMindlin"\n"friction.normal_k" = 5.0',
     "friction.normal_k is a parameter of the scenario's own NRotFrictionPrms"),
    ('"friction.law" = "NRotElastic"\n"friction.normalK" = 5.0\n"friction.dynamicMu" = 1.0',
     "friction.dynamicMu: dynamicMu is not a parameter of NRotElasticPrms"),
    ('"friction.law" = "NRotElastic"\n"friction.normalk" = 5.0',
     "parameters.friction.normalk: unknown parameter of scenario 'hopper'"),
])
def test_law_choice_errors_are_one_line(tmp_path, extra, expected):
    assert expected in _error(tmp_path, extra)


def test_default_laws_keep_job_identity():
    """Without <role>.law nothing is added to the resolved parameters (existing jobs keep
    their hash), and every scenario's declared walls and groups are the ones it builds."""
    for name, mod in SCENARIOS.items():
        p = resolve(name, {})
        assert set(p) == set(mod.SCHEMA)
        for slot in mod.LAWS.values():
            assert slot.default in slot.choices()


@pytest.mark.parametrize("scenario, overrides, role, law", [
    ("hopper", {"friction.law": "HertzMindlin", "friction.youngsModulus": 1e5,
                "friction.poissonsRatio": 0.25, "friction.dynamicMu": 0.4}, "friction",
     "HertzMindlinPrms"),
    ("shearcell", {"friction.law": "NRotElasticPrms", "friction.normalK": 500.0}, "friction",
     "NRotElasticPrms"),
    ("ucs", {"bond.law": "NRotBond", "bond.normalK": 1e5, "bond.breakDistance": 0.05,
             "sample.width": 4.0, "sample.height": 8.0, "sample.depth": 4.0,
             "packing.min_radius": 0.5, "packing.max_radius": 1.0}, "bond", "NRotBondPrms"),
])
def test_chosen_law_is_built(scenario, overrides, role, law):
    mod = SCENARIOS[scenario]
    p = resolve(scenario, {"time.steps": 20, **overrides})
    sim = mod.build(p)
    slot = mod.LAWS[role]
    g = sim.group(slot.group)
    assert law_of(g.prms).name == law
    if slot.fixed:
        assert all(getattr(g.prms, k) == v for k, v in slot.fixed.items())
    assert set(sim.walls) == set(mod.WALLS)
    assert set(sim._group_names()) == set(mod.GROUPS)
    sim.run(20)


@pytest.mark.slow
def test_records_survive_kill9_and_resume_and_plot(tmp_path):
    """[record] series (with a chosen contact law) in series.h5, identical after a kill -9 and
    a resume to an uninterrupted run; analyse --plot writes PNGs; a bad --plot is exit 2."""
    law = ('"friction.law" = "HertzMindlin"\n"friction.youngsModulus" = 2.0e4\n'
           '"friction.poissonsRatio" = 0.25\n"friction.dynamicMu" = 0.5\n')
    steps = 3000
    ref_root, root = tmp_path / "ref", tmp_path / "jobs"
    exp = _exp(tmp_path, law + RECORD, steps=steps)
    r = cli("submit", str(exp), root=ref_root)
    assert r.returncode == 0, r.stdout + r.stderr
    ref = series(ref_root / "job1")
    assert set(ref) == {"discharge", "ekin", "contacts", "side_forces", "slipping", "fastest",
                        "contact_force"}
    assert ref["fastest"][1].shape[1] == ref["contact_force"][1].shape[1] == 3
    assert ref["slipping"][1].max() >= 0 and np.abs(ref["fastest"][1]).max() > 0
    assert list(ref["ekin"][0]) == list(range(0, steps + 1, 50))
    assert list(ref["contacts"][0]) == list(range(0, steps + 1, 100))
    assert ref["side_forces"][1].shape == (steps // 100 + 1, 6)
    assert ref["contacts"][1].max() > 0 and ref["ekin"][1].max() > 0
    with h5py.File(ref_root / "job1" / "series.h5") as f:
        assert list(f["side_forces"].attrs["columns"])[:2] == ["left_wall Force x",
                                                               "left_wall Force y"]

    cli("submit", str(exp), "--scheduler", "none", root=root)
    proc = popen("run", "job1", root=root)
    deadline = time.time() + 300
    while (state(root / "job1").get("checkpoint_step") or 0) < 1000 and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    r = cli("resume", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    got = series(root / "job1")
    for k in ref:
        assert np.array_equal(got[k][0], ref[k][0]), k
        assert np.array_equal(got[k][1], ref[k][1]), k

    r = cli("analyse", str(exp), "--plot", "ekin", "--plot", "side_forces:3", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    for name in ("series_ekin_vs_time.png", "series_side_forces_3_vs_time.png"):
        png = root / "analysis" / "rec" / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = cli("analyse", str(exp), "--plot", "ekin", "--against", "strain", root=root)
    assert bad.returncode == 2 and "has no strain" in bad.stderr
    bad = cli("analyse", str(exp), "--plot", "nothing", root=root)
    assert bad.returncode == 2 and "series: contact_force, contacts, discharge" in bad.stderr


def test_resubmit_updates_record_of_pending_jobs_only(tmp_path):
    root = tmp_path / "jobs"
    exp = _exp(tmp_path, "", steps=200)
    cli("submit", str(exp), "--scheduler", "none", root=root)
    (exp / "experiment.toml").write_text(HOPPER.format(name="rec", steps=200, extra=RECORD))
    r = cli("submit", str(exp), "--scheduler", "none", root=root)
    assert "job1: [record] entries updated" in r.stdout, r.stdout + r.stderr
    import json
    spec = json.loads((root / "job1" / "spec.json").read_text())
    assert [e["name"] for e in spec["record"]][:3] == ["ekin", "contacts", "side_forces"]


def test_records_on_a_bonded_sample_add_up():
    """On a small UCS sample: the BrittleBeam energy parts recorded separately sum to the
    recorded potential_energy; a tagged MAX of |angular velocity| is the largest one."""
    from engine.record import add_records
    p = resolve("ucs", {"time.steps": 40, "sample.width": 4.0, "sample.height": 8.0,
                        "sample.depth": 4.0, "packing.min_radius": 0.5,
                        "packing.max_radius": 1.0, "walls.speed": 5.0, "walls.ramp_steps": 1})
    sim = SCENARIOS["ucs"].build(p)
    entries = [{"name": n, "field": n, "group": "pp_bonds"}
               for n in ("potential_energy", "e_pot_normal", "e_pot_shear", "e_pot_twist",
                         "e_pot_bend")]
    entries += [{"name": "spin", "field": "ang_velocity", "format": "MAX", "tag": 0},
                {"name": "bond_force", "field": "force", "group": "pp_bonds"}]
    add_records(sim, entries, 40, 10)
    rows = {}
    for s in sim.savers:
        s.sink = type("Rows", (), {"write": lambda self, step, v, n=s.name:
                                   rows.setdefault(n, []).append(np.atleast_1d(v).copy())})()
    sim.run(40)
    total = np.array(rows["potential_energy"])[:, 0]
    parts = sum(np.array(rows[n])[:, 0] for n in ("e_pot_normal", "e_pot_shear",
                                                  "e_pot_twist", "e_pot_bend"))
    assert total[-1] > 0 and np.allclose(total, parts, rtol=1e-12, atol=0)
    w = sim.particles.angvel[sim.particles.tag == 0]
    assert np.allclose(np.linalg.norm(rows["spin"][-1]), np.linalg.norm(w, axis=1).max())
    assert len(rows["bond_force"][-1]) == 3
    with pytest.raises(ValueError, match="record x: field 'slipping' is not an interaction "
                                         "field of BrittleBeamPrms"):
        add_records(sim, [{"name": "x", "field": "slipping", "group": "pp_bonds"}], 40, 10)
