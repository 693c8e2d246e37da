"""Job snapshots (engine/snapshots.py, jobs/runner.py): the state and the broken bonds with their
step, cut back on resume, the broken-bond log kept by checkpoints, [run] snapshot_every; and a
real kill -9 of a job and its resume leave the same snapshot content as an uninterrupted run."""
from __future__ import annotations

import json
import random
import signal
import time

import h5py
import numpy as np
import pytest
from helpers import cli, popen, state

from engine import Domain, Simulation
from engine.checkpoint import load_checkpoint, save_checkpoint
from engine.laws.nrot_bond import NRotBondPrms
from engine.snapshots import FORMAT, SnapshotFile, SnapshotReader, default_every


def chain() -> Simulation:
    """12 bonded spheres in a row, pulled apart at both ends: bonds break one after another."""
    n = 12
    sim = Simulation(Domain((-20, -5, -5), (20, 5, 5)), 2.5, 0.2, 1e-3)
    x = np.arange(n) * 2.0 - n + 1.0
    vel = np.zeros((n, 3))
    vel[:, 0] = np.linspace(-1.0, 1.0, n) ** 3 * 4.0
    sim.add_particles(np.c_[x, np.zeros(n), np.zeros(n)], 1.0, vel=vel, tags=np.arange(n) % 3)
    sim.add_connections(np.arange(n - 1), np.arange(1, n), 1)
    sim.add_interaction(NRotBondPrms("bonds", 10.0, 0.05, 1))
    return sim


def _contents(path) -> dict:
    out = {}
    with h5py.File(path) as f:
        out["attrs"] = {k: np.asarray(v).tolist() for k, v in f.attrs.items()}
        f.visititems(lambda name, obj: out.__setitem__(name, (
            obj[()].tolist() if isinstance(obj, h5py.Dataset) else None,
            {k: np.asarray(v).tolist() for k, v in obj.attrs.items()})))
    return out


def test_snapshots_hold_the_state_and_each_broken_bonds_step(tmp_path):
    sim = chain()
    snaps = SnapshotFile(tmp_path / "s.h5", 20)
    sim.start()
    snaps.take(sim)
    broke_at = {}
    for _ in range(200):
        before = sim.bond_groups[0].n
        sim.step_once()
        if snaps.due(sim.step, 200):
            snaps.take(sim)
        if sim.bond_groups[0].n < before:
            broke_at[sim.step] = before - sim.bond_groups[0].n
        if sim.step == 100:
            snaps.commit()
    snaps.commit()
    assert broke_at, "the chain should break"
    r = SnapshotReader(tmp_path / "s.h5")
    assert r.attrs["format"] == FORMAT and r.steps.tolist() == list(range(0, 201, 20))
    assert np.allclose(r.times, r.steps * 1e-3)
    assert r.bond_groups == [{"name": "bonds", "law": "NRotBondPrms", "tag": 1}]
    last = r.snapshot(200)
    p = sim.particles
    for field, want in (("id", p.id), ("tag", p.tag), ("rad", p.rad), ("pos", p.pos),
                        ("vel", p.vel), ("disp", p.pos - p.pos0), ("mass", p.mass)):
        assert np.array_equal(last[field], want), field
    assert "quat" not in last and "angvel" not in last        # NRotSphere
    # every bond of the chain once: intact ones -1, broken ones the step they broke in
    assert sorted(zip(last["bond_id1"], last["bond_id2"])) == [(k, k + 1) for k in range(11)]
    steps = last["bond_broken"]
    got = {}
    for s in steps[steps >= 0]:
        got[int(s)] = got.get(int(s), 0) + 1
    assert got == broke_at
    assert int((steps < 0).sum()) == sim.bond_groups[0].n
    mid = r.snapshot(100)
    assert (mid["bond_broken"] <= 100).all() and ((mid["bond_broken"] >= 0).sum()
                                                 == sum(v for k, v in broke_at.items()
                                                        if k <= 100))
    # plain h5py
    with h5py.File(tmp_path / "s.h5") as f:
        assert f["snap/0000000200/pos"].shape == (12, 3)
        assert f["snap/0000000200"].attrs["n_bonds"] == sim.bond_groups[0].n


def test_truncate_after_drops_later_snapshots_only(tmp_path):
    sim = chain()
    a = SnapshotFile(tmp_path / "a.h5", 10)
    b = SnapshotFile(tmp_path / "b.h5", 10)
    sim.start()
    for s in (a, b):
        s.take(sim)
    for _ in range(60):
        sim.step_once()
        if sim.step % 10 == 0:
            a.take(sim)
            if sim.step <= 30:
                b.take(sim)
    a.commit()
    b.commit()
    a.truncate_after(35)
    assert SnapshotReader(tmp_path / "a.h5").steps.tolist() == [0, 10, 20, 30]
    assert _contents(tmp_path / "a.h5") == _contents(tmp_path / "b.h5")
    assert not list(tmp_path.glob(".*.tmp"))


def test_broken_bond_log_survives_a_checkpoint(tmp_path):
    ref = chain()
    ref.run(150)
    sim = chain()
    sim.run(60)
    save_checkpoint(sim, tmp_path / "c.h5")
    back = load_checkpoint(tmp_path / "c.h5")
    back.run(90)
    g, h = ref.bond_groups[0], back.bond_groups[0]
    assert g.broken_step.shape[0] > 0
    for f in ("broken_id1", "broken_id2", "broken_step"):
        assert np.array_equal(getattr(g, f), getattr(h, f)), f


