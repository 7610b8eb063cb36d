"""``python -m solver bench``: throughput of the solver on fixed cases (a benchmark, not a test).

Each bench case is a shipped case file with overrides, timed in one of three ways:

- ``steps``: a fixed number of steps from the case's initial state (still water: the fewest
  fluid-wall pairs, the best thread balance);
- ``window``: a real run of simulated time 0 .. t_end, sampling included, as a user runs it;
- ``from``: a fixed number of steps from a state in the middle of the flow.  That state is a
  checkpoint (solver/checkpoint.py) written once into the bench cache folder
  (``--cache``, default ``$XDG_CACHE_HOME/dambreak-sph/bench``) and reused afterwards.

Compilation and two warm-up steps run before the clock starts (for a window, on a separate copy
of the case, so that the timed run starts at t = 0).  Every case also reports the set-up time
(particle generation) and the process's peak resident memory so far.
Pairs count every (particle, neighbour) pair within 2h visited by the rate loops (fluid-fluid,
fluid-boundary and boundary-fluid), two evaluations per symplectic step; in a window they are
counted at every sample and weighted by the steps that follow it (the counting is not timed).
"""
from __future__ import annotations

import json
import os
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from . import checkpoint
from .case import CaseError, load_case
from .simulation import PHASES, Simulation

CASES_DIR = Path(__file__).resolve().parent.parent / "config" / "cases"


@dataclass(frozen=True)
class BenchCase:
    file: str
    overrides: tuple[str, ...]
    mode: str              # steps | window | from
    steps: int = 0         # timed steps (steps, from)
    start: float = 0.0     # simulated time of the cached state [s] (from)
    doc: str = ""
    default: bool = True   # part of a plain ``bench`` (False: only when named with --case)


BENCH_CASES = {
    "spheric2_ref_1.5s": BenchCase("spheric_test2.yaml", ("t_end=1.5",), "window",
                                   doc="SPHERIC Test 2 as shipped (dp 0.047 m, DBC), 0-1.5 s: the impact on the box"),
    "capasso_np1_1s": BenchCase("capasso2021.yaml", ("dp=0.01", "t_end=1.0"), "window",
                                doc="Capasso et al. 2021 at dp = 1 cm, 0-1 s: gate opening and impact"),
    "spheric2_117k": BenchCase("spheric_test2.yaml", ("dp=0.0255",), "steps", 20,
                               doc="SPHERIC Test 2 at ~117,000 particles, still water at t = 0"),
    "spheric2_117k_impact": BenchCase("spheric_test2.yaml", ("dp=0.0255",), "from", 20, start=0.5,
                                      doc="the same from t = 0.5 s, mid-impact (state cached once)"),
    "capasso_np2": BenchCase("capasso2021.yaml", ("dp=0.005",), "steps", 10,
                             doc="the paper's case at its coarsest sweep resolution n_p = 2 (dp = 5 mm)"),
    "hydrostatic": BenchCase("hydrostatic.yaml", (), "steps", 200, doc="still water in a small tank"),
    "capasso_ref_impact": BenchCase("capasso2021.yaml", ("dp=0.0125", "kappa=1.2", "bc=mdbc", "mdbc_slip=noslip",
                                                         "mdbc_no_penetration=true", "gate.thicken=true",
                                                         "walls.0.thicken=true", "walls.1.thicken=true"),
                                    "from", 200, start=0.5,
                                    doc="the default sweep's reference run (n_p 0.8, kappa 1.2, mDBC2 with "
                                        "no-penetration, thickened wall and gate) from t = 0.5 s, after the "
                                        "impact on the obstacle (state cached once)", default=False),
    "capasso_np4_mdbc": BenchCase("capasso2021.yaml", ("dp=0.0025", "kappa=1.2", "bc=mdbc"), "steps", 50,
                                  doc="the paper's finest run (n_p = 4, dp = 2.5 mm, kappa 1.2, mDBC): "
                                      "memory and time per step at full size", default=False),
}


def default_cache() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dambreak-sph" / "bench"


def _warm_up(sim: Simulation) -> None:
    """Compile every loop a timed run uses."""
    for _ in range(2):
        sim.step()
    sim.sample()
    sim.pairs_per_interaction()


