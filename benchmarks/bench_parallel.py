"""Strong scaling of the MPI domain decomposition (engine.parallel) on this machine's cores: the
same model run on 1 rank (plain ``python``) and on 2 ranks (``mpiexec -n 2``), wall time per step
and where the time goes.

Models (each built identically on every rank, then ``make_parallel(sim, comm)``):

* ``granular`` -- bench_granular.py's block scaled up: RandomBoxPacker block in
  (-15,0,-15)..(15,22,15), radii 0.2..0.5 (~107 000 NRotSpheres), NRotFriction (normalK 1000,
  shearK 100, dynamicMu 0.6, scaling), gravity, LinDamping 0.1, a bonded floor and four elastic
  side walls, dt 1e-4, gridSpacing 2.5, verletDist 0.1.
* ``ucs`` -- the ucs scenario (engine/scenarios/ucs.py) with the sample scaled from 10 x 20 x 10
  to 40 x 80 x 40 (sample.width/height/depth; radii 0.4..2.0 as the tutorial's): ~54 500
  RotSpheres, ~182 000 BrittleBeam bonds, FrictionPrms with exclusion, two WallLoader walls,
  Lin/RotDamping, its five series savers (given a sink that drops the values, so that one rank
  evaluates them as the ranks of a parallel run do).

Packings are cached in --cache-dir (.npz keyed by the packer's arguments and source), so only
the first run packs. Each worker builds the model, calls start() and runs --warmup steps (JIT,
first rebuild, first contacts: not timed), then times --repeats blocks of --steps steps; the
figures are medians over the blocks. Wall time of a block is the slowest rank's (the ranks are
synchronised by a barrier before each block).

Communication seconds are ``sim.comm_timer`` (max over ranks): that timer covers the whole
parallel rebuild (migration, ghosts *and* the local neighbour search), the halo exchange and the
reductions, and these also absorb the wait for the slower rank; the table also gives it without
the local neighbour search, and the phase breakdown (ms per step of each timed call, exclusive of
timed callees, per rank) separates the rest.

Shared machine: before each block the worker waits (up to --quiet-wait s) until other processes
use less than --quiet-threshold of the CPUs, and it records per block each rank's CPU time / wall
time (below ~1 the rank lost its core to another process for part of the block; a busy-polling
MPI wait counts as CPU time, so an undisturbed rank reads ~1.0) and the CPUs the other processes
used meanwhile (/proc/stat). "clean" figures use only the blocks in which every rank read >= 0.95
and the others used <= 0.15 CPU, "best" the fastest block.

    python benchmarks/bench_parallel.py [--models granular,ucs] [--ranks 1,2] [--repeats 3]
        [--steps-granular 400] [--steps-ucs 150] [--json results.json]

Worker (what the driver launches): ``[mpiexec -n R] python bench_parallel.py --worker MODEL
--steps N [--repeats 3] [--warmup 20] [--cprofile OUT]`` prints one ``RESULT {json}`` line on
rank 0.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import time
from collections import defaultdict

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CACHE_DIR = os.path.join("/tmp", "dembatch_bench_parallel")
CLEAN = 0.95          # a clean block: every rank's CPU/wall >= CLEAN
CLEAN_OTHERS = 0.15   # and the other processes used at most this many CPUs meanwhile
TARGET = 1.7   # 2 ranks vs 1 on the granular block
DEFAULT_STEPS = {"granular": 400, "ucs": 150}
UCS_OVERRIDES = {"sample.width": 40.0, "sample.height": 80.0, "sample.depth": 40.0}


# ------------------------------------------------------------------------------ packing cache
def cached_pack(cache_dir: str):
    """random_box_pack with results kept in ``cache_dir`` (key: arguments + packer source)."""
    import numpy as np

    from engine.geometry import random_packer

    with open(random_packer.__file__, "rb") as f:
        src = hashlib.sha1(f.read()).hexdigest()[:12]

    def pack(*args, **kwargs):
        key = hashlib.sha1(repr((args, sorted(kwargs.items()), src)).encode()).hexdigest()[:16]
        path = os.path.join(cache_dir, f"pack_{key}.npz")
        if os.path.exists(path):
            with np.load(path) as z:
                return z["pos"].copy(), z["rad"].copy()
        pos, rad = random_packer.random_box_pack(*args, **kwargs)
        os.makedirs(cache_dir, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp.npz"
        np.savez(tmp, pos=pos, rad=rad)
        os.replace(tmp, path)
        return pos, rad

    return pack


# ------------------------------------------------------------------------------ models
def build_granular(pack):
    """bench_granular.py's block scaled to (-15,0,-15)..(15,22,15): ~107 000 particles."""
    sys.path.insert(0, HERE)
    from bench_granular import build_block
    return build_block(0, half_width=15.0, height=22.0, domain_half=35.0, pack=pack)


