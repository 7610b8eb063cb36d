"""Solids and fluid on the dp lattice, as GenCase builds them (solver/lattice.py, solver/geometry.py)."""
import re
import warnings

import numpy as np
import pytest

from solver import boundary
from solver.case import load_case
from solver.derived import derive
from solver.geometry import (FluidMassWarning, build_particles, count_inside_solids, geometry_attributes,
                             inside_solid)
from solver.shapes import to_frame

CAPASSO = "config/cases/capasso2021.yaml"
SPHERIC = "config/cases/spheric_test2.yaml"
HYDRO = "config/cases/hydrostatic.yaml"
THICK = ["bc=mdbc", "walls.0.thicken=true", "walls.1.thicken=true", "gate.thicken=true"]
# a still-water column 0.15 m wide at dp 0.02 m: 7.5 spacings across (the example)
NARROW = ["dp=0.02", "tank.length=0.1", "tank.width=0.15", "fluid.0.max=[0.1, 0.15, 0.1]"]


def _build(path, overrides):
    case = load_case(path, overrides)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FluidMassWarning)
        return case, build_particles(case, derive(case))


@pytest.fixture(scope="module")
def capasso():
    return _build(CAPASSO, ["dp=0.02"])   # walls 0.01 m thick, an obstacle turned by -28.07 deg


@pytest.fixture(scope="module")
def spheric():
    return _build(SPHERIC, [])            # the box that got 53.7 mm spacings before


@pytest.mark.parametrize("which", ["capasso", "spheric"])
def test_solid_particles_lie_dp_apart_on_their_own_axes(which, request):
    case, parts = request.getfixturevalue(which)
    dp = case["dp"]
    for solid, part in zip(parts.solids, parts.parts):
        pts = parts.bound_pos[part.start:part.start + part.count]
        index = to_frame(pts, solid.centre, solid.angle_deg) / dp - 0.5    # cell centres: whole numbers
        np.testing.assert_allclose(index, np.round(index), atol=1e-6, err_msg=solid.name)
        for axis in range(3):   # every layer present: consecutive indices, so exactly dp apart
            layers = np.unique(np.round(index[:, axis]))
            np.testing.assert_array_equal(np.diff(layers), 1.0, err_msg=f"{solid.name} axis {axis}")
    assert any(s.kind == "obstacle" and s.angle_deg != 0.0 for s in parts.solids) or which == "spheric"


@pytest.mark.parametrize("which", ["capasso", "spheric"])
def test_modelled_surface_is_within_half_dp_of_nominal_and_half_dp_beyond_the_particles(which, request):
    case, parts = request.getfixturevalue(which)
    dp = case["dp"]
    for solid, part in zip(parts.solids, parts.parts):
        for face, value in solid.deviations().items():
            assert abs(value) <= 0.5 * dp + 1e-12, (solid.name, face, value)
        if solid.kind in ("wall", "gate", "obstacle"):
            local = to_frame(parts.bound_pos[part.start:part.start + part.count], solid.centre, solid.angle_deg)
            for axis, side in solid.faces:
                outer = local[:, axis].max() + 0.5 * dp if side else local[:, axis].min() - 0.5 * dp
                assert outer == pytest.approx((solid.hi if side else solid.lo)[axis], abs=1e-9), (solid.name, axis)
    attrs = geometry_attributes(parts, derive(case).mass)
    assert 0.0 < attrs["surface_deviation_obstacle" if which == "capasso" else "surface_deviation_box"] <= 0.5 * dp


def test_fluid_block_not_a_multiple_of_dp_holds_the_lattice_points_inside_it():
    case = load_case(HYDRO, NARROW)
    with pytest.warns(FluidMassWarning, match=r"-6.7% off the nominal 1.5 kg"):
        parts = build_particles(case, derive(case))
    y = parts.fluid_pos[:, 1]
    assert len(np.unique(np.round(y, 9))) == 7 and y.max() < 0.15 - 0.5 * case["dp"] + 1e-12   # none on the wall
    attrs = geometry_attributes(parts, derive(case).mass)
    assert attrs["fluid_mass_built"] == pytest.approx(1.4) and attrs["fluid_mass_nominal"] == pytest.approx(1.5)
    # the tank's side wall moved to the nearest plane, y = 0.14; mDBC ghost nodes mirror across it
    tank = parts.solids[0]
    assert tank.deviations()["yW"] == pytest.approx(-0.01)
    shell = parts.bound_pos[: parts.parts[0].count]
    behind = (shell[:, 1] > tank.hi[1]) & (shell[:, 0] > 0) & (shell[:, 0] < tank.hi[0]) & (shell[:, 2] > 0)
    mid = shell[behind] + 0.5 * parts.bound_ghost[: parts.parts[0].count][behind]
    np.testing.assert_allclose(mid[:, 1], 0.14, atol=1e-12)