def test_snapshot_every_setting_and_default(tmp_path):
    from dembatch.experiment import ExperimentError, load_experiment
    from engine.scenarios import SCENARIOS
    d = tmp_path / "e"
    d.mkdir()
    base = '[experiment]\nscenario = "hopper"\n[parameters]\n"time.steps" = 40000\n[run]\n'
    (d / "experiment.toml").write_text(base + "snapshot_every = 500\n")
    assert load_experiment(d).run["snapshot_every"] == 500
    (d / "experiment.toml").write_text(base)
    assert "snapshot_every" not in load_experiment(d).run
    assert default_every(SCENARIOS["hopper"], 40000) == 1000
    assert default_every(SCENARIOS["ucs"], 120000) == 3000
    assert default_every(SCENARIOS["shearcell"], 90000) == 3000
    (d / "experiment.toml").write_text(base + "snapshot_every = -1\n")
    with pytest.raises(ExperimentError, match="run.snapshot_every: must be an integer >= 0"):
        load_experiment(d)


TINY = """
[experiment]
name = "snap"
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
"time.steps" = 6000
"time.save_every" = 10
"bond.cohesion" = 20.0
[run]
checkpoint_every = 1000
snapshot_every = 250
"""


@pytest.mark.slow
def test_kill9_and_resume_give_the_same_snapshots(tmp_path):
    exp = tmp_path / "snap"
    exp.mkdir()
    (exp / "experiment.toml").write_text(TINY.replace('"time.steps" = 6000',
                                                      '"time.steps" = 12000').replace(
        "snapshot_every = 250", "snapshot_every = 500"))
    ref, root = tmp_path / "ref", tmp_path / "jobs"
    for r in (ref, root):
        assert cli("submit", str(exp), "--scheduler", "none", root=r).returncode == 0
    done = cli("run", "job1", root=ref)
    assert done.returncode == 0, done.stdout + done.stderr
    proc = popen("run", "job1", root=root)
    deadline = time.time() + 300
    while (state(root / "job1").get("checkpoint_step") or 0) < 2000 and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(random.uniform(0.05, 0.5))         # somewhere between two checkpoints
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = json.loads((root / "job1" / "state.json").read_text())["checkpoint_step"]
    assert killed_at < 12000
    r = cli("resume", "job1", root=root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "resuming from" in (root / "job1" / "log.txt").read_text()
    want, got = _contents(ref / "job1" / "snapshots.h5"), _contents(root / "job1" /
                                                                     "snapshots.h5")
    assert want["attrs"].pop("meta") and got["attrs"].pop("meta")   # (the same job id, hash)
    assert got == want
    assert SnapshotReader(root / "job1" / "snapshots.h5").steps.tolist() == list(
        range(0, 12001, 500))
    last = SnapshotReader(ref / "job1" / "snapshots.h5").snapshot(12000)
    assert (last["bond_broken"] >= 0).any()
    # a resume from an older checkpoint than the snapshots reach (the newest one lost): the
    # file is cut back to it and the run takes them again
    ckpts = sorted((ref / "job1").glob("ckpt_*.h5"))
    assert [c.name for c in ckpts] == ["ckpt_000000011000.h5", "ckpt_000000012000.h5"]
    ckpts[-1].unlink()
    st = json.loads((ref / "job1" / "state.json").read_text())
    (ref / "job1" / "state.json").write_text(json.dumps(dict(st, status="interrupted")))
    r = cli("resume", "job1", root=ref)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "resuming from ckpt_000000011000.h5" in (ref / "job1" / "log.txt").read_text()
    again = _contents(ref / "job1" / "snapshots.h5")
    again["attrs"].pop("meta")
    assert again == want


@pytest.mark.slow
@pytest.mark.mpi
def test_two_rank_job_snapshots_agree_with_one_rank(tmp_path):
    readers = []
    for ranks in (1, 2):
        exp = tmp_path / f"r{ranks}"
        exp.mkdir()
        (exp / "experiment.toml").write_text(TINY.replace('"time.steps" = 6000',
                                                          '"time.steps" = 3000').replace(
            "[run]\n", f"[run]\nranks = {ranks}\n"))
        root = tmp_path / f"jobs{ranks}"
        r = cli("submit", str(exp), root=root)
        assert r.returncode == 0, r.stdout + r.stderr
        assert state(root / "job1")["ranks"] == ranks
        readers.append(SnapshotReader(root / "job1" / "snapshots.h5"))
    one, two = readers
    assert one.steps.tolist() == two.steps.tolist() == list(range(0, 3001, 250))
    for s in one.steps:
        a, b = one.snapshot(s), two.snapshot(s)
        assert a.keys() == b.keys()
        for k, v in a.items():
            if isinstance(v, np.ndarray) and v.dtype.kind in "iu":
                assert np.array_equal(v, b[k]), (s, k)       # ids, tags, bonds, broken steps
            elif isinstance(v, np.ndarray):
                scale = max(np.abs(v).max(), 1e-300)
                assert np.abs(v - b[k]).max() / scale < 1e-8, (s, k)
    assert (one.snapshot(3000)["bond_broken"] >= 0).sum() > 0