class NullSink:
    def write(self, step, value):
        pass


def build_ucs(pack):
    from engine.scenarios import SCENARIOS, resolve, ucs

    params = resolve("ucs", UCS_OVERRIDES)
    saved = ucs.random_box_pack
    ucs.random_box_pack = pack
    try:
        sim = SCENARIOS["ucs"].build(params)
    finally:
        ucs.random_box_pack = saved
    for s in sim.savers:
        s.sink = NullSink()
    return sim


MODELS = {"granular": build_granular, "ucs": build_ucs}


# ------------------------------------------------------------------------------ phase timers
class Phases:
    """Inclusive and exclusive (minus timed callees) seconds of wrapped callables."""

    def __init__(self):
        self.incl = defaultdict(float)
        self.excl = defaultdict(float)
        self.calls = defaultdict(int)
        self._stack: list[float] = []

    def wrap(self, name, fn):
        perf = time.perf_counter

        def timed(*a, **k):
            t0 = perf()
            self._stack.append(0.0)
            try:
                return fn(*a, **k)
            finally:
                dt = perf() - t0
                child = self._stack.pop()
                self.incl[name] += dt
                self.excl[name] += dt - child
                self.calls[name] += 1
                if self._stack:
                    self._stack[-1] += dt
        return timed

    def snapshot(self) -> dict:
        return {k: (self.incl[k], self.excl[k], self.calls[k]) for k in self.incl}


def instrument(sim) -> Phases:
    """Time the phases of a step through instance attributes (the engine is not modified)."""
    ph = Phases()
    for name, attr in (("rebuild", "_rebuild"), ("halo_exchange", "_exchange_halo"),
                       ("rebuild_test_allreduce", "_any"), ("reduce_sum", "reduce_sum"),
                       ("update_bonds", "_update_bonds"), ("forces", "compute_forces")):
        if hasattr(sim, attr):
            setattr(sim, attr, ph.wrap(name, getattr(sim, attr)))
    sim.neighbours.build = ph.wrap("neighbour_search", sim.neighbours.build)
    for g in sim.pair_groups + sim.bond_groups + sim.wall_groups:
        g.apply = ph.wrap(f"apply:{type(g).__name__}", g.apply)
    for lst in (sim.body_groups, sim.damping_groups):   # frozen dataclasses: proxies
        lst[:] = [_Timed(g, ph.wrap(f"apply:{type(g).__name__}", g.apply)) for g in lst]
    for s in sim.savers:
        s.on_step = ph.wrap("savers", s.on_step)
    for r in sim.pre_step:
        r.run = ph.wrap("pre_step", r.run)
    return ph


class _Timed:
    """Stands for a (frozen) body or damping group with a timed ``apply``."""

    def __init__(self, group, apply):
        self._group = group
        self.apply = apply

    def __getattr__(self, name):
        return getattr(self._group, name)


def phase_delta(a: dict, b: dict) -> dict:
    return {k: (v[0] - a.get(k, (0, 0, 0))[0], v[1] - a.get(k, (0, 0, 0))[1],
                v[2] - a.get(k, (0, 0, 0))[2]) for k, v in b.items()}