def _peak_rss_mb() -> float:
    """Peak resident memory of this process so far [MB] (Linux reports KiB, macOS bytes)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1e6 if sys.platform == "darwin" else peak * 1024 / 1e6


def _state_at(name: str, spec: BenchCase, case: dict, cache: Path) -> Simulation:
    """A simulation at t = spec.start, from the cache or, once, by running there (and caching it)."""
    sim = Simulation(case)
    where = cache / name
    try:
        found = checkpoint.latest(where, case, log=None)
        if found is not None and abs(found.meta["time"] - spec.start) < 1e-9:
            checkpoint.restore(sim, found)
            return sim
    except checkpoint.CheckpointError:     # another case, parameters or array layout: make it anew
        sim = Simulation(case)
    print(f"bench {name}: computing the cached state at t = {spec.start:g} s once (into {where})",
          file=sys.stderr, flush=True)
    while sim.t < spec.start - 1e-12:
        sim.step(dt_limit=spec.start - sim.t)
    checkpoint.clear(where)
    checkpoint.write(sim, where, keep=1)
    return sim


def _count_pairs(sim: Simulation) -> int:
    """Pairs of one evaluation at the current state, leaving the phase clocks as they were."""
    clocks = dict(sim.phase_seconds)
    pairs = sim.pairs_per_interaction()
    sim.phase_seconds.update(clocks)
    return pairs


def _timed_steps(sim: Simulation, steps: int) -> tuple[float, int]:
    pairs = _count_pairs(sim) * 2 * steps
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return time.perf_counter() - start, pairs


def _timed_window(sim: Simulation) -> tuple[float, int]:
    """Run to t_end as a user would; returns (wall less the pair counting, pairs)."""
    counted = {"pairs": 0, "at_step": 0, "per_eval": _count_pairs(sim), "seconds": 0.0}

    def count(s: Simulation) -> None:
        t0 = time.perf_counter()
        counted["pairs"] += counted["per_eval"] * 2 * (s.steps - counted["at_step"])
        counted["at_step"] = s.steps
        counted["per_eval"] = _count_pairs(s)
        counted["seconds"] += time.perf_counter() - t0

    start = time.perf_counter()
    sim.run(hook=count)
    return time.perf_counter() - start - counted["seconds"], counted["pairs"]


def bench_case(name: str, steps: int | None, threads: int | None, extra: list[str] = (),
               cache: Path | None = None) -> dict:
    """Time one bench case (``extra``: more KEY=VALUE overrides, e.g. bc=mdbc); returns a dict."""
    if name not in BENCH_CASES:
        raise CaseError(f"--case {name!r}: unknown bench case; known: {sorted(BENCH_CASES)}")
    spec = BENCH_CASES[name]
    overrides = list(spec.overrides) + list(extra) + ([f"threads={threads}"] if threads else [])
    case = load_case(CASES_DIR / spec.file, overrides)
    if spec.mode == "window":
        _warm_up(Simulation(case))
    t0 = time.perf_counter()
    if spec.mode == "from":
        sim = _state_at(name if not extra else f"{name}-{'-'.join(extra)}", spec, case, cache or default_cache())
    else:
        sim = Simulation(case)
    build = time.perf_counter() - t0
    if spec.mode != "window":
        _warm_up(sim)
    t_start, steps_before = sim.t, sim.steps
    sim.phase_seconds = dict.fromkeys(PHASES, 0.0)
    if spec.mode == "window":
        wall, pairs = _timed_window(sim)
    else:
        wall, pairs = _timed_steps(sim, steps or spec.steps)
    done = sim.steps - steps_before
    particles = sim.n_fluid0 + sim.nb
    return {"case": name, "overrides": " ".join(extra), "particles": particles, "fluid": sim.n_fluid0,
            "boundary": sim.nb, "steps": done, "t_start_s": t_start, "t_end_s": sim.t,
            "wall_s": wall, "steps_per_s": done / wall, "particle_steps_per_s": particles * done / wall,
            "fluid_steps_per_s": sim.n_fluid0 * done / wall, "pairs_per_s": pairs / wall,
            "threads": sim.threads, "excluded": sim.excluded, "build_s": build, "peak_rss_mb": _peak_rss_mb(),
            "phase_share": {k: v / wall for k, v in sim.phase_seconds.items()}}


def run_bench(names: list[str] | None, steps: int | None, as_json: bool, threads: int | None,
              extra: list[str] = (), cache: Path | None = None) -> int:
    results = []
    for name in names or [n for n, spec in BENCH_CASES.items() if spec.default]:
        results.append(bench_case(name, steps, threads, extra, cache))
        if not as_json:
            print(f"done: {name} ({results[-1]['wall_s']:.1f} s)", file=sys.stderr, flush=True)
    if as_json:
        print(json.dumps(results))
        return 0
    short = {"sort": "sort", "boundary_state": "bstate", "fluid_loop": "fluid", "boundary_loop": "bound",
             "integration": "integ", "sampling": "sample"}
    print(f"{'case':<22}{'particles':>10}{'steps':>7}{'wall s':>9}{'steps/s':>9}{'part-st/s':>11}"
          f"{'fluid-st/s':>11}{'pairs/s':>10}{'build s':>8}{'RSS MB':>8}  " + " ".join(f"{short[p]:>6}" for p in PHASES))
    for r in results:
        shares = " ".join(f"{100 * r['phase_share'][p]:>5.1f}%" for p in PHASES)
        print(f"{r['case']:<22}{r['particles']:>10}{r['steps']:>7}{r['wall_s']:>9.2f}{r['steps_per_s']:>9.2f}"
              f"{r['particle_steps_per_s']:>11.3e}{r['fluid_steps_per_s']:>11.3e}{r['pairs_per_s']:>10.3e}"
              f"{r['build_s']:>8.1f}{r['peak_rss_mb']:>8.0f}  {shares}")
    print(f"threads: {results[0]['threads'] if results else '-'}" + (f"; overrides: {' '.join(extra)}" if extra else ""))
    sys.stdout.flush()
    return 0
