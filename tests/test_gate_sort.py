"""The boundary is re-sorted only while the gate rises (solver/simulation.py, _sort).

Once the gate rests, a stable counting sort of the unchanged positions returns the order it is
given, so skipping it must leave every number bitwise the same as sorting at every step.
"""
import numpy as np

from solver import integrator
from solver.case import load_case
from solver.simulation import Simulation

# the paper's case, coarse, with a gate that stops after 0.02 m of rise (at t = 0.064 s)
SETS = ["dp=0.025", "t_end=0.12", "gate.lift=0.02", "threads=1"]


def _run(always_sort: bool):
    sim = Simulation(load_case("config/cases/capasso2021.yaml", SETS))
    sorts = []
    original = sim.bcells.sort

    def counting_sort(*args, **kwargs):
        sorts.append(sim.t)
        return original(*args, **kwargs)

    sim.bcells.sort = counting_sort
    while sim.t < sim.case["t_end"]:
        if always_sort:
            sim._bound_sorted = False
        sim.step()
    return sim, sorts


def test_resting_gate_needs_no_boundary_sort_and_changes_nothing():
    lazy, lazy_sorts = _run(always_sort=False)
    eager, eager_sorts = _run(always_sort=True)
    stop = (2 * 0.02 / 9.81) ** 0.5
    assert integrator.gate_rise(lazy.case["gate"], lazy.t) == 0.02
    assert len(eager_sorts) == eager.steps
    assert max(lazy_sorts) < stop + 0.01                 # none after the first step at rest
    assert len(lazy_sorts) < 0.7 * len(eager_sorts)
    assert lazy.steps == eager.steps
    np.testing.assert_array_equal(lazy.fs[:, :lazy.nf], eager.fs[:, :eager.nf])
    np.testing.assert_array_equal(lazy.bs, eager.bs)
    np.testing.assert_array_equal(lazy.bi, eager.bi)
