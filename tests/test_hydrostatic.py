"""Still water settles to hydrostatics (docs/physics.md section 8, DBC; config/cases/hydrostatic.yaml)."""
import numpy as np
import pytest

from solver.case import load_case
from solver.simulation import Simulation

CASE = "config/cases/hydrostatic.yaml"
trapezoid = getattr(np, "trapezoid", None) or np.trapz   # numpy >= 2 renamed trapz


@pytest.fixture(scope="module")
def settled():
    case = load_case(CASE)
    # two more probes: one with its whole kernel support (radius 2h = 0.035 m) inside the water,
    # one above the water by more than 2h
    case["probes"] += [{"name": "middle", "x": 0.05, "y": 0.05, "z": 0.05},
                       {"name": "above", "x": 0.05, "y": 0.05, "z": 0.145}]
    sim = Simulation(case)
    speeds = []
    ds = sim.run(hook=lambda s: speeds.append(float(np.sqrt((s.fs[3:6, : s.nf] ** 2).sum(0)).max())))
    return case, sim, ds, np.array(speeds)


def test_bottom_pressure_is_hydrostatic(settled):
    case, sim, ds, _ = settled
    depth = case["fluid"][0]["max"][2]
    z = float(ds.probe_z.sel(probe="bottom"))
    expected = case["rho0"] * case["gravity"] * (depth - z)
    late = ds.pressure.sel(probe="bottom").where(ds.time >= 0.5 * case["t_end"], drop=True)
    assert np.all(np.abs(late - expected) < 0.05 * expected), (late.values, expected)


def test_gauge_reads_depth_within_one_dp(settled):
    case, _, ds, _ = settled
    depth = case["fluid"][0]["max"][2]
    level = ds.water_level.sel(gauge="G1").where(ds.time >= 0.5 * case["t_end"], drop=True)
    assert np.all(np.abs(level - depth) < case["dp"]), level.values


def test_water_stays_still_and_nothing_is_lost(settled):
    case, sim, ds, speeds = settled
    # after settling, no particle moves faster than 1 % of the long-wave speed sqrt(g H)
    bound = 0.01 * np.sqrt(case["gravity"] * case["fluid"][0]["max"][2])
    assert speeds[len(speeds) // 2:].max() < bound, speeds.max()
    assert sim.excluded == 0
    assert int(ds.excluded[-1]) == 0


def test_probe_kernel_sum_is_one_inside_the_water_and_zero_above(settled):
    """The Shepard sum sum V_b W is a partition of unity where the support lies in the fluid."""
    _, _, ds, _ = settled
    late = ds.where(ds.time >= 0.5 * ds.attrs["t_end"], drop=True)
    inside = late.probe_kernel_sum.sel(probe="middle")
    assert np.all(np.abs(inside - 1.0) < 0.02), inside.values
    assert np.all(late.probe_kernel_sum.sel(probe="above") == 0.0)
    assert np.all(late.pressure.sel(probe="above") == 0.0)
    # the bottom probe's support reaches below the floor (z < 0), where there is no fluid: its sum
    # is the share of the kernel above the floor
    bottom = late.probe_kernel_sum.sel(probe="bottom")
    expected = 1.0 - kernel_share_beyond_plane(float(ds.probe_z.sel(probe="bottom")), ds.attrs["h"])
    assert np.all(np.abs(bottom - expected) < 0.015), (bottom.values, expected)


def kernel_share_beyond_plane(d: float, h: float) -> float:
    """Integral of the 3D Wendland C2 kernel (Wendland 1995) over the half-space beyond a plane at
    distance d from its centre, by quadrature of its 1D marginal 2 pi int_|z|^2h W(r) r dr."""
    a_d = 21.0 / (16.0 * np.pi * h ** 3)

    def w(r):
        return a_d * np.clip(1.0 - r / (2.0 * h), 0.0, None) ** 4 * (2.0 * r / h + 1.0)

    z = np.linspace(d, 2.0 * h, 801)
    marginal = [2.0 * np.pi * trapezoid(w(r) * r, r) for r in (np.linspace(zz, 2.0 * h, 801) for zz in z)]
    return float(trapezoid(marginal, z))


def test_probe_reads_zero_below_its_shepard_limit(settled):
    """probe_min_shepard (MeasureTool's -kclimit): a probe whose Shepard sum lies below it reads 0 Pa.
    The settled run has the default limit, 0.1; a short run raises it above the bottom probe's sum."""
    _, _, default, _ = settled
    ks = default.probe_kernel_sum.sel(probe="bottom")
    assert np.all((ks > 0.1) & (ks < 0.99)), ks.values
    assert np.all(default.pressure.sel(probe="bottom") > 0.0)
    strict = Simulation(load_case(CASE, ["probe_min_shepard=0.99", "t_end=0.04"])).run()
    assert np.all(strict.pressure.sel(probe="bottom") == 0.0)
