"""The solver's progress line: rate and ETA leave out the first step (numba compilation)."""
import math
from types import SimpleNamespace

import pytest

from solver.progress import progress_rate_and_eta
from solver.simulation import Simulation

# a run whose first step took 30 s (compiling) and reached t = 1 ms; 10 more steps then took 1 s
# and advanced 10 ms: 0.989 s left at 10 ms per wall second -> 98.9 s. Counting the compilation,
# 31 s for 11 ms would have given 2787 s (0:46:27).
WARM = (30.0, 0.001, 1)
NOW, T, STEPS, T_END = 31.0, 0.011, 11, 1.0


def test_rate_and_eta_count_only_the_steps_after_the_first():
    rate, eta = progress_rate_and_eta(WARM, NOW, T, STEPS, T_END)
    assert rate == pytest.approx(10.0)
    assert eta == pytest.approx(98.9)


def test_no_step_since_compilation_gives_an_unknown_eta():
    for warm, t, steps in ((None, T, STEPS), (WARM, WARM[1], WARM[2])):
        rate, eta = progress_rate_and_eta(warm, NOW, t, steps, T_END)
        assert rate == 0.0 and math.isnan(eta)


def test_progress_line_prints_the_warm_eta(capsys):
    sim = SimpleNamespace(case={"t_end": T_END}, _warm=WARM, t=T, steps=STEPS, dt=1e-3,
                          excluded=0)
    Simulation._report_progress(sim, NOW)
    line = capsys.readouterr().err
    assert "ETA 0:01:38" in line and "10.00 steps/s" in line
    sim._warm = None
    Simulation._report_progress(sim, NOW)
    assert "ETA --:--:--" in capsys.readouterr().err