# ------------------------------------------------------------------------------ worker
def worker(a) -> None:
    sys.path.insert(0, ROOT)
    import numpy as np

    from engine.parallel import make_parallel, world

    load_start = os.getloadavg()
    comm = world()
    rank = comm.Get_rank() if comm is not None else 0
    size = comm.Get_size() if comm is not None else 1
    t0 = time.perf_counter()
    sim = MODELS[a.worker](cached_pack(a.cache_dir))
    n_global = sim.particles.n
    n_bonds_global = sum(g.id1.shape[0] for g in sim.bond_groups)
    t_build = time.perf_counter() - t0
    dims = [int(v) for v in a.dims.split(",")] if a.dims else None
    t0 = time.perf_counter()
    sim = make_parallel(sim, comm, dims)
    t_split = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.start()
    sim.run(a.warmup)
    t_warm = time.perf_counter() - t0
    ph = instrument(sim)

    def comm_seconds():
        return sim.comm_timer.seconds if comm is not None else 0.0

    prof = None
    if a.cprofile and rank == 0:
        import cProfile
        prof = cProfile.Profile()
    blocks = []
    for _ in range(a.repeats):
        busy, waited = wait_for_quiet(comm, a.quiet_wait, a.quiet_threshold)
        if comm is not None:
            comm.Barrier()
        c0, p0, b0 = comm_seconds(), ph.snapshot(), sim.neighbours.n_builds
        if prof:
            prof.enable()
        st0 = _cpu_stat()
        t0, cpu0 = time.perf_counter(), time.process_time()
        sim.run(a.steps)
        wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
        st1 = _cpu_stat()
        if prof:
            prof.disable()
        blocks.append({"wall": wall, "cpu": cpu, "comm": comm_seconds() - c0,
                       "phases": phase_delta(p0, ph.snapshot()),
                       "rebuilds": sim.neighbours.n_builds - b0,
                       "busy_before": busy, "waited_s": waited,
                       "machine_busy_cpus": _busy_cpus(st0, st1),
                       "steal_cpus": _steal_cpus(st0, st1)})
    local = {"rank": rank, "n_owned": sim.n_owned, "n_local": sim.particles.n,
             "ghosts": sim.particles.n - sim.n_owned, "pairs": sim.neighbours.n_pairs,
             "bonds": sum(g.id1.shape[0] for g in sim.bond_groups),
             "blocks": blocks, "build_s": t_build, "split_s": t_split, "warmup_s": t_warm,
             "maxrss_mb": _maxrss_mb()}
    ranks = comm.gather(local, root=0) if comm is not None else [local]
    n_now = int(sim.reduce_sum(sim.n_owned)) if comm is not None else sim.particles.n
    if prof:
        prof.dump_stats(a.cprofile)
    if rank != 0:
        return
    walls = [max(r["blocks"][k]["wall"] for r in ranks) for k in range(a.repeats)]
    comms = [max(r["blocks"][k]["comm"] for r in ranks) for k in range(a.repeats)]
    wall = statistics.median(walls)
    # blocks during which every rank kept its core (CPU/wall >= CLEAN): the undisturbed figure
    others = [ranks[0]["blocks"][k]["machine_busy_cpus"]
              - sum(r["blocks"][k]["cpu"] / r["blocks"][k]["wall"] for r in ranks)
              for k in range(a.repeats)]
    clean = [k for k in range(a.repeats)
             if min(r["blocks"][k]["cpu"] / r["blocks"][k]["wall"] for r in ranks) >= CLEAN
             and others[k] <= CLEAN_OTHERS]
    # the phase breakdown is that of the median block (of the clean ones if there are any)
    pool = clean or list(range(a.repeats))
    mid = statistics.median([walls[k] for k in pool])
    med_k = min(pool, key=lambda k: abs(walls[k] - mid))
    res = {
        "model": a.worker, "ranks": size, "particles": n_global, "particles_end": n_now,
        "bonds": n_bonds_global, "steps": a.steps, "repeats": a.repeats, "warmup": a.warmup,
        "wall_s": wall, "wall_s_blocks": walls, "ms_per_step": 1e3 * wall / a.steps,
        "psps": n_global * a.steps / wall, "psps_per_rank": n_global * a.steps / wall / size,
        "comm_s": statistics.median(comms), "comm_s_blocks": comms,
        "comm_fraction": statistics.median(comms) / wall,
        "rebuilds_per_block": [ranks[0]["blocks"][k]["rebuilds"] for k in range(a.repeats)],
        "decomposition": sim.decomposition.describe() if comm is not None else "serial",
        "per_rank": [{k: r[k] for k in ("rank", "n_owned", "ghosts", "pairs", "bonds",
                                        "build_s", "split_s", "warmup_s", "maxrss_mb")}
                     for r in ranks],
        # ms per step of each phase on each rank in block phases_block: [inclusive, exclusive,
        # calls]
        "phases_ms_per_step": [{k: [1e3 * v[0] / a.steps, 1e3 * v[1] / a.steps, v[2]]
                                for k, v in sorted(r["blocks"][med_k]["phases"].items())}
                               for r in ranks],
        "rank_wall_ms_per_step": [1e3 * r["blocks"][med_k]["wall"] / a.steps for r in ranks],
        # CPU seconds / wall seconds of each rank per block: < 1 = the rank lost its core to
        # another process part of the time (a busy-polling MPI wait counts as CPU time)
        "cpu_over_wall": [[r["blocks"][k]["cpu"] / r["blocks"][k]["wall"]
                           for k in range(a.repeats)] for r in ranks],
        # CPUs used during each block by the other processes on the machine (all busy CPUs
        # minus this run's ranks) and taken by the hypervisor (steal), from rank 0's /proc/stat
        "others_cpus_blocks": others,
        "steal_cpus_blocks": [ranks[0]["blocks"][k]["steal_cpus"] for k in range(a.repeats)],
        "busy_before_blocks": [ranks[0]["blocks"][k]["busy_before"] for k in range(a.repeats)],
        "waited_s_blocks": [ranks[0]["blocks"][k]["waited_s"] for k in range(a.repeats)],
        "load_avg_start": load_start,
    }
    res["clean_blocks"] = clean
    res["phases_block"] = med_k
    res["wall_s_clean"] = statistics.median([walls[k] for k in clean]) if clean else None
    if comm is not None:
        res["box_lo"] = np.asarray(sim.decomposition.lo).tolist()
        res["box_hi"] = np.asarray(sim.decomposition.hi).tolist()
    print("RESULT " + json.dumps(res), flush=True)


