"""The compiled pair loops against brute-force NumPy evaluations of the same equations.

The loops visit neighbours through a trimmed cell stencil and run branch-free (masked SIMD
lanes); these tests check that this finds every pair within 2h and gives the sums of
docs/physics.md sections 4-8 (Monaghan 1992; Fourtakas et al. 2019; English et al. 2022), with the
reference written directly from the formulas over all particle pairs.

The fluid and DBC loops compute each pair in single precision (solver/single.py): about 6e-8
relative per operation, summed over 100-300 neighbours, so they are held to 1e-5 of the largest
value (measured: 8e-7); a wrong term or a missed neighbour is off by far more.  The mDBC ghost
sums are single precision sums of rho - rho0, held to 1e-5 of the largest density excess.
"""
# tolerance of the single-precision pair loops, relative to the largest |value| (see above)
SINGLE_RTOL = 1e-5
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from solver import cells
from solver.case import load_case
from solver.interaction import count_pairs, row_work
from solver.simulation import Simulation
from solver.state import AX, AY, AZ, DRHO, GX, GZ, MODE, ON, RHO, TVX, TVZ, VISC_DT, VX, VZ, X, Z

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "config" / "cases" / "hydrostatic.yaml"


def test_stencil_finds_every_pair_within_2h():
    rng = np.random.default_rng(1)
    h = 0.02
    pts = rng.uniform(0.0, 0.3, size=(1500, 3))
    grid = cells.make_grid(np.zeros(3), np.full(3, 0.3), 2.0 * h)
    data = np.vstack([pts.T, np.full(len(pts), 1000.0)])       # rows x, y, z, rho
    cl = cells.CellList(grid, len(pts))
    sorted_ = np.empty_like(data)
    assert cl.sort(data, sorted_, len(pts), 3, (0.0, np.inf)) == len(pts)
    x, y, z = sorted_[0], sorted_[1], sorted_[2]
    found = count_pairs(len(pts), x, y, z, x, y, z, cl.start, grid.args(), h, row_work())
    d2 = ((pts[:, None, :] - pts[None, :, :]) ** 2).sum(-1)
    expected = int(np.count_nonzero((d2 < 4 * h * h) & (d2 > 0)))
    assert found == expected


def _random_cells(rng, h):
    """3,000 random points in a 0.3 m cube, sorted into a grid of 2h-cells: (grid, cell list, sorted rows)."""
    pts = rng.uniform(0.0, 0.3, size=(3000, 3))
    grid = cells.make_grid(np.zeros(3), np.full(3, 0.3), 2.0 * h)
    data = np.vstack([pts.T, np.full(len(pts), 1000.0)])
    cl = cells.CellList(grid, len(pts))
    sorted_ = np.empty_like(data)
    cl.sort(data, sorted_, len(pts), 3, (0.0, np.inf))
    return grid, cl, sorted_


def test_stencil_rows_are_trimmed_in_x_to_the_support():
    """Every candidate a row offers lies within 2h of the point in x, plus one narrow x-cell
    (2h / X_SPLIT with 2h-cells): the trimming that makes the pair loops cheaper
    (docs/performance.md item 11).  Rows of whole cells would offer candidates up to 4h away."""
    rng = np.random.default_rng(2)
    h = 0.02
    grid, cl, sorted_ = _random_cells(rng, h)
    x_cell = grid.sides[0]
    rows = np.zeros((cells.MAX_ROWS, 2), np.int64)
    farthest = 0.0
    for p in rng.uniform(0.05, 0.25, size=(50, 3)):
        n = cells.neighbour_rows(p[0], p[1], p[2], grid.args(), rows)
        for lo, hi in rows[:n]:
            cand = sorted_[0, cl.start[lo]:cl.start[hi]]
            if cand.size:
                farthest = max(farthest, float(np.abs(cand - p[0]).max()))
    assert 2.0 * h < farthest <= 2.0 * h + x_cell


