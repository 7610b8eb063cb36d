"""mDBC2 (DualSPHysics v5.4 SlipMode 2 / 3 and MDBC2_NoPen; solver/mdbc2.py): pressure cloning,
dry particles switched off, the mirrored wall velocity, and the no-penetration correction."""
import numpy as np
import pytest

from solver import integrator
from solver.boundary import MDBC
from solver.case import CaseError, load_case
from solver.mdbc import solve4
from solver.mdbc2 import invert4, no_penetration_velocities
from solver.simulation import Simulation
from solver.single import PARKED_X, SX
from solver.state import AX, FLUID_ROWS, GZ, MODE, ON, RHO, SAVED, TVX, TVY, TVZ, VX, VZ, X, Y, Z

HYDRO = "config/cases/hydrostatic.yaml"
DEPTH = 0.1      # still-water depth of the hydrostatic case [m]


def _settled(slip: str, steps: int = 150) -> Simulation:
    """The hydrostatic tank under mDBC2, ``steps`` steps after a hydrostatic start, with the
    boundary state evaluated at the end."""
    case = load_case(HYDRO, ["bc=mdbc", f"mdbc_slip={slip}", "boundary_init=hydrostatic", "t_end=0.05"])
    sim = Simulation(case)
    for _ in range(steps):
        sim.step()
    sim._sort()
    sim._boundary_state()
    return sim


@pytest.fixture(scope="module")
def noslip():
    return _settled("noslip")


def _layer(sim, axis: int, value: float, margin: float = 0.02):
    """Mask of the boundary particles at coordinate ``value`` along ``axis``, away from the edges."""
    bs, nb = sim.bs, sim.nb
    mask = np.abs(bs[axis, :nb] - value) < 1e-9
    for other in {X, Y, Z} - {axis}:
        mask &= (bs[other, :nb] > margin) & (bs[other, :nb] < DEPTH - margin)
    return mask


def test_invert4_matches_numpy_and_four_solves():
    """The inverse and determinant against numpy, also where rows must be swapped (a permuted
    diagonally dominant matrix), and against the columns that ``solve4`` gives for the unit
    right-hand sides, to round-off: the one elimination does what four did."""
    rng = np.random.default_rng(5)
    inv, lu = np.zeros((4, 4)), np.zeros((4, 4))
    for trial in range(20):
        a = rng.normal(size=(4, 4)) + 3 * np.eye(4)
        if trial % 2:
            a = a[rng.permutation(4)]          # pivoting needed
        det = invert4(a, inv, lu)
        np.testing.assert_allclose(inv, np.linalg.inv(a), atol=1e-12)
        assert det == pytest.approx(np.linalg.det(a), rel=1e-12)
        for col in range(4):
            unit, out = np.eye(4)[col].copy(), np.zeros(4)
            assert solve4(a.copy(), unit, out) == pytest.approx(det, rel=1e-14)
            np.testing.assert_allclose(inv[:, col], out, rtol=1e-14, atol=1e-15)
    assert invert4(np.ones((4, 4)), inv, lu) == 0.0     # singular


def test_pressure_cloning_gives_the_wall_layer_its_hydrostatic_pressure(noslip):
    """p_b = p_ghost + rho0 g (z_ghost - z_b) on the floor: the first layer (z = -dp/2) reads
    rho0 g (H + dp/2); without the cloning term it would read the ghost node's rho0 g (H - dp/2),
    10 % less, and with its sign reversed 19 % less."""
    sim, case = noslip, noslip.case
    rho_g = case["rho0"] * case["gravity"]
    p = sim.bpc[0, : sim.nb]
    floor = _layer(sim, Z, -0.5 * case["dp"])
    assert floor.sum() >= 25
    expected = rho_g * (DEPTH + 0.5 * case["dp"])
    assert p[floor].mean() == pytest.approx(expected, rel=0.02), (p[floor].mean(), expected)
    side = _layer(sim, X, -0.5 * case["dp"])    # normal along x: cloning adds nothing, p follows the depth
    z = sim.bs[Z, : sim.nb][side]
    assert np.abs(p[side] - rho_g * (DEPTH - z)).mean() < 0.02 * rho_g * DEPTH