def _cpu_stat() -> list[int]:
    """Jiffies of all CPUs from /proc/stat: user nice system idle iowait irq softirq steal..."""
    with open("/proc/stat") as f:
        return [int(x) for x in f.readline().split()[1:]]


def _cpu_ticks() -> tuple[int, int]:
    """(busy, total) jiffies of all CPUs (busy = not idle/iowait, steal included)."""
    v = _cpu_stat()
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return sum(v) - idle, sum(v)


def _busy_cpus(a: list[int], b: list[int]) -> float:
    """CPUs busy (user + system + irq, all processes, steal excluded) between two readings."""
    d = [y - x for x, y in zip(a, b)]
    total = max(1, sum(d))
    busy = sum(d) - d[3] - d[4] - (d[7] if len(d) > 7 else 0)
    return busy / total * (os.cpu_count() or 1)


def _steal_cpus(a: list[int], b: list[int]) -> float:
    """CPUs taken by the hypervisor (steal) between two readings."""
    d = [y - x for x, y in zip(a, b)]
    return (d[7] if len(d) > 7 else 0) / max(1, sum(d)) * (os.cpu_count() or 1)


def wait_for_quiet(comm, max_wait: float, threshold: float) -> tuple[float, float]:
    """Before a block: every rank sleeps 0.5 s (no MPI polling meanwhile) and measures how busy
    the machine's CPUs were (other processes); again until the busiest reading is below
    ``threshold`` (fraction of all CPUs) or ``max_wait`` seconds have gone. Returns (last
    reading, seconds waited). Timings on a shared machine: see cpu_over_wall for what happened
    during the block itself."""
    t0 = time.perf_counter()
    while True:
        if comm is not None:
            comm.Barrier()
        b0, n0 = _cpu_ticks()
        time.sleep(0.5)
        b1, n1 = _cpu_ticks()
        busy = (b1 - b0) / max(1, n1 - n0)
        if comm is not None:
            busy = comm.allreduce(busy, op=_mpi_max())
        waited = time.perf_counter() - t0
        if busy < threshold or waited >= max_wait:
            return busy, waited