def test_a_shorter_reach_keeps_every_point_within_it_in_the_same_order():
    """``rows_within`` (the no-penetration pass's stencil, 1.25 dp): every point within the reach
    is among its candidates, in the order the 2h stencil visits it (so the pass's sums keep
    their order), and it offers fewer candidates than the 2h stencil."""
    rng = np.random.default_rng(3)
    h = 0.02
    grid, cl, sorted_ = _random_cells(rng, h)
    reach = 0.6 * h
    rows = np.zeros((cells.MAX_ROWS, 2), np.int64)
    offered = {"2h": 0, "reach": 0}

    def within(p, stencil):
        n = stencil(rows)
        idx = np.concatenate([np.arange(cl.start[lo], cl.start[hi]) for lo, hi in rows[:n]] or [[]]).astype(int)
        d2 = ((sorted_[:3, idx].T - p) ** 2).sum(-1)
        return idx, idx[d2 < reach * reach]

    for p in rng.uniform(0.05, 0.25, size=(50, 3)):
        full, near_full = within(p, lambda r: cells.neighbour_rows(p[0], p[1], p[2], grid.args(), r))
        short, near_short = within(p, lambda r: cells.rows_within(p[0], p[1], p[2], reach, grid.args(), r))
        expected = np.flatnonzero(((sorted_[:3].T - p) ** 2).sum(-1) < reach * reach)
        assert sorted(near_short) == sorted(expected.tolist())
        assert near_short.tolist() == near_full.tolist()
        offered["2h"] += full.size
        offered["reach"] += short.size
    assert offered["reach"] < 0.5 * offered["2h"]


def _perturbed(overrides, threads=1):
    """The hydrostatic box with fluid positions, velocities and densities stirred (every term active)."""
    sim = Simulation(load_case(CASE, overrides + [f"threads={threads}"]))
    rng = np.random.default_rng(7)
    dp = sim.case["dp"]
    n = sim.nf
    sim.fs[X:Z + 1, :n] += rng.uniform(-0.25, 0.25, size=(3, n)) * dp
    sim.fs[VX:VZ + 1, :n] = rng.normal(0.0, 0.3, size=(3, n))
    sim.fs[RHO, :n] = rng.uniform(995.0, 1010.0, n)
    sim.bs[RHO] = rng.uniform(1000.0, 1008.0, sim.nb)
    sim._sort()
    sim._rates()
    return sim


def _tait(rho, sim):
    r = rho / sim.case["rho0"]
    return sim.d.b * (r**7 - 1.0), sim.d.c0 * r**3


def _hydrostatic(dz, sim):
    """Fourtakas' rho^H_ab: exact (pow, in float64) or its first term (docs/physics.md section 4)."""
    c, d = sim.case, sim.d
    if c["diffusion"] not in ("fourtakas", "fourtakas_partial"):
        return 0.0 * dz
    if c["ddt_hydrostatic"] == "linear":
        return c["rho0"] * c["gravity"] * dz / d.c0**2
    return c["rho0"] * ((1.0 + c["rho0"] * c["gravity"] * dz / d.b) ** (1.0 / 7.0) - 1.0)


