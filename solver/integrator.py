"""Symplectic position-Verlet time integration and the variable time step (DualSPHysics scheme).

Leimkuhler et al. 1996; Monaghan 2005, Rep. Prog. Phys. 68, 1703; Dominguez et al. 2022,
Comp. Part. Mech. 9, 867, eqs. 21-23:
  predictor  r^{n+1/2} = r^n + dt/2 v^n,  v^{n+1/2} = v^n + dt/2 F^n,  rho^{n+1/2} = rho^n + dt/2 D^n
  corrector  v^{n+1} = v^n + dt F^{n+1/2},  r^{n+1} = r^n + dt/2 (v^n + v^{n+1}),
             rho^{n+1} = rho^n (2 - eps)/(2 + eps), eps = -(D^{n+1/2}/rho^{n+1/2}) dt
DBC boundary densities follow the same density update and are kept >= rho0, as DualSPHysics does
to keep walls from attracting fluid; mDBC densities come from the ghost nodes (solver/mdbc.py) and
are held over the step (DualSPHysics v5.4 ComputeSymplecticPre / Corr hold mDBC2 densities so).

State rows are named in solver/state.py; the fluid's rows SAVED.. hold the state at t^n.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .state import RHO, RHO_N, SAVED, VX, VY, VZ, X, Y, Z, Z0


@njit(cache=True, parallel=True)
def predict_fluid(n, s, ax, ay, az, drho, dt):
    """Save the state at t^n and advance half a step with the rates at t^n."""
    half = 0.5 * dt
    for i in prange(n):
        for k in range(SAVED):
            s[SAVED + k, i] = s[k, i]
        s[X, i] += half * s[VX, i]
        s[Y, i] += half * s[VY, i]
        s[Z, i] += half * s[VZ, i]
        s[VX, i] += half * ax[i]
        s[VY, i] += half * ay[i]
        s[VZ, i] += half * az[i]
        s[RHO, i] += half * drho[i]


@njit(cache=True, parallel=True)
def correct_fluid(n, s, ax, ay, az, drho, dt):
    """Full step from t^n with the rates at t^{n+1/2}."""
    half = 0.5 * dt
    for i in prange(n):
        eps = -drho[i] / s[RHO, i] * dt
        s[RHO, i] = s[SAVED + RHO, i] * (2.0 - eps) / (2.0 + eps)
        vx0, vy0, vz0 = s[SAVED + VX, i], s[SAVED + VY, i], s[SAVED + VZ, i]
        vx = vx0 + dt * ax[i]
        vy = vy0 + dt * ay[i]
        vz = vz0 + dt * az[i]
        s[X, i] = s[SAVED + X, i] + half * (vx0 + vx)
        s[Y, i] = s[SAVED + Y, i] + half * (vy0 + vy)
        s[Z, i] = s[SAVED + Z, i] + half * (vz0 + vz)
        s[VX, i] = vx
        s[VY, i] = vy
        s[VZ, i] = vz


# The two boundary updates below are written without a branch (every particle's new density is
# computed, and the mode only selects which one is stored): with ``if mode[i] == 0`` LLVM uses
# masked vector loads and stores, which on the AMD EPYC (Zen 4) host run about 100 times slower
# when the mask is empty, as it is for every particle of an all-mDBC run (measured: 2.77 ms
# against 0.03 ms per call for 64,276 particles; docs/performance.md item 20).

@njit(cache=True, parallel=True)
def predict_boundary(n, s, mode, drho, dt, rho0):
    """Half-step density update of the DBC particles (mode 0), saving rho^n in row RHO_N."""
    for i in prange(n):
        rho = s[RHO, i]
        updated = max(rho0, rho + 0.5 * dt * drho[i])
        s[RHO_N, i] = rho
        s[RHO, i] = updated if mode[i] == 0 else rho


@njit(cache=True, parallel=True)
def correct_boundary(n, s, mode, drho, dt, rho0):
    """Full-step density update of the DBC particles (mode 0; symplectic density rule)."""
    for i in prange(n):
        rho = s[RHO, i]
        eps = -drho[i] / rho * dt
        updated = max(rho0, s[RHO_N, i] * (2.0 - eps) / (2.0 + eps))
        s[RHO, i] = updated if mode[i] == 0 else rho


@njit(cache=True, parallel=True)
def apply_no_penetration(n, s, corr, dt):
    """After ``correct_fluid``: on each axis k where a particle has a no-penetration correction
    (corr[k] != 0, from mdbc2.no_penetration_velocities), v_k^{n+1} = v_k^n + corr_k and
    r_k^{n+1} = r_k^n + dt v_k^{n+1} replace the symplectic update; the other axes keep theirs,
    acceleration included (DualSPHysics v5.4 JSphCpu::ComputeSymplecticCorrT, MDBC2_NoPen)."""
    for i in prange(n):
        if corr[3, i] > 0.0:
            for k in range(3):
                if corr[k, i] != 0.0:
                    v = s[SAVED + VX + k, i] + corr[k, i]
                    s[VX + k, i] = v
                    s[X + k, i] = s[SAVED + X + k, i] + dt * v


def gate_motion(acceleration: float, lift: float, t: float) -> tuple[float, float, float]:
    """Rise [m], upward speed [m/s] and acceleration [m/s^2] of the prescribed gate at time t:
    uniform upward acceleration until it has risen by ``lift``, then rest."""
    rise = 0.5 * acceleration * t * t
    if rise >= lift:
        return lift, 0.0, 0.0
    return rise, acceleration * t, acceleration


def gate_rise(gate: dict | None, t: float) -> float:
    """How far the gate has risen at time t [m] (0 with no gate)."""
    return 0.0 if gate is None else gate_motion(gate["acceleration"], gate["lift"], t)[0]


def move_gate(s: np.ndarray, gate: np.ndarray, n: int, t: float, acceleration: float, lift: float) -> None:
    """Put the gate particles (gate == 1) where ``gate_motion`` has them at time t, with its speed."""
    rise, speed, _ = gate_motion(acceleration, lift, t)
    mask = gate[:n] == 1
    s[Z, :n][mask] = s[Z0, :n][mask] + rise
    s[VZ, :n][mask] = speed


def gate_acceleration(gate: dict | None, t: float) -> float:
    """The gate's upward acceleration at time t [m/s^2]: its own while it rises, 0 once lifted (or no gate)."""
    return 0.0 if gate is None else float(gate_motion(gate["acceleration"], gate["lift"], t)[2])


