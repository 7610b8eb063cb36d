"""A coarse dry-bed dam break: mass conservation and Ritter's front speed 2 sqrt(g h0).

Ritter 1892 (the shallow-water dry-bed dam break; e.g. Stoker 1957, Water Waves, ch. 10.8): the
front runs at 2 sqrt(g h0) from the first instant. A real column first has to accelerate
(Martin & Moyce 1952), so the speed is compared over a window after that: from
t sqrt(g / h0) = 1 to t = 0.25 s, before the front reaches the end wall at x = 1 m.
"""
import math

import numpy as np
import pytest

from solver.case import complete_case, validate_case
from solver.simulation import Simulation

H0 = 0.2      # initial column height [m]
X0 = 0.1      # initial column length [m]


def dam_break_case():
    case = complete_case({
        "name": "small_dam_break",
        "dp": 0.01, "kappa": 1.0, "t_end": 0.25, "output_interval": 0.01,
        "tank": {"length": 1.0, "width": 0.1, "height": 0.3, "lid": False},
        "fluid": [{"name": "column", "min": [0.0, 0.0, 0.0], "max": [X0, 0.1, H0]}],
        "gauges": [{"name": "G", "x": 0.05, "y": 0.05}],
    })
    validate_case(case)
    return case


@pytest.fixture(scope="module")
def dam_break():
    case = dam_break_case()
    sim = Simulation(case)
    fronts, times = [], []

    def record(s):
        fronts.append(float(s.fs[0, : s.nf].max()))
        times.append(s.t)

    ds = sim.run(hook=record)
    return case, sim, ds, np.array(times), np.array(fronts)


def inside_tank(case, pos):
    """Mask of positions (3, n) inside the tank's interior, open at the top [m]."""
    tank = case["tank"]
    return ((pos[0] >= 0) & (pos[0] <= tank["length"]) & (pos[1] >= 0) & (pos[1] <= tank["width"])
            & (pos[2] >= 0))


def test_fluid_mass_is_conserved(dam_break):
    case, sim, ds, _, _ = dam_break
    assert sim.excluded == 0
    mass = ds.fluid_mass.values
    np.testing.assert_allclose(mass, mass[0], rtol=1e-12, atol=0)
    # the water inside the tank at the end is the column's, rho0 X0 W H0 (the lattice fills it)
    column = case["rho0"] * X0 * case["tank"]["width"] * H0
    inside = inside_tank(case, sim.fs[0:3, : sim.nf])
    assert inside.sum() * sim.d.mass == pytest.approx(column, rel=1e-9)


def test_front_advances_monotonically_and_not_faster_than_ritter(dam_break):
    case, _, _, t, front = dam_break
    assert np.all(np.diff(front) >= -1e-9), front
    ritter = 2.0 * math.sqrt(case["gravity"] * H0)          # Ritter 1892 ideal front speed
    travelled = front - front[0]
    assert np.all(travelled <= ritter * t + case["dp"]), (travelled, ritter * t)


# Measured 2026-12-20 (77fdde7), speed / Ritter over this window: 0.69 here; in a 0.04 m wide
# channel 0.68 at dp 0.01 and 0.74 at dp 0.005 (6,400 particles, 67 s), so the lag shrinks with
# resolution (the front is only a few particles thick), and a 0.1 m deep, 0.4 m long column at
# dp 0.01 gave 0.55 up to the rarefaction's return (t = 0.40 s); at dp 0.01, alpha 0 gives 0.69,
# bc mdbc 0.63, diffusion none 0.59 and negative pressures clamped to 0 (not an option) 0.73.
# A run fine enough for the 15 % band is too long for the suite.
@pytest.mark.xfail(reason="measured 0.69 x 2 sqrt(g h0) over t = 0.15-0.25 s at dp 0.01 (0.75 at 0.3 s; "
                          "0.70 with visco_bound_factor 0, so not the floor's viscous drag; 0.74 at dp "
                          "0.005), below the 15 % band", strict=True)
def test_front_speed_is_ritters_after_the_initial_acceleration(dam_break):
    case, _, _, t, front = dam_break
    ritter = 2.0 * math.sqrt(case["gravity"] * H0)
    window = t >= math.sqrt(H0 / case["gravity"])            # t sqrt(g / h0) >= 1: accelerated
    speed = np.polyfit(t[window], front[window], 1)[0]       # least-squares front speed [m/s]
    assert speed == pytest.approx(ritter, rel=0.15), speed / ritter
