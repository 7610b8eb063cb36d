"""``python -m solver bench``: throughput of the solver on fixed cases (a benchmark, not a test).

Each bench case is a shipped case file with overrides.  Compilation and two warm-up steps run
before the clock starts; then a fixed number of steps from the case's initial state is timed.
Pair interactions count every (particle, neighbour) pair within 2h visited by the rate loops
(fluid-fluid, fluid-boundary and boundary-fluid), two evaluations per symplectic step.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from .case import CaseError, load_case
from .simulation import Simulation

CASES_DIR = Path(__file__).resolve().parent.parent / "config" / "cases"

BENCH_CASES = {
    # SPHERIC Test 2 at ~117,000 particles, h = 2 dp, symplectic, Wendland, Fourtakas, DBC: the
    # configuration in which DualSPHysics v5.4 CPU did 1.05e5 particle-steps/s on 2 threads.
    "spheric2_117k": ("spheric_test2.yaml", ["dp=0.0255"], 20),
    # the paper's case at its coarsest sweep resolution n_p = 2 (dp = 5 mm)
    "capasso_np2": ("capasso2021.yaml", ["dp=0.005"], 10),
    "hydrostatic": ("hydrostatic.yaml", [], 200),
}


def bench_case(name: str, steps: int | None, threads: int | None, extra: list[str] = ()) -> dict:
    """Time one bench case (``extra``: more KEY=VALUE overrides, e.g. bc=mdbc); returns a dict."""
    if name not in BENCH_CASES:
        raise CaseError(f"--case {name!r}: unknown bench case; known: {sorted(BENCH_CASES)}")
    file, overrides, default_steps = BENCH_CASES[name]
    steps = steps or default_steps
    overrides = list(overrides) + list(extra) + ([f"threads={threads}"] if threads else [])
    sim = Simulation(load_case(CASES_DIR / file, overrides))
    for _ in range(2):
        sim.step()
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - start
    particles = sim.nf + sim.nb
    pairs = sim.pairs_per_interaction() * 2 * steps
    return {"case": name, "overrides": " ".join(extra), "particles": particles, "fluid": sim.nf,
            "boundary": sim.nb, "steps": steps,
            "wall_s": wall, "steps_per_s": steps / wall, "particle_steps_per_s": particles * steps / wall,
            "pairs_per_s": pairs / wall}


def run_bench(names: list[str] | None, steps: int | None, as_json: bool, threads: int | None,
              extra: list[str] = ()) -> int:
    results = [bench_case(name, steps, threads, extra) for name in (names or list(BENCH_CASES))]
    if as_json:
        print(json.dumps(results))
        return 0
    print(f"{'case':<16}{'particles':>10}{'steps':>7}{'wall s':>9}{'steps/s':>9}{'part-steps/s':>14}{'pairs/s':>11}")
    for r in results:
        print(f"{r['case']:<16}{r['particles']:>10}{r['steps']:>7}{r['wall_s']:>9.2f}{r['steps_per_s']:>9.2f}"
              f"{r['particle_steps_per_s']:>14.3e}{r['pairs_per_s']:>11.3e}")
    if extra:
        print(f"overrides: {' '.join(extra)}")
    sys.stdout.flush()
    return 0
