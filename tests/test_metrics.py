"""Agreement metrics on synthetic series; expected values are worked out by hand here."""
import math

import numpy as np
import pytest
import xarray as xr

from analysis import metrics as m


def test_identical_series_agree_perfectly():
    o = np.array([0.0, 0.3, 0.1, 0.7, 0.2])
    assert m.willmott_index(o, o) == pytest.approx(1.0)
    assert m.pearson_r(o, o) == pytest.approx(1.0)
    assert m.rmse(o, o) == 0.0
    assert m.r_star_printed(o, o) == 0.0  # |s - o| = 0 in the printed numerator
    np.testing.assert_array_equal(m.local_error(o, o), np.zeros(5))


def test_constant_offset():
    o = np.array([0.0, 1.0, 2.0, 3.0])
    s = o + 0.5
    # mean(o) = 1.5; |s - mo| = 1, 0, 1, 2 (sum 4); |o - mo| = 1.5, .5, .5, 1.5 (sum 4)
    # sum|s - o| = 2  ->  W* = 1 - 2 / 8
    assert m.willmott_index(s, o) == pytest.approx(0.75)
    assert m.pearson_r(s, o) == pytest.approx(1.0)
    assert m.rmse(s, o) == pytest.approx(0.5)
    np.testing.assert_allclose(m.local_error(s, o), 0.5)


def test_scale_error():
    o = np.array([0.0, 1.0, 2.0, 3.0])
    s = 2.0 * o
    # |s - o| = 0,1,2,3 (6); |s - 1.5| = 1.5,.5,2.5,4.5 (9); |o - 1.5| sum 4 -> W* = 1 - 6/13
    assert m.willmott_index(s, o) == pytest.approx(7.0 / 13.0)
    assert m.pearson_r(s, o) == pytest.approx(1.0)
    assert m.rmse(s, o) == pytest.approx(math.sqrt((0 + 1 + 4 + 9) / 4))


def test_willmott_1981_squared_index_by_hand():
    o = np.array([0.0, 1.0, 2.0, 3.0])
    # s = 2 o, mean(o) = 1.5: (s - o)^2 = 0, 1, 4, 9 (sum 14);
    # |s - 1.5| + |o - 1.5| = 3, 1, 3, 6 -> squares 9, 1, 9, 36 (sum 55)  ->  d = 1 - 14/55
    assert m.willmott_d_1981(2.0 * o, o) == pytest.approx(41.0 / 55.0)
    # s = o + 0.5: (s - o)^2 sums to 1; sums 2.5, 0.5, 1.5, 3.5 -> squares sum 21  ->  d = 20/21
    assert m.willmott_d_1981(o + 0.5, o) == pytest.approx(20.0 / 21.0)
    assert m.willmott_d_1981(o, o) == pytest.approx(1.0)
    assert math.isnan(m.willmott_d_1981([2.0, 2.0], [2.0, 2.0]))  # 0/0, as for W*
    assert math.isnan(m.willmott_d_1981([], []))


def test_r_star_printed_differs_from_pearson_by_hand():
    s = np.array([1.0, 3.0, 4.0])
    o = np.array([0.0, 1.0, 5.0])
    # mean o = 2, o - mo = -2, -1, 3; |s - o| = 1, 2, 1 -> (1/N) sum = (-2 - 2 + 3)/3 = -1/3
    # mean s = 8/3, s - ms = -5/3, 1/3, 4/3 -> (1/N) sum ds*do = (10/3 - 1/3 + 4)/3 = 7/3
    # s_s = sqrt(14)/3, s_o = sqrt(14/3) (population) -> s_s s_o = 14 / (3 sqrt 3)
    ss_so = 14.0 / (3.0 * math.sqrt(3.0))
    assert m.r_star_printed(s, o) == pytest.approx((-1.0 / 3.0) / ss_so)
    assert m.r_star_printed(s, o) == pytest.approx(-math.sqrt(3.0) / 14.0)
    assert m.pearson_r(s, o) == pytest.approx(math.sqrt(3.0) / 2.0)


def test_time_shift():
    dt, tau = 0.001, 0.1
    t = np.arange(0.0, 4.0, dt)  # four full periods, uniform sampling
    o = np.sin(2 * np.pi * t)
    s = np.sin(2 * np.pi * (t - tau))
    assert m.pearson_r(s, o) == pytest.approx(math.cos(2 * np.pi * tau), abs=1e-9)
    assert m.peak_time_error(t, s, o) == pytest.approx(tau, abs=dt)
    assert m.peak_value(s) == pytest.approx(1.0, abs=1e-5)
    step_o = np.where(t >= 1.0, 0.2, 0.0)
    step_s = np.where(t >= 1.0 + tau, 0.2, 0.0)
    assert m.arrival_time(t, step_s) - m.arrival_time(t, step_o) == pytest.approx(tau, abs=dt)
    assert 0.0 < m.willmott_index(s, o) < 1.0


