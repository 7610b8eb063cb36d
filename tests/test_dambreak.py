"""A dry-bed dam break in a narrow channel: mass conservation and Ritter's front speed 2 sqrt(g h0).

Ritter 1892 (the shallow-water dry-bed dam break on a frictionless bed; e.g. Stoker 1957, Water
Waves, ch. 10.8): the front runs at 2 sqrt(g h0) from the first instant. A real column first has
to accelerate (Martin & Moyce 1952), so the speed is compared over a window after that.

What sets the size of the case (measured 2026-12-20 at f331647, max-x front, in a 0.04 m wide
channel, h0 = 0.2 m, x0 = 0.1 m, speed / 2 sqrt(g h0) in 0.05 s windows):

- The front stops accelerating at t sqrt(g / h0) = 2.8 (t = 0.40 s). Over t = 0.143-0.25 s,
  the window used before, it is still accelerating (from 0.63 to 0.79 at dp 0.005 m), so a speed
  fitted there is low at any dp.
- The plateau depends on the resolution, because the front is only a few particles thick:
  0.69 at dp = h0 / 20 (0.01 m) and 0.856 at dp = h0 / 40 (0.005 m); 0.874 at h0 / 40 with
  visco_bound_factor 0.
- Ritter's bed is frictionless, so the walls get no artificial viscosity here
  (visco_bound_factor 0, DualSPHysics' ViscoBoundFactor).
- The run: 6,400 fluid particles, about 8,600 steps, about 2 min on 2 cores.
- Broken physics fails the speed test: diffusion none gives 0.837, alpha 0.1 gives 0.815, and
  0.9 g in the momentum equation gives 0.829.
"""
import math

import numpy as np
import pytest

from solver.case import complete_case, validate_case
from solver.simulation import Simulation

H0 = 0.2      # initial column height [m]
X0 = 0.1      # initial column length [m]
WIDTH = 0.04  # channel width [m]: 8 particles across at DP
DP = 0.005    # [m]: h0 / 40; h0 / 20 gives 0.69 x Ritter (module docstring)
T_END = 0.5   # [s] the front is at about 1.09 m then, short of the end wall at 1.3 m
ACCELERATED = 2.8   # t sqrt(g / h0) from which the front speed is steady (module docstring)


def dam_break_case():
    case = complete_case({
        "name": "channel_dam_break",
        "dp": DP, "kappa": 1.0, "t_end": T_END, "output_interval": 0.01,
        "visco_bound_factor": 0.0,      # a frictionless bed, as Ritter's
        "tank": {"length": 1.3, "width": WIDTH, "height": 0.3, "lid": False},
        "fluid": [{"name": "column", "min": [0.0, 0.0, 0.0], "max": [X0, WIDTH, H0]}],
        "gauges": [{"name": "G", "x": 0.05, "y": WIDTH / 2}],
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


def test_front_speed_is_ritters_once_accelerated(dam_break):
    case, _, _, t, front = dam_break
    g = case["gravity"]
    ritter = 2.0 * math.sqrt(g * H0)
    window = t >= ACCELERATED * math.sqrt(H0 / g)            # t = 0.40-0.50 s
    speed = np.polyfit(t[window], front[window], 1)[0]       # least-squares front speed [m/s]
    assert speed == pytest.approx(ritter, rel=0.15), speed / ritter
