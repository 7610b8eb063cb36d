"""Agreement metrics between a simulated and a measured time series (docs/metrics.md).

Sources: Capasso et al. (2021), Water 13, 2133, eqs. 16-18 (local error e_t, index of agreement
W* and "linear correlation" R*, as described in docs/metrics.md). W* as printed in the paper is the
absolute-value index of agreement of Willmott, C.J., Ackleson, S.G., Davis, R.E., Feddema, J.J.,
Klink, K.M., Legates, D.R., O'Donnell, J. & Rowe, C.M. (1985), "Statistics for the evaluation
and comparison of models", J. Geophys. Res. 90(C5), 8995-9005. The squared index d of Willmott,
C.J. (1981), "On the validation of models", Physical Geography 2(2), 184-194, is given beside it
(:func:`willmott_d_1981`) for comparison with papers that report that one.

Conventions shared by every function here:

* inputs are 1-D array-likes of equal length (``ValueError`` otherwise), on a common time base
  (see :func:`to_common_time_base`); SI units;
* samples where either series is NaN are dropped pairwise before computing a scalar metric;
* no valid sample left (zero length or all NaN) -> the metric is NaN;
* an undefined ratio (0/0, e.g. a constant series in a correlation) -> NaN, never an exception.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

STATION_DIMS = ("gauge", "probe")


def _pair(sim, obs) -> tuple[np.ndarray, np.ndarray]:
    """Equal-length float arrays with pairwise-NaN samples removed."""
    s = np.asarray(sim, dtype=float).ravel()
    o = np.asarray(obs, dtype=float).ravel()
    if s.shape != o.shape:
        raise ValueError(f"sim and obs differ in length ({s.size} vs {o.size}); "
                         "put them on a common time base first (to_common_time_base)")
    ok = np.isfinite(s) & np.isfinite(o)
    return s[ok], o[ok]


def _ratio(num: float, den: float) -> float:
    return float(num / den) if den > 0 else float("nan")


def local_error(sim, obs) -> np.ndarray:
    """Local error e_t = z_sph(t) - z_exp(t), element-wise (Capasso et al. 2021, eqs. 16-18).

    NaNs propagate (no samples are dropped, so the result stays aligned with the time base).
    """
    s = np.asarray(sim, dtype=float)
    o = np.asarray(obs, dtype=float)
    if s.shape != o.shape:
        raise ValueError(f"sim and obs differ in shape ({s.shape} vs {o.shape})")
    return s - o


def willmott_index(sim, obs) -> float:
    """Index of agreement W* (Capasso et al. 2021, eq. 17), in [0, 1], dimensionless.

    W* = 1 - sum|s - o| / sum(|s - mean(o)| + |o - mean(o)|): the paper's eq. 17 as printed,
    which is the absolute-value index of Willmott et al. (1985). NaN if no valid sample or if
    the denominator vanishes (only when sim and obs are the same constant: 0/0).
    """
    return _agreement_index(sim, obs, power=1)


def willmott_d_1981(sim, obs) -> float:
    """Willmott's (1981) squared index of agreement d, in [0, 1], dimensionless.

    d = 1 - sum (s - o)^2 / sum (|s - mean(o)| + |o - mean(o)|)^2. Not the paper's W*
    (:func:`willmott_index`); given so that results can be compared with papers reporting d.
    NaN in the same cases as W*.
    """
    return _agreement_index(sim, obs, power=2)


def _agreement_index(sim, obs, power: int) -> float:
    """1 - sum|s - o|^p / sum(|s - mean o| + |o - mean o|)^p; p = 1 (1985) or 2 (1981)."""
    s, o = _pair(sim, obs)
    if s.size == 0:
        return float("nan")
    mo = o.mean()
    den = np.sum((np.abs(s - mo) + np.abs(o - mo)) ** power)
    if not den > 0:
        return float("nan")
    return float(1.0 - np.sum(np.abs(s - o) ** power) / den)


def pearson_r(sim, obs) -> float:
    """Pearson linear correlation r = mean((s - mean s)(o - mean o)) / (s_s s_o).

    Population (1/N) standard deviations, matching the 1/N means (the correlation the paper's
    R*, eqs. 16-18, is meant to be; see :func:`r_star_printed` for the formula as printed).
    NaN for fewer than two valid samples or a constant series.
    """
    s, o = _pair(sim, obs)
    if s.size < 2:
        return float("nan")
    ds, do = s - s.mean(), o - o.mean()
    return _ratio(np.mean(ds * do), np.sqrt(np.mean(ds**2) * np.mean(do**2)))


def r_star_printed(sim, obs) -> float:
    """R* exactly as printed in Capasso et al. (2021), eqs. 16-18 (not a correlation coefficient).

    R*_printed = (1/N) sum(|s - o| (o - mean o)) / (s_s s_o), with population standard
    deviations s_s, s_o. Reported only for comparison with the paper's tables. NaN for fewer
    than two valid samples or a constant series.
    """
    s, o = _pair(sim, obs)
    if s.size < 2:
        return float("nan")
    return _ratio(np.mean(np.abs(s - o) * (o - o.mean())), s.std() * o.std())


def rmse(sim, obs) -> float:
    """Root-mean-square error sqrt(mean((s - o)^2)), in the units of the series; NaN if empty."""
    s, o = _pair(sim, obs)
    return float(np.sqrt(np.mean((s - o) ** 2))) if s.size else float("nan")


def peak_value(series) -> float:
    """Maximum of a series ignoring NaNs; NaN if it has no finite sample."""
    x = np.asarray(series, dtype=float)
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else float("nan")


def peak_time(t, series) -> float:
    """Time of the (first) maximum of ``series``; NaN if it has no finite sample."""
    t, x = np.asarray(t, dtype=float), np.asarray(series, dtype=float)
    if t.shape != x.shape:
        raise ValueError(f"t and series differ in shape ({t.shape} vs {x.shape})")
    ok = np.isfinite(x)
    return float(t[ok][np.argmax(x[ok])]) if ok.any() else float("nan")


def peak_time_error(t, sim, obs) -> float:
    """Peak-time error t_peak(sim) - t_peak(obs) [s] on a common time base ``t``."""
    return peak_time(t, sim) - peak_time(t, obs)


def arrival_time(t, series, threshold: float = 0.01) -> float:
    """First sample time at which ``series`` exceeds ``threshold`` (default 0.01 m of water).

    A series already above the threshold at its first sample returns ``t[0]`` (e.g. a gauge in
    the reservoir). NaN if the threshold is never exceeded (NaN samples never count).
    """
    t, x = np.asarray(t, dtype=float), np.asarray(series, dtype=float)
    if t.shape != x.shape:
        raise ValueError(f"t and series differ in shape ({t.shape} vs {x.shape})")
    above = np.flatnonzero(x > threshold)
    return float(t[above[0]]) if above.size else float("nan")


def _interp_nan_aware(t_new: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Linear interpolation; NaN outside [t[0], t[-1]] or when a bracketing sample is NaN."""
    out = np.full(t_new.shape, np.nan)
    inside = (t_new >= t[0]) & (t_new <= t[-1])
    if t.size == 1:
        out[inside] = y[0]
        return out
    tn = t_new[inside]
    right = np.clip(np.searchsorted(t, tn, side="right"), 1, t.size - 1)
    left = right - 1
    w = (tn - t[left]) / (t[right] - t[left])
    val = y[left] * (1.0 - w) + y[right] * w
    exact = w == 0.0
    val[exact] = y[left][exact]
    exact_r = w == 1.0
    val[exact_r] = y[right][exact_r]
    out[inside] = val
    return out