def _reference_rates(sim):
    """ax, ay, az, drho, visc_dt of every fluid particle from all pairs (NumPy, no cells), for the
    case's parity options (visc_cbar, continuity, diffusion, ddt_hydrostatic, dt_rule)."""
    c, d = sim.case, sim.d
    h, m, a_d = d.h, d.mass, sim.a_d
    eta2 = 0.01 * h * h
    f_pos, f_vel, f_rho = sim.fs[X:Z + 1, :sim.nf].T, sim.fs[VX:VZ + 1, :sim.nf].T, sim.fs[RHO, :sim.nf]
    b_pos, b_vel, b_rho = sim.bs[X:Z + 1, :sim.nb].T, sim.bs[VX:VZ + 1, :sim.nb].T, sim.bs[RHO, :sim.nb]
    # mDBC2 (solver/mdbc2.py): a switched-off particle has mass 0; the viscosity and the dt term see the
    # particle's tangential velocity, the continuity term its own (the wall's)
    mdbc2 = sim.mdbc2 & (sim.bi[MODE, :sim.nb] == 1)
    b_on = np.where(mdbc2, sim.bs[ON, :sim.nb], 1.0)
    b_visc_vel = np.where(mdbc2[:, None], sim.bs[TVX:TVZ + 1, :sim.nb].T, b_vel)
    f_p, f_c = _tait(f_rho, sim)
    b_p, b_c = _tait(b_rho, sim)
    out = np.zeros((5, sim.nf))
    ddt_sum = np.zeros(sim.nf)
    has_wall = np.zeros(sim.nf, bool)
    ddt = 0.0 if c["diffusion"] == "none" else 2.0 * c["delta"] * h * d.c0
    for pos, vel, visc_vel, on, rho, p, cs, alpha, fluid in (
            (f_pos, f_vel, f_vel, 1.0, f_rho, f_p, f_c, c["alpha"], True),
            (b_pos, b_vel, b_visc_vel, b_on, b_rho, b_p, b_c, c["alpha"] * c["visco_bound_factor"], False)):
        r = f_pos[:, None, :] - pos[None, :, :]
        v = f_vel[:, None, :] - vel[None, :, :]
        r2 = (r**2).sum(-1)
        near = (r2 < 4 * h * h) & (r2 > 1e-18) & (np.broadcast_to(on, len(pos))[None, :] > 0)
        q = np.sqrt(r2) / h
        F = np.where(near, -5.0 * a_d * np.clip(1 - q / 2, 0, None) ** 3 / h**2, 0.0)
        vr = (v * r).sum(-1)
        vr_visc = ((f_vel[:, None, :] - visc_vel[None, :, :]) * r).sum(-1)
        rho_i, rho_j = f_rho[:, None], rho[None, :]
        mu = h * vr_visc / (r2 + eta2)
        cbar = d.c0 if c["visc_cbar"] == "c0" else 0.5 * (f_c[:, None] + cs[None, :])
        visc = np.where(vr_visc < 0, -alpha * cbar * mu / (0.5 * (rho_i + rho_j)), 0.0)
        k = m * ((f_p[:, None] + p[None, :]) / (rho_i * rho_j) + visc) * F
        out[:3] -= np.einsum("ij,ijk->ki", k, r)
        ratio = rho_i / rho_j if c["continuity"] == "dsph" else 1.0
        out[3] += (m * vr * F * ratio).sum(1)
        if fluid:
            drho = rho_i - rho_j + _hydrostatic(r[..., 2], sim)
            ddt_sum += (ddt * drho * F * r2 / (r2 + eta2) * m / rho_j).sum(1)
        else:
            has_wall = near.any(1)
        s = vr_visc / (r2 + eta2)
        term = np.abs(s) if c["dt_rule"] == "local" else s
        out[4] = np.maximum(out[4], np.where(near, term, 0.0).max(1))
    if c["diffusion"] == "fourtakas_partial":
        ddt_sum[has_wall] = 0.0
    out[3] += ddt_sum
    out[2] -= c["gravity"]
    return out


LEGACY = ["visc_cbar=local", "continuity=monaghan", "ddt_hydrostatic=linear", "dt_rule=local"]


@pytest.mark.parametrize("options", [
    [],                                                  # the defaults: DualSPHysics v5.4's choices
    LEGACY,                                              # the solver's formulas before issue 12 item 5
    ["diffusion=fourtakas_partial", "dt_rule=local"],
    ["diffusion=molteni", "visc_cbar=local"],
    ["coef_sound=10"],                 # a soft fluid, where the exact and the linear hydrostatic part differ
    ["coef_sound=10", "ddt_hydrostatic=linear"],
    ["bc=mdbc", "mdbc_slip=noslip"],   # mDBC2: dry particles off, the viscosity sees the mirrored velocity
    ["bc=mdbc", "mdbc_slip=freeslip", "dt_rule=local"],
], ids=["dsph", "legacy", "fourtakas_partial", "molteni", "exact_soft", "linear_soft", "mdbc2_noslip",
        "mdbc2_freeslip"])
