"""Tait (Cole) equation of state for weakly compressible SPH.

Monaghan 1994, J. Comput. Phys. 110, 399, eq. (3.8); Batchelor 1967:
p = B [(rho/rho0)^gamma - 1], B = c0^2 rho0 / gamma (Crespo et al. 2015, Comput. Phys. Commun.
187, 204, eq. 11), with c0 = coef_sound * sqrt(g h_swl) (DualSPHysics CoefSound).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# Polytropic exponent of water in the Tait equation (Monaghan 1994); fixed, the pair loops unroll it.
GAMMA = 7.0


def sound_speed_reference(coef_sound: float, gravity: float, h_swl: float) -> float:
    """c0 = coef_sound * sqrt(g h_swl) [m/s] (DualSPHysics user guide, CoefSound)."""
    return coef_sound * math.sqrt(gravity * h_swl)


def tait_b(c0: float, rho0: float, gamma: float = GAMMA) -> float:
    """B = c0^2 rho0 / gamma [Pa] (Crespo et al. 2015, eq. 11)."""
    return c0 * c0 * rho0 / gamma


def hydrostatic_density(depth, rho0: float, gravity: float, b: float, gamma: float = GAMMA):
    """Density that makes the Tait pressure hydrostatic at a depth below the free surface.

    Inverts p = B[(rho/rho0)^gamma - 1] = rho0 g depth: rho = rho0 (1 + rho0 g depth / B)^(1/gamma).
    """
    return rho0 * (1.0 + rho0 * gravity * np.asarray(depth) / b) ** (1.0 / gamma)


@njit(cache=True, inline="always")
def tait_pressure(rho, rho0, b):
    """p = B [(rho/rho0)^7 - 1] [Pa]; the exponent 7 is unrolled for speed (gamma fixed at 7 here)."""
    r = rho / rho0
    r2 = r * r
    return b * (r2 * r2 * r2 * r - 1.0)


@njit(cache=True, inline="always")
def tait_sound_speed(rho, rho0, c0):
    """c = sqrt(dp/drho) = c0 (rho/rho0)^3 for gamma = 7 [m/s]."""
    r = rho / rho0
    return c0 * r * r * r


@njit(cache=True, parallel=True)
def pressure_and_sound_speed(rho, n, rho0, b, c0, p_out, c_out, inv_rho_out):
    """Fill p, c and 1/rho for the first n particles (one pass, so pairs need no EOS evaluation)."""
    for i in prange(n):
        p_out[i] = tait_pressure(rho[i], rho0, b)
        c_out[i] = tait_sound_speed(rho[i], rho0, c0)
        inv_rho_out[i] = 1.0 / rho[i]