def test_arrival_time_edge_cases():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    assert math.isnan(m.arrival_time(t, [0.0, 0.005, 0.009, 0.0]))
    assert m.arrival_time(t, [0.5, 0.5, 0.4, 0.3]) == 0.0  # wet at start
    assert m.arrival_time(t, [0.0, 0.02, 0.05, 0.1], threshold=0.03) == 0.2
    assert m.arrival_time(t, [np.nan, 0.0, 0.02, 0.0]) == 0.2
    assert m.arrival_time(t, [0.0, 0.01, 0.02, 0.0]) == 0.2  # reaching it is not exceeding it


def test_nan_and_degenerate_inputs():
    assert m.willmott_index([1.0, np.nan, 3.0], [1.0, 2.0, 3.0]) == pytest.approx(1.0)
    for f in (m.willmott_index, m.pearson_r, m.r_star_printed, m.rmse):
        assert math.isnan(f([], []))
        assert math.isnan(f([np.nan, np.nan], [1.0, 2.0]))
    assert math.isnan(m.pearson_r([1.0, 1.0, 1.0], [0.0, 1.0, 2.0]))  # constant sim
    assert math.isnan(m.r_star_printed([0.0, 1.0, 2.0], [2.0, 2.0, 2.0]))  # constant obs
    assert math.isnan(m.willmott_index([2.0, 2.0], [2.0, 2.0]))  # 0/0
    assert math.isnan(m.peak_value([np.nan]))
    with pytest.raises(ValueError, match="common time base"):
        m.willmott_index([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        m.local_error([1.0], [1.0, 2.0])


def test_to_common_time_base_interpolates_inside_window():
    t_sim = np.array([0.0, 1.0, 2.0, 3.0])
    sim = np.array([0.0, 10.0, 20.0, 30.0])
    t_obs = np.array([0.5, 1.5, 2.5, 3.5, 4.5])
    obs = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    t, si, oi = m.to_common_time_base(t_sim, sim, t_obs, obs, window=(1.0, 4.0))
    np.testing.assert_allclose(t, [1.5, 2.5, 3.5])
    np.testing.assert_allclose(si[:2], [15.0, 25.0])
    assert math.isnan(si[2])  # beyond the simulated range: no extrapolation
    np.testing.assert_allclose(oi, [2.0, 3.0, 4.0])
    t, si, oi = m.to_common_time_base(t_sim, sim, t_obs, obs)  # default: overlap [0.5, 3]
    np.testing.assert_allclose(t, [0.5, 1.5, 2.5])
    np.testing.assert_allclose(si, [5.0, 15.0, 25.0])
    _, si, _ = m.to_common_time_base(t_sim, [0.0, np.nan, 20.0, 30.0], t_obs, obs, (0, 3))
    assert math.isnan(si[0]) and math.isnan(si[1]) and si[2] == pytest.approx(25.0)
    t, si, oi = m.to_common_time_base(t_sim, sim, t_obs, obs, window=(5.0, 6.0))
    assert t.size == 0 and math.isnan(m.willmott_index(si, oi))


def test_to_common_time_base_rejects_bad_input():
    with pytest.raises(ValueError, match="increasing"):
        m.to_common_time_base([0.0, 2.0, 1.0], [0, 1, 2], [0.5], [1.0])
    with pytest.raises(ValueError, match="window"):
        m.to_common_time_base([0.0, 1.0], [0, 1], [0.5], [1.0], window=(1.0, 1.0))
    with pytest.raises(ValueError):
        m.to_common_time_base([0.0, 1.0], [0, 1, 2], [0.5], [1.0])


def test_compare_gives_one_row_per_station():
    t = np.linspace(0.0, 2.0, 201)
    base = np.where(t > 0.5, 0.1 + 0.05 * np.sin(3 * t), 0.0)
    obs = xr.DataArray(np.stack([base, base], 1), dims=("time", "gauge"),
                       coords={"time": t, "gauge": ["G1", "G2"]}, attrs={"units": "m"})
    sim = xr.DataArray(np.stack([base, base + 0.02, base], 1), dims=("time", "gauge"),
                       coords={"time": t, "gauge": ["G1", "G2", "G9"]}, attrs={"units": "m"})
    df = m.compare(sim, obs, window=(0.0, 2.0)).set_index("station")
    assert list(df.index) == ["G1", "G2", "G9"]
    assert df.at["G1", "w_star"] == pytest.approx(1.0)
    assert df.at["G2", "rmse"] == pytest.approx(0.02)
    expected = 1 - np.sum(np.full(t.size, 0.02)) / np.sum(
        np.abs(base + 0.02 - base.mean()) + np.abs(base - base.mean()))
    assert df.at["G2", "w_star"] == pytest.approx(expected)
    d_expected = 1 - np.sum(np.full(t.size, 0.02**2)) / np.sum(
        (np.abs(base + 0.02 - base.mean()) + np.abs(base - base.mean())) ** 2)
    assert df.at["G2", "willmott_d_1981"] == pytest.approx(d_expected)
    assert df.at["G2", "willmott_d_1981"] != pytest.approx(df.at["G2", "w_star"])
    assert df.at["G1", "arrival_obs"] == pytest.approx(t[np.argmax(base > 0.01)])
    assert df.at["G2", "arrival_error"] < 0  # the offset series crosses 0.01 m at once
    assert math.isnan(df.at["G9", "w_star"])  # no such gauge in the observation


def test_centred_mean_keeps_a_line_and_removes_one_period_of_a_sine():
    """A box mean keeps a straight line exactly and takes out a sine whose period its samples
    span exactly (21 samples 1 ms apart, one period of 0.021 s: their sines sum to 0); where the
    box would reach past either end of the series, or over a NaN, the mean is NaN."""
    t = np.arange(0.0, 1.0 + 1e-9, 0.001)
    line = 3.0 + 2.0 * t
    ringing = 500.0 * np.sin(2 * np.pi * t / 0.021)
    out = m.centred_mean(t, line + ringing, 0.020)            # |t_k - t_i| <= 0.010 s: 21 samples
    inner = np.isfinite(out)
    assert not inner[:10].any() and not inner[-10:].any() and inner[10:-10].all()
    np.testing.assert_allclose(out[inner], line[inner], rtol=0, atol=1e-9)
    assert np.max(np.abs(m.centred_mean(t, line + ringing, 0.010)[inner] - line[inner])) > 100.0
    with_nan = line.copy()
    with_nan[500] = np.nan
    smoothed = m.centred_mean(t, with_nan, 0.004)
    assert np.isnan(smoothed[498:503]).all() and np.isfinite(smoothed[[497, 503]]).all()
    np.testing.assert_array_equal(m.centred_mean(t, line, None), line)
    with pytest.raises(ValueError, match="width"):
        m.centred_mean(t, line, -0.01)


def test_compare_with_a_mean_width_sees_through_acoustic_ringing():
    """A run that is the measurement plus a 45 Hz ringing (like the artificial sound waves of a
    weakly compressible fluid) scores low as sampled and close to 1 after a 0.02 s mean on both
    series: the run's box (11 samples 2 ms apart) spans one 0.022 s period."""
    t_obs = np.arange(0.0, 2.0, 0.001)
    t_sim = np.arange(0.0, 2.0 + 1e-9, 0.002)

    def slow(t):
        s = np.clip(t - 0.4, 0.0, None)
        return 3000.0 * (1.0 - np.exp(-s / 0.05)) * np.exp(-s)

    def ring(t):
        return np.where(t > 0.4, 4000.0 * np.sin(2 * np.pi * (t - 0.4) / 0.022), 0.0)

    obs = xr.DataArray(slow(t_obs)[:, None], dims=("time", "probe"),
                       coords={"time": t_obs, "probe": ["P1"]}, attrs={"units": "Pa"})
    sim = xr.DataArray((slow(t_sim) + ring(t_sim))[:, None], dims=("time", "probe"),
                       coords={"time": t_sim, "probe": ["P1"]}, attrs={"units": "Pa"})
    raw = m.compare(sim, obs).set_index("station").loc["P1"]
    mean = m.compare(sim, obs, mean_width=0.02).set_index("station").loc["P1"]
    assert raw["w_star"] < 0.6 and raw["pearson_r"] < 0.6
    assert mean["w_star"] > 0.95 and mean["pearson_r"] > 0.98
    assert mean["peak_sim"] / mean["peak_obs"] == pytest.approx(1.0, abs=0.05)
    assert raw["peak_sim"] / raw["peak_obs"] > 2.0
    assert raw["n"] - mean["n"] >= 19    # within 0.01 s of either end the box reaches past the data