def variable_dt(h: float, cfl: float, ax: np.ndarray, ay: np.ndarray, az: np.ndarray,
                visc_dt: np.ndarray, sound: float) -> float:
    """dt = CFL min(dt_f, dt_cv) (Monaghan & Kos 1999; Dominguez et al. 2022, eq. 24) [s].

    dt_f = min_a sqrt(h / |F_a|), dt_cv = h / (sound + h max_a visc_dt_a).  The case key
    ``dt_rule`` picks the inputs (solver/simulation.py, docs/physics.md section 7):

    - ``dsph``, DualSPHysics v5.4 (JSphCpu::DtVariable, with AceMax from the interaction before
      gravity is added and ViscDtMax from InteractionForcesFluid): F_a without gravity,
      sound = max(c0, 10 v_max) (``dsph_sound_term``), visc_dt the largest signed
      v_ab . r_ab / (r^2 + eta^2), at least 0;
    - ``local``: F_a with gravity, sound = the largest local sound speed, visc_dt the largest
      |v_ab . r_ab| / (r^2 + eta^2).
    """
    f_max = math.sqrt(float(np.max(ax * ax + ay * ay + az * az))) if len(ax) else 0.0
    dt_f = math.sqrt(h / f_max) if f_max > 0.0 else math.inf
    v_max = float(np.max(visc_dt)) if len(visc_dt) else 0.0
    dt_cv = h / (sound + h * v_max)
    return cfl * min(dt_f, dt_cv)


def dsph_sound_term(c0: float, v_max: float) -> float:
    """max(c0, 10 v_max) [m/s], the sound term of DualSPHysics v5.4's time step (JSphCpu::DtVariable)."""
    return max(c0, 10.0 * v_max)