def test_fluid_rates_match_the_equations_summed_over_all_pairs(options):
    sim = _perturbed(["alpha=0.05", "visco_bound_factor=0.5"] + options)
    ref = _reference_rates(sim)
    got = sim.rates[:, :sim.nf]
    for row, name in ((AX, "ax"), (AY, "ay"), (AZ, "az"), (DRHO, "drho"), (VISC_DT, "visc_dt")):
        scale = np.abs(ref[row]).max()
        assert np.abs(got[row] - ref[row]).max() <= SINGLE_RTOL * scale, name


def test_fourtakas_partial_drops_the_diffusion_of_particles_near_a_wall_only():
    full, partial = _perturbed([]), _perturbed(["diffusion=fourtakas_partial"])
    changed = full.rates[DRHO, :full.nf] != partial.rates[DRHO, :partial.nf]
    assert 50 < np.count_nonzero(changed) < full.nf - 50    # the layers at the walls and floor, not the interior


def test_hydrostatic_series_is_the_exact_fourtakas_term_and_linear_its_first_order():
    from solver.derived import derive
    from solver.pairs import hydrostatic_difference
    from solver.parity import hydrostatic_coefficients
    for coef_sound in (20.0, 10.0):                  # |x| = rho0 g 2h / B up to 0.024
        case = load_case(CASE, [f"coef_sound={coef_sound}"])
        d = derive(case)
        dz = np.linspace(-2 * d.h, 2 * d.h, 41)
        rho0, g = case["rho0"], case["gravity"]
        exact = rho0 * ((1 + rho0 * g * dz / d.b) ** (1 / 7) - 1)
        got = hydrostatic_difference(dz, *hydrostatic_coefficients(case, d.b))
        assert np.abs(got - exact).max() <= 5e-6 * np.abs(exact).max()
        linear = hydrostatic_difference(dz, *hydrostatic_coefficients({**case, "ddt_hydrostatic": "linear"}, d.b))
        assert linear == pytest.approx(rho0 * g * dz / d.c0**2, rel=1e-12)
        assert np.abs(linear - exact).max() > 1e-3 * np.abs(exact).max()   # the two differ: the test can fail


@pytest.mark.parametrize("continuity", ["dsph", "monaghan"])
def test_dbc_boundary_density_rate_matches_the_continuity_sum(continuity):
    sim = _perturbed([f"continuity={continuity}"])
    h, m = sim.d.h, sim.d.mass
    b_pos, b_vel = sim.bs[X:Z + 1, :sim.nb].T, sim.bs[VX:VZ + 1, :sim.nb].T
    f_pos, f_vel = sim.fs[X:Z + 1, :sim.nf].T, sim.fs[VX:VZ + 1, :sim.nf].T
    r = b_pos[:, None, :] - f_pos[None, :, :]
    r2 = (r**2).sum(-1)
    q = np.sqrt(r2) / h
    F = np.where(r2 < 4 * h * h, -5.0 * sim.a_d * np.clip(1 - q / 2, 0, None) ** 3 / h**2, 0.0)
    ratio = sim.bs[RHO, :sim.nb, None] / sim.fs[RHO, None, :sim.nf] if continuity == "dsph" else 1.0
    ref = (m * ((b_vel[:, None, :] - f_vel[None, :, :]) * r).sum(-1) * F * ratio).sum(1)
    assert np.count_nonzero(ref) > 100          # the walls and floor under the water
    assert np.abs(sim.brates[:sim.nb] - ref).max() <= SINGLE_RTOL * np.abs(ref).max()


def test_dbc_boundary_density_rate_is_the_same_for_any_thread_count():
    """Each boundary particle collects its rate from fluid particles that different threads visit
    (interaction.collect_boundary_rates): the fixed-point sums keep the result bitwise the same."""
    one, two = _perturbed([], threads=1), _perturbed([], threads=2)
    assert two.threads == 2
    assert np.count_nonzero(one.brates) > 100
    assert np.array_equal(one.brates, two.brates)
    assert np.array_equal(one.rates, two.rates)


