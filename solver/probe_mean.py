"""Probe readings averaged over each output interval (case key ``probe_sampling: interval_mean``).

A probe sampled once per output interval sees the pressure at one instant. The pressure of a
weakly compressible fluid rings at its sound frequency after an impact (46 Hz on SPHERIC Test 2,
README; 57 Hz at one sensor). Sampled 100 times a second, ringing above the 50 Hz Nyquist
frequency folds back into slower swings, and ringing just below it is caught at whatever phase a
sample lands on. With ``interval_mean`` each sample is instead the time mean of the
reading over the interval that ends at it, from the reading at the start of every time step:

    mean = (1 / (t_k - t_{k-1})) * integral_{t_{k-1}}^{t_k} p dt,

integrated with the trapezoidal rule over the steps' times (which land on t_{k-1} and t_k: the
time step is cut to reach every output time). This is the "integrate and dump" anti-aliasing
filter of a sampled signal; the first sample (t = 0) is the instantaneous reading.

The running sums live in one float64 array (``state``) so that a checkpoint can carry them.
"""
from __future__ import annotations

import numpy as np

INSTANT = "instant"
INTERVAL_MEAN = "interval_mean"
MODES = (INSTANT, INTERVAL_MEAN)
# the probe readings that are averaged (the run file's variables of dims (time, probe))
AVERAGED = ("pressure", "probe_kernel_sum", "wall_pressure")
_T_START, _T_PREV, _HEADER = 0, 1, 2


def empty_state(n_values: int) -> np.ndarray:
    """Running sums for ``n_values`` readings: [t_start, t_prev, integral (n), last reading (n)]."""
    state = np.zeros(_HEADER + 2 * n_values)
    state[_T_START] = state[_T_PREV] = np.nan     # no reading yet
    return state


def _parts(state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = (state.size - _HEADER) // 2
    return state[_HEADER:_HEADER + n], state[_HEADER + n:]


def restart(state: np.ndarray, t: float, values: np.ndarray) -> None:
    """Start a new interval at time t [s] with the readings there."""
    integral, last = _parts(state)
    integral[:] = 0.0
    last[:] = values
    state[_T_START] = state[_T_PREV] = t


def add(state: np.ndarray, t: float, values: np.ndarray) -> None:
    """Add the readings at time t [s] (>= the previous one): one trapezoid per reading."""
    integral, last = _parts(state)
    integral += 0.5 * (last + values) * (t - state[_T_PREV])
    last[:] = values
    state[_T_PREV] = t


def needs(state: np.ndarray, t: float) -> bool:
    """Whether a reading at time t adds to the interval (not at its start, where it is held)."""
    return not np.isnan(state[_T_START]) and t > state[_T_PREV]


def close(state: np.ndarray, t: float, values: np.ndarray) -> np.ndarray:
    """The mean over the interval that ends at t [s] with the readings there; starts the next one.

    Before any interval was started (the first sample), the readings themselves.
    """
    if np.isnan(state[_T_START]) or t <= state[_T_START]:
        restart(state, t, values)
        return np.array(values, dtype=float)
    add(state, t, values)
    integral, _ = _parts(state)
    mean = integral / (t - state[_T_START])
    restart(state, t, values)
    return mean


def thin_means(times: np.ndarray, means: np.ndarray, every: int) -> np.ndarray:
    """Interval means for an output interval ``every`` times as long: each new sample is the
    time-weighted mean of the ``every`` old ones that end in its interval (sample 0, the
    instantaneous one, is kept)."""
    times, means = np.asarray(times, float), np.asarray(means, float)
    if every <= 1:
        return means
    keep = np.arange(0, len(times), every)
    out = [means[0]]
    for a, b in zip(keep[:-1], keep[1:]):
        widths = np.diff(times[a:b + 1])
        out.append(np.tensordot(widths, means[a + 1:b + 1], axes=(0, 0)) / widths.sum())
    return np.array(out)
