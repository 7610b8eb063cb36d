"""Symplectic position-Verlet time integration and the variable time step (DualSPHysics scheme).

Leimkuhler et al. 1996; Monaghan 2005, Rep. Prog. Phys. 68, 1703; Dominguez et al. 2022,
Comp. Part. Mech. 9, 867, eqs. 21-23:
  predictor  r^{n+1/2} = r^n + dt/2 v^n,  v^{n+1/2} = v^n + dt/2 F^n,  rho^{n+1/2} = rho^n + dt/2 D^n
  corrector  v^{n+1} = v^n + dt F^{n+1/2},  r^{n+1} = r^n + dt/2 (v^n + v^{n+1}),
             rho^{n+1} = rho^n (2 - eps)/(2 + eps), eps = -(D^{n+1/2}/rho^{n+1/2}) dt
Boundary densities follow the same density update and are kept >= rho0, as DualSPHysics does to
keep walls from attracting fluid.

Fluid state array rows: 0-2 position, 3-5 velocity, 6 density; rows 7-13 hold the state at t^n.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

FLUID_ROWS = 14
# boundary rows: 0-2 position, 3-5 velocity, 6 density, 7 density at t^n, 8 initial z,
# 9-11 ghost-node offset (mDBC); int rows: 0 body index, 1 gate flag, 2 treatment (DBC/mDBC)
BOUND_ROWS = 12


@njit(cache=True, parallel=True)
def predict_fluid(n, s, ax, ay, az, drho, dt):
    """Save the state at t^n and advance half a step with the rates at t^n."""
    half = 0.5 * dt
    for i in prange(n):
        for k in range(7):
            s[7 + k, i] = s[k, i]
        s[0, i] += half * s[3, i]
        s[1, i] += half * s[4, i]
        s[2, i] += half * s[5, i]
        s[3, i] += half * ax[i]
        s[4, i] += half * ay[i]
        s[5, i] += half * az[i]
        s[6, i] += half * drho[i]


@njit(cache=True, parallel=True)
def correct_fluid(n, s, ax, ay, az, drho, dt):
    """Full step from t^n with the rates at t^{n+1/2}."""
    half = 0.5 * dt
    for i in prange(n):
        eps = -drho[i] / s[6, i] * dt
        s[6, i] = s[13, i] * (2.0 - eps) / (2.0 + eps)
        vx = s[10, i] + dt * ax[i]
        vy = s[11, i] + dt * ay[i]
        vz = s[12, i] + dt * az[i]
        s[0, i] = s[7, i] + half * (s[10, i] + vx)
        s[1, i] = s[8, i] + half * (s[11, i] + vy)
        s[2, i] = s[9, i] + half * (s[12, i] + vz)
        s[3, i] = vx
        s[4, i] = vy
        s[5, i] = vz


@njit(cache=True, parallel=True)
def predict_boundary(n, s, drho, dt, rho0):
    """Half-step density update of boundary particles, saving rho^n in row 7."""
    for i in prange(n):
        s[7, i] = s[6, i]
        s[6, i] = max(rho0, s[6, i] + 0.5 * dt * drho[i])


@njit(cache=True, parallel=True)
def correct_boundary(n, s, drho, dt, rho0):
    """Full-step density update of boundary particles (symplectic density rule)."""
    for i in prange(n):
        eps = -drho[i] / s[6, i] * dt
        s[6, i] = max(rho0, s[7, i] * (2.0 - eps) / (2.0 + eps))


def move_gate(s: np.ndarray, gate: np.ndarray, n: int, t: float, acceleration: float, lift: float) -> None:
    """Prescribed gate motion: uniform upward acceleration until it has risen by `lift` [m], then rest."""
    rise = 0.5 * acceleration * t * t
    speed = acceleration * t
    if rise >= lift:
        rise, speed = lift, 0.0
    mask = gate[:n] == 1
    s[2, :n][mask] = s[8, :n][mask] + rise
    s[5, :n][mask] = speed


def variable_dt(h: float, cfl: float, ax: np.ndarray, ay: np.ndarray, az: np.ndarray,
                visc_dt: np.ndarray, c_max: float) -> float:
    """dt = CFL min(dt_f, dt_cv) (Monaghan & Kos 1999; Dominguez et al. 2022, eq. 24) [s].

    dt_f = min_a sqrt(h / |F_a|), dt_cv = h / (c_max + h max_ab |v_ab . r_ab| / (r_ab^2 + eta^2)).
    """
    f_max = math.sqrt(float(np.max(ax * ax + ay * ay + az * az))) if len(ax) else 0.0
    dt_f = math.sqrt(h / f_max) if f_max > 0.0 else math.inf
    v_max = float(np.max(visc_dt)) if len(visc_dt) else 0.0
    dt_cv = h / (c_max + h * v_max)
    return cfl * min(dt_f, dt_cv)