def test_dry_wall_particles_are_switched_off_and_leave_the_fluid_sums(noslip):
    sim, case = noslip, noslip.case
    bs, nb = sim.bs, sim.nb
    mdbc = sim.bi[MODE, :nb] == MDBC
    ghost_z = bs[Z, :nb] + bs[GZ, :nb]
    dry = mdbc & (ghost_z > DEPTH + 2.5 * sim.d.h)        # no fluid within 2h of the ghost node
    wet = mdbc & (ghost_z < DEPTH - 2.5 * sim.d.h)
    assert dry.sum() > 100 and wet.sum() > 100
    assert np.all(bs[ON, :nb][dry] == 0.0) and np.all(bs[RHO, :nb][dry] == case["rho0"])
    assert np.all(bs[ON, :nb][wet] == 1.0)
    assert np.all(sim.b32[SX, :nb][dry] == np.float32(PARKED_X))      # out of every kernel support
    assert np.all(sim.b32[SX, :nb][wet] != np.float32(PARKED_X))


@pytest.mark.parametrize("slip, sign", [("noslip", -1.0), ("freeslip", 1.0)])
def test_wall_velocity_is_the_mirrored_ghost_velocity(noslip, slip, sign):
    """Fluid moving at U along the floor: the ghost node's Shepard velocity is U, so the floor
    particles take 2 v_wall - U = -U (no-slip) or U (free slip), tangential part only."""
    sim = noslip if slip == "noslip" else _settled("freeslip", steps=1)
    u = 0.3
    sim.fs[VX:VZ + 1, : sim.nf] = 0.0
    sim.fs[VX, : sim.nf] = u
    sim.fs[VZ, : sim.nf] = -0.1        # a normal component too: the fluid's viscosity sees none of it
    sim._boundary_state()
    floor = _layer(sim, Z, -0.5 * sim.case["dp"])
    np.testing.assert_allclose(sim.bs[TVX, : sim.nb][floor], sign * u, rtol=1e-5)
    np.testing.assert_allclose(sim.bs[TVY, : sim.nb][floor], 0.0, atol=1e-9)
    np.testing.assert_allclose(sim.bs[TVZ, : sim.nb][floor], 0.0, atol=1e-9)


def test_no_slip_wall_drags_the_flow_and_free_slip_does_not():
    """A uniform flow U along the floor of still water: the lowest fluid layer's mean
    acceleration along the flow is the wall's viscous drag.  No-slip sees the relative velocity
    2U, mDBC with the wall at rest U, free slip 0."""
    drag = {}
    for slip in ("noslip", "vel0", "freeslip"):
        sim = _settled(slip, steps=1)
        sim.fs[VX, : sim.nf] = 0.3
        sim._rates()
        z = sim.fs[Z, : sim.nf]
        lowest = (z < z.min() + 0.5 * sim.case["dp"]) & (sim.fs[X, : sim.nf] > 0.02) & (sim.fs[X, : sim.nf] < 0.08)
        drag[slip] = float(sim.rates[AX, : sim.nf][lowest].mean())
    assert drag["noslip"] < drag["vel0"] < 0.0, drag
    assert abs(drag["freeslip"]) < 0.1 * abs(drag["vel0"]), drag


def _no_penetration_request(sim, height, w, in_offsets):
    """Put one fluid particle at (0.045, 0.045, height), above the floor's boundary particle at
    (0.045, 0.045, -dp/2), moving down at w and along the floor at 0.3 m/s, every other fluid
    particle at rest; return (its correction row [dv_x, dv_y, dv_z, count], every other row)."""
    sim.fs[VX:VZ + 1, : sim.nf] = 0.0
    i = int(np.argmin(np.hypot(sim.fs[X, : sim.nf] - 0.045, sim.fs[Y, : sim.nf] - 0.045) + sim.fs[Z, : sim.nf]))
    sim.fs[X:Z + 1, i] = (0.045, 0.045, height)
    sim.fs[VX, i], sim.fs[VZ, i] = 0.3, -w
    sim._sort()
    j = int(np.argmin(np.abs(sim.fs[X, : sim.nf] - 0.045) + np.abs(sim.fs[Y, : sim.nf] - 0.045)
                      + np.abs(sim.fs[Z, : sim.nf] - height)))
    corr = np.zeros((4, sim.nf))
    no_penetration_velocities(sim.nf, sim.fs, sim.bs, sim.bi[MODE], sim.bcells.start, sim.grid_args,
                              sim.case["dp"], in_offsets, sim._rows, corr)
    return corr[:, j], np.delete(corr, j, axis=1)