def centred_mean(t, y, width: float) -> np.ndarray:
    """Centred moving mean of ``y(t)`` over a window of ``width`` seconds (a box filter).

    Each sample becomes the mean of the finite samples with ``|t_k - t_i| <= width / 2``. A
    sample whose window reaches past either end of the series is NaN (no extrapolation), and so
    is one whose window holds a NaN. ``width`` of None or 0 returns ``y`` as floats. Used to
    compare pressures without the acoustic ringing of a weakly compressible fluid
    (docs/metrics.md, section 1): the same filter goes on both series.
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.shape != y.shape or t.ndim != 1:
        raise ValueError("t and y must be 1-D of equal length")
    if not width:
        return y.copy()
    if not width > 0:
        raise ValueError(f"width must be positive, got {width!r}")
    half = 0.5 * float(width)
    lo = np.searchsorted(t, t - half * (1 + 1e-9), side="left")
    hi = np.searchsorted(t, t + half * (1 + 1e-9), side="right")
    finite = np.isfinite(y)
    sums = np.concatenate([[0.0], np.cumsum(np.where(finite, y, 0.0))])
    counts = np.concatenate([[0], np.cumsum(finite)])
    n = hi - lo
    out = (sums[hi] - sums[lo]) / np.maximum(n, 1)
    whole = (t - half >= t[0] - 1e-12) & (t + half <= t[-1] + 1e-12) & (counts[hi] - counts[lo] == n)
    out[~whole] = np.nan
    return out


def mean_text(width) -> str:
    """The caption clause that says the pressures went through :func:`centred_mean` ("" when not)."""
    return f"pressures compared after a centred {width:g} s moving mean on both series" if width else ""


def to_common_time_base(t_sim, sim, t_obs, obs, window=None):
    """Interpolate the simulation onto the measurement times inside ``window`` (paper section 5).

    ``window=(t0, t1)`` [s] keeps the measurement samples with t0 <= t_obs <= t1; ``None`` uses
    the overlap of both time ranges. Simulation samples are linearly interpolated (no
    extrapolation: measurement times outside the simulated range, or next to a NaN simulation
    sample, give NaN, which the metrics drop). Returns ``(t, sim_i, obs_i)``; they may be empty
    if the window holds no measurement sample. Raises ``ValueError`` for unequal lengths, a
    time axis that is not strictly increasing, or a window with t1 <= t0.
    """
    ts, s = np.asarray(t_sim, dtype=float), np.asarray(sim, dtype=float)
    to, o = np.asarray(t_obs, dtype=float), np.asarray(obs, dtype=float)
    if ts.shape != s.shape or to.shape != o.shape or ts.ndim != 1 or to.ndim != 1:
        raise ValueError("t_sim/sim and t_obs/obs must be 1-D pairs of equal length")
    for name, tt in (("t_sim", ts), ("t_obs", to)):
        if tt.size > 1 and not np.all(np.diff(tt) > 0):
            raise ValueError(f"{name} must be strictly increasing")
    if ts.size == 0 or to.size == 0:
        return np.empty(0), np.empty(0), np.empty(0)
    if window is None:
        window = (max(ts[0], to[0]), min(ts[-1], to[-1]))
    t0, t1 = float(window[0]), float(window[1])
    if not t1 > t0:
        raise ValueError(f"empty time window ({t0}, {t1}): t1 must exceed t0")
    keep = (to >= t0) & (to <= t1)
    t = to[keep]
    return t, _interp_nan_aware(t, ts, s), o[keep]


def _time_dim(da) -> str:
    dims = [d for d in da.dims if d.startswith("time")]
    if len(dims) != 1:
        raise ValueError(f"expected exactly one time dimension in {da.name!r}, got {da.dims}")
    return dims[0]


def _station_dim(da) -> str:
    dims = [d for d in da.dims if d in STATION_DIMS]
    if len(dims) != 1 or da.ndim != 2:
        raise ValueError(f"{da.name!r} must be 2-D (time, gauge|probe) for one run, got {da.dims}")
    return dims[0]


def compare(sim_da, obs_da, window=None, arrival_threshold="auto", mean_width=None) -> pd.DataFrame:
    """All metrics per station for one run: a tidy DataFrame with one row per gauge/probe.

    ``sim_da`` and ``obs_da`` are DataArrays (time, gauge) or (time, probe); the stations of
    ``sim_da`` are compared with the same-named stations of ``obs_da`` (stations missing from
    the observation get NaN metrics). ``window`` as in :func:`to_common_time_base`.
    ``arrival_threshold``: ``"auto"`` = 0.01 m for series in m and no arrival times otherwise,
    a number, or ``None``. Columns: station, n, t0, t1, w_star, willmott_d_1981, pearson_r,
    r_star_printed, rmse, peak_sim, peak_obs, peak_time_error, arrival_sim, arrival_obs, arrival_error.
    ``mean_width`` [s]: both series are first replaced by their :func:`centred_mean` over that
    width, each on its own time base (None or 0: compared as sampled).
    """
    sdim = _station_dim(sim_da)
    odim = _station_dim(obs_da)
    ts_dim, to_dim = _time_dim(sim_da), _time_dim(obs_da)
    if arrival_threshold == "auto":
        arrival_threshold = 0.01 if sim_da.attrs.get("units", "m") == "m" and sdim == "gauge" else None
    obs_names = [str(v) for v in obs_da[odim].values]
    rows = []
    for name in [str(v) for v in sim_da[sdim].values]:
        row = dict.fromkeys(["n", "t0", "t1", "w_star", "willmott_d_1981", "pearson_r",
                             "r_star_printed", "rmse",
                             "peak_sim", "peak_obs", "peak_time_error", "arrival_sim",
                             "arrival_obs", "arrival_error"], np.nan)
        row["station"] = name
        if name in obs_names:
            s = sim_da.isel({sdim: [str(v) for v in sim_da[sdim].values].index(name)})
            o = obs_da.isel({odim: obs_names.index(name)})
            s_t, o_t = s[ts_dim].values, o[to_dim].values
            t, si, oi = to_common_time_base(s_t, centred_mean(s_t, s.values, mean_width), o_t,
                                            centred_mean(o_t, o.values, mean_width), window)
            ok = np.isfinite(si) & np.isfinite(oi)
            row.update(n=int(ok.sum()), t0=float(t[0]) if t.size else np.nan,
                       t1=float(t[-1]) if t.size else np.nan,
                       w_star=willmott_index(si, oi), willmott_d_1981=willmott_d_1981(si, oi),
                       pearson_r=pearson_r(si, oi),
                       r_star_printed=r_star_printed(si, oi), rmse=rmse(si, oi),
                       peak_sim=peak_value(si[ok]), peak_obs=peak_value(oi[ok]),
                       peak_time_error=peak_time_error(t[ok], si[ok], oi[ok]))
            if arrival_threshold is not None:
                a_s = arrival_time(t[ok], si[ok], arrival_threshold)
                a_o = arrival_time(t[ok], oi[ok], arrival_threshold)
                row.update(arrival_sim=a_s, arrival_obs=a_o, arrival_error=a_s - a_o)
        rows.append(row)
    cols = ["station"] + [c for c in rows[0] if c != "station"] if rows else ["station"]
    return pd.DataFrame(rows, columns=cols)