def _mpi_max():
    from mpi4py import MPI
    return MPI.MAX


def _maxrss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# ------------------------------------------------------------------------------ driver
def find_mpiexec(given: str | None) -> str:
    """--mpiexec, else the launcher the workflow uses (dembatch.schedulers.mpiexec)."""
    if given:
        return given
    sys.path.insert(0, ROOT)
    from dembatch.schedulers import mpiexec
    return mpiexec()


def launch(model: str, ranks: int, steps: int, a) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", model, "--steps", str(steps),
           "--repeats", str(a.repeats), "--warmup", str(a.warmup), "--cache-dir", a.cache_dir,
           "--quiet-wait", str(a.quiet_wait), "--quiet-threshold", str(a.quiet_threshold)]
    if a.dims:
        cmd += ["--dims", a.dims]
    if ranks > 1:
        cmd = [find_mpiexec(a.mpiexec), "-n", str(ranks)] + cmd
    env = dict(os.environ)
    env.pop("DEMBATCH_MPI", None)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    total = time.perf_counter() - t0
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")]
    if out.returncode or not lines:
        raise SystemExit(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stderr[-3000:]}")
    res = json.loads(lines[-1][len("RESULT "):])
    res["process_s"] = total
    return res


def _ratio(base, r, key):
    """Speedup of run ``r`` over the one-rank ``base`` per step from their ``key`` walls."""
    if base is None:
        return None
    a, b = key(base), key(r)
    if a is None or b is None:
        return None
    return (a / base["steps"]) / (b / r["steps"])


def _fmt(v, spec=".2f", suffix=""):
    return "n/a" if v is None else f"{v:{spec}}{suffix}"


def add_speedups(results: list[dict]) -> None:
    one = {r["model"]: r for r in results if r["ranks"] == 1}
    for r in results:
        base = one.get(r["model"])
        r["speedup_vs_1"] = _ratio(base, r, lambda x: x["wall_s"])
        r["speedup_vs_1_best_blocks"] = _ratio(base, r, lambda x: min(x["wall_s_blocks"]))
        r["speedup_vs_1_clean_blocks"] = _ratio(base, r, lambda x: x["wall_s_clean"])


def table(results: list[dict]) -> str:
    head = ("| model | particles | ranks | steps | wall s: median (blocks) | ms/step | "
            "particle-steps/s | per rank | speedup: median / best / clean | "
            "comm s (max rank) | comm % | owned per rank | "
            "ghosts per rank | CPU/wall per block (min rank) | other processes' CPUs per block |")
    rows = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in results:
        owned = " / ".join(str(p["n_owned"]) for p in r["per_rank"])
        ghosts = " / ".join(str(p["ghosts"]) for p in r["per_rank"])
        cpu = ", ".join(f"{min(v[k] for v in r['cpu_over_wall']):.2f}"
                        for k in range(r["repeats"]))
        rows.append(
            f"| {r['model']} | {r['particles']} | {r['ranks']} | {r['steps']} | "
            f"{r['wall_s']:.2f} ({', '.join(f'{w:.2f}' for w in r['wall_s_blocks'])}) | "
            f"{r['ms_per_step']:.1f} | {r['psps'] / 1e6:.2f} M | "
            f"{r['psps_per_rank'] / 1e6:.2f} M | "
            f"{_fmt(r['speedup_vs_1'], '.2f', 'x')} / "
            f"{_fmt(r['speedup_vs_1_best_blocks'], '.2f', 'x')} / "
            f"{_fmt(r['speedup_vs_1_clean_blocks'], '.2f', 'x')} | {r['comm_s']:.2f} | "
            f"{100 * r['comm_fraction']:.1f} % | "
            f"{owned} | {ghosts} | "
            f"{cpu} | {', '.join(f'{v:.2f}' for v in r['others_cpus_blocks'])} |")
    return "\n".join(rows)


