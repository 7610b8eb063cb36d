"""The DualSPHysics v5.4 parity options (issue 12, item 5) as constants of the pair loops.

Each option picks one of two formulas.  The pair loops stay branch-free: an option becomes a
pair of factors (one of them 0) in ``state.PairConstants``, and the loop computes
``a * formula_1 + b * formula_2`` in the form that costs one multiply-add.  The keys, their
values and defaults are in solver/defaults.py; docs/physics.md sections 4-7 and 9 give the
formulas.  Sources are the DualSPHysics v5.4 CPU code, read, not copied:
JSphCpu.cpp ``InteractionForcesFluid`` / ``InteractionForcesBound`` (pair terms),
``JSphCpu::DtVariable`` (time step) and JSph.cpp ``ConfigConstants`` (DDTkh, DDTgz).
"""
from __future__ import annotations

from typing import Any

from .eos import GAMMA

# Terms of the binomial series of the exact Fourtakas hydrostatic part kept (see hydrostatic_coefficients)
HYDRO_TERMS = 3


def binomial_series(exponent: float, terms: int) -> list[float]:
    """Coefficients a_1 .. a_terms of (1 + x)^exponent - 1 = sum_n a_n x^n."""
    coef, out = 1.0, []
    for n in range(1, terms + 1):
        coef *= (exponent - (n - 1)) / n
        out.append(coef)
    return out


def hydrostatic_coefficients(case: dict[str, Any], b: float) -> tuple[float, float, float]:
    """k_1 .. k_3 [kg/m^(3+n)] of the Fourtakas hydrostatic density difference
    rho^H_ab = z_ab (k_1 + z_ab (k_2 + z_ab k_3)), z_ab = z_a - z_b.

    ``ddt_hydrostatic: exact`` is Fourtakas et al. 2019 (Comput. Fluids 190, 346), eq. 9, as
    DualSPHysics v5.4 evaluates it (JSphCpu.cpp InteractionForcesFluid, DDT2 branch):
    rho0 ((1 + DDTgz z_ab)^(1/gamma) - 1) with DDTgz = rho0 |g_z| / B (JSph.cpp ConfigConstants).
    It is summed here as the binomial series in x = DDTgz z_ab to x^3 (a pow per pair would cost
    more than the rest of the pair): within the kernel support |x| <= 2h DDTgz = 14 h g / c0^2
    (0.007 in the SPHERIC case, 0.001 in the Capasso case), where the series is exact to 1e-7
    relative for |x| <= 0.01 and 2e-6 for |x| <= 0.02, about as close as DualSPHysics' own
    float32 pow of 1 + x.  ``linear`` keeps the first term, rho0 g z_ab / c0^2 (k_2 = k_3 = 0).
    """
    rho0 = case["rho0"]
    ddtgz = rho0 * case["gravity"] / b
    terms = HYDRO_TERMS if case["ddt_hydrostatic"] == "exact" else 1
    a = binomial_series(1.0 / GAMMA, terms) + [0.0] * (HYDRO_TERMS - terms)
    k = [rho0 * a_n * ddtgz ** (n + 1) for n, a_n in enumerate(a)]
    if case["diffusion"] not in ("fourtakas", "fourtakas_partial"):
        k = [0.0] * HYDRO_TERMS          # molteni and none: no hydrostatic part
    return k[0], k[1], k[2]


def ddt_partial(case: dict[str, Any]) -> float:
    """1 for ``diffusion: fourtakas_partial``, else 0.

    DualSPHysics' DDT type 2 ("Fourtakas") and type 3 ("Fourtakas full") both sum fluid
    neighbours only (Fourtakas et al. 2019, eq. 9).  They differ in the particles that get the
    term: type 3 gives it to every fluid particle; type 2 marks a particle that has any boundary
    particle within 2h and adds no diffusion to it at all (JSphCpu.cpp InteractionForcesFluid:
    ``deltap1 = FLT_MAX`` on the first boundary neighbour; with the per-particle Delta array of
    the CPU code, DDTArray, that also drops the fluid-fluid part).
    """
    return 1.0 if case["diffusion"] == "fourtakas_partial" else 0.0


def viscosity_cbar(case: dict[str, Any], c0: float) -> tuple[float, float]:
    """(cbar_c0, cbar_local): cbar_ab = cbar_c0 + cbar_local (c_a + c_b) in Pi_ab (Monaghan 1992, eq. 4.2).

    ``visc_cbar: c0`` is DualSPHysics v5.4 (JSphCpu.cpp InteractionForcesFluid: cbar = Cs0);
    ``local`` is the mean of the local sound speeds, (c_a + c_b) / 2 (Monaghan 1992).
    """
    return (c0, 0.0) if case["visc_cbar"] == "c0" else (0.0, 0.5)


def continuity_factors(case: dict[str, Any]) -> tuple[float, float]:
    """(cont_one, cont_ratio): the continuity sum of particle a is
    sum_b m_b v_ab . grad_a W_ab (cont_one + cont_ratio rho_a / rho_b).

    ``continuity: dsph`` is DualSPHysics v5.4 for fluid and DBC boundary particles alike
    (JSphCpu.cpp InteractionForcesFluid and InteractionForcesBound: ``* (rho_a / rho_b)``), the
    form d rho_a/dt = rho_a sum_b V_b v_ab . grad W_ab (Monaghan 2005, Rep. Prog. Phys. 68, 1703,
    eq. 2.26 with V_b = m_b / rho_b); ``monaghan`` is sum_b m_b v_ab . grad W_ab (Monaghan 1992,
    eq. 4.3).
    """
    return (0.0, 1.0) if case["continuity"] == "dsph" else (1.0, 0.0)


def visc_dt_mirror(case: dict[str, Any]) -> float:
    """The viscous time-step term of each pair is max(s, mirror s), s = v_ab . r_ab / (r^2 + eta^2).

    ``dt_rule: dsph``: mirror 0, so the term is the largest signed s, at least 0, as DualSPHysics
    v5.4 (JSphCpu.cpp InteractionForcesFluid / InteractionForcesBound: visc = max(dot_rr2, visc),
    from 0); ``local``: mirror -1, the largest |s|.
    """
    return 0.0 if case["dt_rule"] == "dsph" else -1.0


def parity_constants(case: dict[str, Any], c0: float, b: float) -> tuple[float, ...]:
    """The parity fields of PairConstants after rho0, in their order there (hydro_coef is k_1)."""
    _, k2, k3 = hydrostatic_coefficients(case, b)
    return (k2, k3, ddt_partial(case), *viscosity_cbar(case, c0), *continuity_factors(case),
            visc_dt_mirror(case))
