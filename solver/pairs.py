"""Per-pair terms of the WCSPH equations, as small pure functions of scalars.

Conventions: r_ab = r_a - r_b, v_ab = v_a - v_b, and grad_a W_ab = F * r_ab with F from
``kernel.wendland_grad_factor`` (F < 0).  Each function returns the contribution of one
neighbour b to particle a, in the precision of its arguments (the literals are float32, simd.py).
"""
from __future__ import annotations

from numba import njit

from .simd import ONE, ZERO, fmax


@njit(cache=True, inline="always")
def continuity_term(m_scaled, vdotr, f):
    """m_b v_ab . grad_a W_ab, or that times rho_a / rho_b [kg/(m^3 s)]: m_scaled = m_b s_ab.

    s_ab = 1 is Monaghan 1992, eq. 4.3; s_ab = rho_a / rho_b is DualSPHysics v5.4
    (JSphCpu.cpp InteractionForcesFluid / InteractionForcesBound); parity.continuity_factors.
    """
    return m_scaled * vdotr * f


@njit(cache=True, inline="always")
def inverse_distance2(r2, eta2):
    """1 / (r_ab^2 + eta^2) [1/m^2], shared by the viscosity, the diffusion and the time-step terms."""
    return ONE / (r2 + eta2)


@njit(cache=True, inline="always")
def artificial_viscosity(alpha, h, vdotr, inv_d2, c_bar, rho_bar):
    """Monaghan artificial viscosity Pi_ab [m^5/(kg s^2)] (Monaghan 1992, eq. 4.2).

    Pi_ab = -alpha c_bar mu_ab / rho_bar with mu_ab = h v_ab . r_ab / (r_ab^2 + eta^2) for
    approaching pairs (v_ab . r_ab < 0), else 0; inv_d2 = 1 / (r_ab^2 + eta^2).  c_bar is c0
    (DualSPHysics v5.4, JSphCpu.cpp InteractionForcesFluid) or (c_a + c_b) / 2 (parity.viscosity_cbar).
    """
    if vdotr >= ZERO:
        return ZERO
    mu = h * vdotr * inv_d2
    return -alpha * c_bar * mu / rho_bar


@njit(cache=True, inline="always")
def hydrostatic_difference(dz, k1, k2, k3):
    """Fourtakas hydrostatic density difference rho^H_ab [kg/m^3] as a polynomial in z_ab = dz.

    rho0 ((1 + rho0 g z_ab / B)^(1/gamma) - 1) (Fourtakas et al. 2019, eq. 9; DualSPHysics v5.4
    JSphCpu.cpp InteractionForcesFluid, DDT2 branch) summed as its binomial series to z_ab^3, or
    its first term rho0 g z_ab / c0^2 (k2 = k3 = 0); coefficients: parity.hydrostatic_coefficients.
    """
    return dz * (k1 + dz * (k2 + dz * k3))


@njit(cache=True, inline="always")
def density_diffusion(coef_m, rho_a, rho_b, inv_rho_b, rho_h, f, r2, inv_d2):
    """Delta-SPH density diffusion term of particle a from neighbour b [kg/(m^3 s)].

    Molteni & Colagrossi 2009 (eq. 12) written as delta h c0 times the Brookshaw Laplacian of
    rho: 2 delta h c0 (rho_a - rho_b) (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) V_b
    = coef_m (rho_a - rho_b) F r^2 / (r^2 + eta^2) / rho_b, with coef_m = 2 delta h c0 m_b.
    The eta^2 in the denominator is DualSPHysics v5.4's (JSphCpu.cpp InteractionForcesFluid:
    ``/(rr2+Eta2)``); it scales the nearest neighbours' term by about 0.97.

    Fourtakas et al. 2019 (eq. 9) subtract the hydrostatic density difference rho_h = rho^H_ab
    (``hydrostatic_difference``); rho_h = 0 gives Molteni-Colagrossi.
    """
    drho = rho_a - rho_b + rho_h
    return coef_m * drho * f * r2 * inv_d2 * inv_rho_b


@njit(cache=True, inline="always")
def momentum_factor(m_b, p_a, p_b, inv_rho_a, inv_rho_b, visc, f):
    """K with m_b ((p_a + p_b)/(rho_a rho_b) + Pi_ab) grad_a W_ab = K r_ab [1/s^2 per m].

    Takes 1/rho (computed once per particle with the pressure): the pair loops then divide once
    per pair, not three times.

    The pressure and viscous parts of the momentum equation (Monaghan 1992, eq. 3.3 and 4.1;
    docs/physics.md section 5); the acceleration of a is -sum_b K r_ab.
    """
    return m_b * ((p_a + p_b) * inv_rho_a * inv_rho_b + visc) * f


@njit(cache=True, inline="always")
def approach_rate(vdotr, inv_d2, mirror):
    """The viscous term of the time-step limit [1/s]: max(s, mirror s), s = v_ab . r_ab / (r_ab^2 + eta^2).

    mirror = -1 gives |s| (``dt_rule: local``); mirror = 0 gives max(s, 0), DualSPHysics v5.4's
    signed form (JSphCpu.cpp InteractionForcesFluid: visc = max(dot_rr2, visc)); parity.visc_dt_mirror.
    """
    s = vdotr * inv_d2
    return fmax(s, mirror * s)
