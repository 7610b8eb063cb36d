"""The solver's progress line: simulated time, step, dt, steps/s and ETA, with compilation left out."""
from __future__ import annotations

import math


def progress_line(t: float, t_end: float, steps: int, dt: float, excluded: int, warm, now: float) -> str:
    """One progress line at simulated time t [s] (rate and ETA as ``progress_rate_and_eta``)."""
    rate, eta = progress_rate_and_eta(warm, now, t, steps, t_end)
    return (f"t = {t:.4f} / {t_end:.4f} s  step {steps}  dt {dt:.3e} s  {rate:.2f} steps/s  "
            f"ETA {_hms(eta)}  excluded {excluded}")


def progress_rate_and_eta(warm, now: float, t: float, steps: int, t_end: float
                          ) -> tuple[float, float]:
    """(steps per wall second, seconds left) measured since ``warm = (wall, t, steps)``.

    ``warm`` is taken after a segment's first step, so numba's compilation (tens of seconds,
    all inside that step) counts in neither. No step since then (or no ``warm``): (0, NaN),
    printed as an unknown ETA.
    """
    if warm is None:
        return 0.0, math.nan
    wall = now - warm[0]
    if not (wall > 0 and t > warm[1] and steps > warm[2]):
        return 0.0, math.nan
    return (steps - warm[2]) / wall, wall * (t_end - t) / (t - warm[1])


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--:--"
    s = int(seconds)
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"