def test_no_penetration_correction_follows_dualsphysics_formula(noslip):
    """A fluid particle on the floor's modelled surface (dp/2 above its first layer), moving
    down at w and along the floor at u: every first-layer particle within 1.25 dp (unit normal
    +z) asks, on the z axis only, for dv_z = -(3 - 4 max(|r_z / n_z|, 0.25)) v_z n_z^2 = 2 w
    (|r_z| = dp/2 < 0.25 m: factor 2, DualSPHysics v5.4 ComputeNoPenVel), so the approaching
    component is mirrored; nothing on x, where the particle does not approach a wall; moving up
    it asks for nothing."""
    for w, expected, asked in ((0.2, 2.0 * 0.2, True), (-0.2, 0.0, False)):
        mine, others = _no_penetration_request(noslip, 0.0, w, in_offsets=False)
        assert (mine[3] > 0) == asked
        np.testing.assert_allclose(mine[:3], (0.0, 0.0, expected), atol=1e-12)
        assert np.all(others[3] == 0)                 # particles at rest ask for nothing


@pytest.mark.parametrize("depth, factor", [(0.25, 2.0), (0.5, 1.0), (0.625, 0.5), (0.74, 0.04), (0.8, 0.0)])
def test_no_penetration_ratio_in_ghost_offsets_ramps_with_distance(noslip, depth, factor):
    """mdbc_nopen_ratio 'offset': the ratio |r_z / n_z| in units of the floor's ghost offset
    L = dp, so the factor 3 - 4 max(ratio, 0.25) is 2 at dp/4 from the boundary particle, 1 on
    the modelled surface (the approach is stopped), 0.5 at 5 dp/8 and 0 beyond the layer limit
    3 dp/4 (no request at all there)."""
    dp = noslip.case["dp"]
    mine, _ = _no_penetration_request(noslip, (depth - 0.5) * dp, 0.2, in_offsets=True)
    np.testing.assert_allclose(mine[:3], (0.0, 0.0, factor * 0.2), atol=1e-9)
    assert (mine[3] > 0) == (depth < 0.75)


def test_no_penetration_replaces_only_the_corrected_axes():
    """Axis z corrected: v_z = v_z^n + dv_z, z = z^n + dt v_z; x and y keep what correct_fluid
    wrote (their accelerations), as in DualSPHysics' ComputeSymplecticCorrT."""
    s = np.zeros((FLUID_ROWS, 2))
    s[SAVED + X:SAVED + Z + 1] = [[0.0, 1.0], [0.0, 1.0], [0.01, 0.5]]
    s[SAVED + VX:SAVED + VZ + 1] = [[0.1, 0.1], [0.0, 0.0], [-0.2, -0.2]]
    s[X:VZ + 1] = 7.0                               # what correct_fluid wrote: overwritten where asked
    corr = np.array([[0.0, 0.0], [0.0, 0.0], [0.3, 0.0], [2.0, 0.0]])
    integrator.apply_no_penetration(2, s, corr, 1e-3)
    np.testing.assert_allclose(s[[X, Y, VX, VX + 1], 0], 7.0)
    assert s[VZ, 0] == pytest.approx(0.1) and s[Z, 0] == pytest.approx(0.01 + 1e-4)
    assert np.all(s[X:VZ + 1, 1] == 7.0)


def test_no_penetration_needs_mdbc2():
    with pytest.raises(CaseError, match=r"mdbc_no_penetration=True: needs mdbc_slip 'noslip' or 'freeslip'"):
        load_case(HYDRO, ["bc=mdbc", "mdbc_no_penetration=true"])


@pytest.mark.parametrize("sets", [["bc=mdbc"], ["bc=mdbc", "mdbc_slip=noslip"]], ids=["mdbc", "mdbc2"])
def test_wall_pressure_probe_reads_the_hydrostatic_load_on_a_side_wall(sets):
    """A probe on the face x = 0 at height z reads rho0 g (level - z) from the wall layer (within
    3 %; the level from the gauge, which stands about 1.4 % above the nominal 0.1 m after the
    start), and the probe without a face normal reads NaN (no wall particle faces it)."""
    z = 0.04
    case = load_case(HYDRO, sets + ["t_end=0.2", "output_interval=0.05",
                                    f"probes=[{{name: wall, x: 0.0, y: 0.05, z: {z}, normal: [1, 0, 0]}}, "
                                    "{name: bottom, x: 0.05, y: 0.05, z: 0.015}]"])
    ds = Simulation(case).run()
    late_times = ds.time >= 0.1
    level = ds.water_level.isel(gauge=0).where(late_times, drop=True).values
    expected = case["rho0"] * case["gravity"] * (level - z)
    late = ds.wall_pressure.sel(probe="wall").where(late_times, drop=True).values
    assert np.all(np.abs(late - expected) < 0.03 * expected), (late, expected)
    assert np.all(np.isnan(ds.wall_pressure.sel(probe="bottom").values))
    assert ds.wall_pressure.attrs["units"] == "Pa"