def test_fluid_block_on_the_lattice_has_its_nominal_mass_without_a_warning():
    case = load_case(HYDRO)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FluidMassWarning)
        parts = build_particles(case, derive(case))
    assert len(parts.fluid_pos) * derive(case).mass == pytest.approx(parts.fluid_mass_nominal, rel=1e-12)


def test_thickened_wall_grows_away_from_the_reservoir_and_eats_no_fluid(capasso):
    dp = 0.02
    case, parts = _build(CAPASSO, ["dp=0.02"] + THICK)
    plain = capasso[1]
    assert len(parts.fluid_pos) == len(plain.fluid_pos)
    for solid in parts.solids:
        if solid.kind in ("wall", "gate"):
            assert solid.end[0] - solid.first[0] == 3, solid.name       # three layers across
            assert solid.deviations()["-x"] == pytest.approx(-0.5 * dp)  # reservoir face: nearest plane, 0.24 m
            assert solid.lo[0] == pytest.approx(0.24)
    ghost_mid = parts.bound_pos + 0.5 * parts.bound_ghost
    walls = parts.bound_mode == boundary.MDBC
    assert ghost_mid[walls, 0].min() >= -1e-12                          # no ghost mirrored out of the tank
    assert parts.fluid_pos[:, 0].max() < 0.24                            # the reservoir keeps its 12 columns


def test_points_inside_solids_are_counted_once_and_the_gate_moves_with_its_rise():
    """Known points against the Capasso solids at dp 0.02, thickened (modelled: walls and gate
    x 0.24-0.30, the obstacle turned by -28.07 deg about (0.595, 0.25), no lid)."""
    case, parts = _build(CAPASSO, ["dp=0.02"] + THICK)
    solids = {s.name: s for s in parts.solids}
    ob = solids["obstacle"]
    half = 0.5 * (ob.hi - ob.lo)
    mid = 0.5 * (ob.lo + ob.hi)
    along = to_frame(np.array([[1.0, 0.0, 0.0]]), np.zeros(2), -ob.angle_deg)[0]   # obstacle's own x, globally
    centre = np.array([ob.centre[0], ob.centre[1], 0.05]) + (mid[0] - ob.centre[0]) * along
    cases = [
        ([0.5, 0.25, -0.005], True),                 # in the floor
        ([-0.005, 0.25, 0.1], True),                 # in the upstream end wall
        ([0.5, 0.25, 0.40], False),                  # above the open tank
        ([-0.005, 0.25, 0.40], False),               # above the end wall's top (outside the tank)
        ([0.27, 0.1, 0.1], True),                    # in wall_right
        ([0.27, 0.25, 0.1], True),                   # in the gate, down
        ([0.23, 0.25, 0.1], False),                  # reservoir, in front of the gate
        (list(centre), True),                        # the obstacle's centre
        (list(centre + (half[0] + 0.003) * along), False),   # just past its end along its own axis
        (list(centre + (half[0] - 0.003) * along), True),    # just inside it
        ([0.27, 0.1, -0.005], True),                 # in the floor under a wall: counted once
    ]
    pts = np.array([p for p, _ in cases])
    expected = [inside for _, inside in cases]
    got = np.zeros(len(pts), bool)
    for s in parts.solids:
        got |= inside_solid(pts, s)
    assert list(got) == expected
    assert count_inside_solids(pts, parts.solids, 0.0) == sum(expected)
    # the gate risen by 0.3 m: its old place is open, its new one solid
    risen = np.array([[0.27, 0.25, 0.1], [0.27, 0.25, 0.45]])
    assert list(inside_solid(risen, solids["gate"], rise=0.3)) == [False, True]
    assert list(inside_solid(risen, solids["gate"], rise=0.0)) == [True, False]


@pytest.mark.parametrize("path, dp", [(SPHERIC, 0.047), (CAPASSO, 0.02)])
def test_mass_warning_names_nearby_spacings_that_hold_the_water(path, dp):
    """SPHERIC at its reference dp builds 1.046 of its water, Capasso at dp 0.02 0.896 (the
    reservoir's 0.25 and 0.15 m are 12.5 and 7.5 spacings). The warning names the nearest dp
    below and above at which the blocks fit; built there, each holds its water to 1 %."""
    case = load_case(path, [f"dp={dp}"])
    with pytest.warns(FluidMassWarning) as record:
        build_particles(case, derive(case))
    message = str(record[0].message)
    named = [float(v) for v in re.findall(r"dp = ([0-9.e-]+) m", message.split("within 25 % of dp")[1])]
    assert len(named) == 2 and named[0] < dp < named[1], message
    for spacing in named:
        case = load_case(path, [f"dp={spacing}"])
        with warnings.catch_warnings():
            warnings.simplefilter("error", FluidMassWarning)
            parts = build_particles(case, derive(case))
        assert len(parts.fluid_pos) * derive(case).mass == pytest.approx(parts.fluid_mass_nominal, rel=0.01)