def test_boundary_rates_beyond_the_fixed_point_range_stop_the_run():
    from solver.guards import PhysicsError, check_boundary_rates
    from solver.interaction import collect_boundary_rates
    sums = np.zeros((2, 3), np.int64)           # two threads' sums for three boundary particles
    sums[0] = [5, -7, 2**62]
    sums[1] = [1, 1, 2**62]                     # the third adds past the range (wraps around in int64)
    drho = np.full(3, np.nan)
    beyond = collect_boundary_rates(sums, 3, np.array([0, 0, 0]), 0.5, drho)
    assert drho[:2].tolist() == [3.0, -3.0] and beyond == 1
    assert not sums.any()                      # zeroed for the next evaluation
    sim = _perturbed([])
    check_boundary_rates(sim, 0)
    with pytest.raises(PhysicsError, match="fixed-point range"):
        check_boundary_rates(sim, beyond)


def test_mdbc_density_matches_the_corrected_ghost_interpolation():
    sim = _perturbed(["bc=mdbc"])
    h, m, a_d, rho0 = sim.d.h, sim.d.mass, sim.a_d, sim.case["rho0"]
    f_pos, f_rho = sim.fs[X:Z + 1, :sim.nf].T, sim.fs[RHO, :sim.nf]
    checked = 0
    for i in np.flatnonzero(sim.bi[MODE, :sim.nb] == 1)[::7]:
        ghost = sim.bs[X:Z + 1, i] + sim.bs[GX:GZ + 1, i]
        r = f_pos - ghost                       # x_f - x_g
        r2 = (r**2).sum(1)
        near = r2 < 4 * h * h
        if not near.any():
            assert sim.bs[RHO, i] == rho0
            continue
        q = np.sqrt(r2[near]) / h
        vol = m / f_rho[near]
        w = a_d * (1 - q / 2) ** 4 * (2 * q + 1) * vol
        g = 5.0 * a_d * (1 - q / 2) ** 3 / h * vol            # -F h V
        x = r[near] / h
        a = np.zeros((4, 4))
        a[0] = [w.sum(), *(w[:, None] * x).sum(0)]
        for k in range(3):
            a[k + 1] = [(g * r[near, k]).sum(), *((g * r[near, k])[:, None] * x).sum(0)]
        b = np.array([(w * f_rho[near]).sum(), *[(g * r[near, k] * f_rho[near]).sum() for k in range(3)]])
        if abs(np.linalg.det(a)) >= 1e-3:
            sol = np.linalg.solve(a, b)
            expected = sol[0] - sim.bs[GX:GZ + 1, i] @ sol[1:] / h
        else:
            expected = b[0] / a[0, 0]
        # single-precision sums of the excess rho - rho0: held to 1e-5 of the largest excess
        assert sim.bs[RHO, i] == pytest.approx(max(expected, rho0), abs=SINGLE_RTOL * (f_rho.max() - rho0))
        checked += 1
    assert checked > 50


def test_bench_json_keeps_its_keys_and_accounts_for_the_time():
    out = subprocess.run([sys.executable, "-m", "solver", "bench", "--case", "hydrostatic", "--steps", "10",
                          "--threads", "1", "--json"], cwd=ROOT, capture_output=True, text=True, check=True)
    (result,) = json.loads(out.stdout)
    for key in ("case", "overrides", "particles", "fluid", "boundary", "steps", "wall_s", "steps_per_s",
                "particle_steps_per_s", "pairs_per_s"):
        assert key in result
    assert result["steps"] == 10 and result["particles"] == result["fluid"] + result["boundary"]
    assert result["fluid_steps_per_s"] == pytest.approx(result["steps_per_s"] * result["fluid"])
    shares = sum(result["phase_share"].values())
    assert 0.5 < shares <= 1.0 + 1e-9       # the phases cover most of a step, and never more than the wall time
