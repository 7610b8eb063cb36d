"""Derived constants of a case and the variable time step, against their formulas by hand."""
import math

import numpy as np
import pytest

from solver.case import load_case
from solver.derived import derive
from solver.integrator import dsph_sound_term, variable_dt

CASE = "config/cases/spheric_test2.yaml"


def test_c0_from_the_fluid_depth_or_the_given_h_swl():
    auto = derive(load_case(CASE, ["h_swl=0"]))
    assert auto.h_swl == pytest.approx(0.55)             # top of the water column
    assert auto.c0 == pytest.approx(20.0 * math.sqrt(9.81 * 0.55))
    given = derive(load_case(CASE))                       # the reference run's c0 = 42.9 m/s
    assert given.c0 == pytest.approx(42.9, abs=0.05)


def test_negative_h_swl_is_rejected():
    from solver.case import CaseError
    with pytest.raises(CaseError, match="h_swl"):
        load_case(CASE, ["h_swl=-0.1"])


H, CFL, C_MAX = 0.094, 0.2, 45.0     # C_MAX: the sound term of either dt_rule


def rates(n=5, accel=9.81, visc=0.0):
    return np.zeros(n), np.zeros(n), np.full(n, -accel), np.full(n, visc)


def test_sound_and_viscous_terms_set_the_step_of_a_slow_flow():
    ax, ay, az, visc = rates(visc=30.0)
    dt = variable_dt(H, CFL, ax, ay, az, visc, C_MAX)
    assert dt == pytest.approx(CFL * H / (C_MAX + H * 30.0))


def test_large_force_limits_the_step():
    ax, ay, az, visc = rates(accel=1.0e6)
    dt = variable_dt(H, CFL, ax, ay, az, visc, C_MAX)
    assert dt == pytest.approx(CFL * math.sqrt(H / 1.0e6))


def test_dsph_sound_term_is_c0_unless_ten_times_the_fastest_particle_is_more():
    assert dsph_sound_term(42.9, 2.0) == 42.9          # JSphCpu::DtVariable: max(c0, 10 v_max)
    assert dsph_sound_term(42.9, 6.0) == pytest.approx(60.0)


@pytest.mark.parametrize("rule", ["dsph", "local"])
def test_time_step_of_a_simulation_follows_its_dt_rule(rule):
    from solver.simulation import Simulation
    from solver.state import AX, AZ, C, VISC_DT, VX, VZ
    sim = Simulation(load_case("config/cases/hydrostatic.yaml", [f"dt_rule={rule}", "threads=1"]))
    rng = np.random.default_rng(3)
    sim.fs[VX:VZ + 1, :sim.nf] = rng.normal(0.0, 1.0, size=(3, sim.nf))   # 10 |v|_max > c0 = 19.8 m/s
    sim._sort()
    sim._rates()
    r, h, n = sim.rates, sim.d.h, sim.nf
    acc = r[AX:AZ + 1, :n].copy()
    if rule == "dsph":
        acc[2] += sim.case["gravity"]                                   # without gravity
        sound = max(sim.d.c0, 10.0 * np.sqrt((sim.fs[VX:VZ + 1, :n] ** 2).sum(0)).max())
        assert sound > sim.d.c0
    else:
        sound = sim.fpc[C, :n].max()
    expected = sim.case["cfl"] * min(math.sqrt(h / np.sqrt((acc**2).sum(0)).max()),
                                     h / (sound + h * r[VISC_DT, :n].max()))
    assert sim._time_step() == pytest.approx(expected, rel=1e-12)
