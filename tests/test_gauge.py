"""The water-level gauge reads the free surface of the water below it, not fluid flying above it.

DualSPHysics' SWL gauge (JDsGaugeItem.cpp, JGaugeSwl::CalculeCpuT; Capasso et al. 2021, eqs.
14-15) walks up from the floor and stops at the first wet-to-dry crossing.
"""
import math

import numpy as np
import pytest

from solver.case import complete_case, validate_case
from solver.measure import first_surface_crossing
from solver.simulation import Simulation

DP = 0.01         # particle spacing [m]
LAYER = 0.05      # depth of the still layer on the floor [m]
BLOCK = (0.15, 0.20)   # bottom and top of the detached block above it [m], > 2h above the layer


def layer_and_block_case():
    """A 0.1 x 0.1 m tank with a still layer and, over the gauge, a block of fluid not touching it."""
    case = complete_case({
        "name": "layer_and_block", "dp": DP, "t_end": 0.01, "output_interval": 0.01,
        "tank": {"length": 0.1, "width": 0.1, "height": 0.25, "lid": False},
        "fluid": [{"name": "layer", "min": [0.0, 0.0, 0.0], "max": [0.1, 0.1, LAYER]},
                  {"name": "block", "min": [0.02, 0.02, BLOCK[0]], "max": [0.08, 0.08, BLOCK[1]]}],
        "gauges": [{"name": "G", "x": 0.05, "y": 0.05}],
        "h_swl": LAYER,
    })
    validate_case(case)
    return case


def test_gauge_under_a_detached_block_reads_the_layer_depth():
    sim = Simulation(layer_and_block_case())
    level = float(sim.sample()["water_level"][0])
    # the kernel mass falls to half of rho0 at the layer's top surface; the lattice puts it there
    # within half a spacing (the gauge samples every dp/2 and interpolates between them)
    assert abs(level - LAYER) < 0.5 * DP, level


Z = np.linspace(0.0, 0.3, 7)    # samples every 0.05 m


def test_dry_gauge_reads_the_bottom_sample():
    assert first_surface_crossing(np.zeros(7), Z, 500.0) == 0.0


def test_gauge_wet_to_the_top_reads_the_top_sample():
    profile = np.array([0.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0])
    assert first_surface_crossing(profile, Z, 500.0) == pytest.approx(0.3)


def test_crossing_is_interpolated_between_the_wet_and_the_dry_sample():
    profile = np.array([1000.0, 1000.0, 750.0, 250.0, 0.0, 900.0, 0.0])
    # 750 -> 250 between z = 0.10 and 0.15: the limit 500 lies half way; the wet sample at 0.25 is spray
    assert first_surface_crossing(profile, Z, 500.0) == pytest.approx(0.125)


def test_jet_over_a_dry_floor_reads_its_own_top():
    """The first wet sample can be in the jet; the surface is the first dry sample above it
    (docs/measurements.md, as in DualSPHysics)."""
    profile = np.array([0.0, 0.0, 1000.0, 750.0, 250.0, 0.0, 0.0])
    assert first_surface_crossing(profile, Z, 500.0) == pytest.approx(0.175)


def sheet_case(layers, kappa=2.0 / math.sqrt(3.0), bottom=0.0):
    """A still sheet `layers` particles deep, its underside `bottom` above the floor of a
    0.2 x 0.2 m tank (h = 2 dp by default); returns the case and the sheet's top [m]."""
    top = bottom + layers * DP
    case = complete_case({
        "name": "sheet", "dp": DP, "kappa": kappa, "t_end": 0.01, "output_interval": 0.01,
        "tank": {"length": 0.2, "width": 0.2, "height": 0.1, "lid": False},
        "fluid": [{"name": "sheet", "min": [0.0, 0.0, bottom], "max": [0.2, 0.2, top]}],
        "gauges": [{"name": "G", "x": 0.1, "y": 0.1}],
        "h_swl": layers * DP,
    })
    validate_case(case)
    return case, top


@pytest.mark.parametrize("layers", [1, 2, 3])
def test_film_one_particle_deep_reads_dry_and_thicker_ones_their_depth(layers):
    """One layer fills less than half of any sample's kernel (the floor holds half of it at z = 0),
    so it reads 0; from two layers the free surface cuts the kernel in half, so the level is the
    depth (docs/measurements.md, "What the gauge's resolution costs")."""
    level = float(Simulation(sheet_case(layers)[0]).sample()["water_level"][0])
    expected = 0.0 if layers == 1 else layers * DP
    assert level == pytest.approx(expected, abs=0.1 * DP), level / DP


@pytest.mark.parametrize("kappa", [1.0, 1.2])
@pytest.mark.parametrize("layers", [1, 3])
def test_sheet_one_particle_deep_reads_dry_even_clear_of_the_floor(layers, kappa):
    """With the whole kernel around it, one particle layer still fills less than half of it
    (0.43 at kappa 1.0, 0.36 at kappa 1.2: h = kappa sqrt(3) dp is more than dp), so the gauge
    reads 0; three layers fill more than half at their middle, and a sheet over a dry floor reads
    as its own top (docs/measurements.md, "What the gauge's resolution costs"). The sheet is
    held 4 dp above the floor, as DBC carries the thin flow beyond the Capasso gate (README,
    "What the tables show")."""
    case, top = sheet_case(layers, kappa, bottom=4 * DP)
    level = float(Simulation(case).sample()["water_level"][0])
    expected = 0.0 if layers == 1 else top
    assert level == pytest.approx(expected, abs=0.25 * DP), (level, top)