def phase_table(r: dict, top: int = 12) -> str:
    """Exclusive ms per step of each timed phase, per rank (median block)."""
    names = sorted({k for p in r["phases_ms_per_step"] for k in p},
                   key=lambda k: -max(p.get(k, [0, 0])[1] for p in r["phases_ms_per_step"]))
    ranks = range(len(r["phases_ms_per_step"]))
    lines = [f"{r['model']}, {r['ranks']} rank(s) ({r['decomposition']}), exclusive ms/step "
             f"in block {r['phases_block']} (CPU/wall "
             f"{min(v[r['phases_block']] for v in r['cpu_over_wall']):.2f}):",
             "| phase | " + " | ".join(f"rank {k}" for k in ranks) + " |",
             "|---|" + "---|" * len(ranks)]
    for name in names[:top]:
        lines.append(f"| {name} | " + " | ".join(
            f"{r['phases_ms_per_step'][k].get(name, [0, 0])[1]:.2f}" for k in ranks) + " |")
    rest = [r["rank_wall_ms_per_step"][k] - sum(v[1] for v in r["phases_ms_per_step"][k].values())
            for k in ranks]
    lines.append("| other (integration, Python) | " + " | ".join(f"{v:.2f}" for v in rest) + " |")
    lines.append("| **step total** | " + " | ".join(
        f"{r['rank_wall_ms_per_step'][k]:.2f}" for k in ranks) + " |")
    return "\n".join(lines)


def driver(a) -> None:
    sys.path.insert(0, ROOT)
    models = [m for m in a.models.split(",") if m]
    ranks = [int(v) for v in a.ranks.split(",")]
    steps = {"granular": a.steps_granular, "ucs": a.steps_ucs}
    # pack once here, so the ranks of the workers find the packing in the cache
    t0 = time.perf_counter()
    for m in models:
        MODELS[m](cached_pack(a.cache_dir))
    print(f"models built (packings cached in {a.cache_dir}): {time.perf_counter() - t0:.1f} s",
          flush=True)
    results = []
    for m in models:
        for r in ranks:
            res = launch(m, r, steps[m], a)
            results.append(res)
            print(f"{m} on {r} rank(s): {res['wall_s']:.2f} s per {res['steps']} steps "
                  f"({res['psps'] / 1e6:.2f} M particle-steps/s), process "
                  f"{res['process_s']:.0f} s", flush=True)
    add_speedups(results)
    print()
    print(table(results))
    for r in results:
        if r["ranks"] > 1 and r["speedup_vs_1"] is not None:
            clean = r["speedup_vs_1_clean_blocks"]
            print(f"\n{r['model']}: {r['ranks']} ranks vs 1: {r['speedup_vs_1']:.2f}x median, "
                  f"{r['speedup_vs_1_best_blocks']:.2f}x best blocks, "
                  + (f"{clean:.2f}x clean blocks" if clean else "no clean blocks")
                  + (f" (target >= {TARGET:.1f}x)" if r["model"] == "granular" else ""))
    for r in results:
        print()
        print(phase_table(r))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"host_cpus": os.cpu_count(), "load_avg_end": os.getloadavg(),
                       "results": results}, f, indent=2)
        print(f"\nJSON written to {a.json}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="granular,ucs")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--steps-granular", type=int, default=DEFAULT_STEPS["granular"])
    ap.add_argument("--steps-ucs", type=int, default=DEFAULT_STEPS["ucs"])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--dims", help="mpiDimList X,Y,Z (0 = choose); default: chosen")
    ap.add_argument("--mpiexec", help="launcher (default: the one next to this python)")
    ap.add_argument("--cache-dir", default=CACHE_DIR)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--worker", choices=sorted(MODELS), help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--quiet-wait", type=float, default=30.0,
                    help="before each timed block wait up to this many seconds for the other "
                         "processes on the machine to go quiet (0: do not wait)")
    ap.add_argument("--quiet-threshold", type=float, default=0.1,
                    help="quiet = less than this fraction of all CPUs busy")
    ap.add_argument("--cprofile", help="worker: cProfile the timed blocks on rank 0 to this file")
    a = ap.parse_args()
    if a.worker:
        a.steps = a.steps or DEFAULT_STEPS[a.worker]
        worker(a)
    else:
        driver(a)


if __name__ == "__main__":
    main()
