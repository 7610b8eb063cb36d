"""Named views of the particle state, and the argument bundles the compiled loops take.

The state lives in two 2-D float arrays (one row per quantity, one column per particle), so a
cell sort reorders every quantity with one gather and a checkpoint saves one array per set.  The
row numbers are named here, and nowhere else:

  fluid     x y z vx vy vz rho, then the same seven at t^n (the symplectic predictor's start)
  boundary  x y z vx vy vz rho, rho at t^n, z at t = 0 (gate motion), ghost-node offset gx gy gz
            (mDBC), the velocity the fluid's viscosity sees tvx tvy tvz and the on flag (mDBC2,
            solver/mdbc2.py); int rows: body index, gate flag, treatment (DBC/mDBC)
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

X, Y, Z, VX, VY, VZ, RHO = range(7)
SAVED = 7                      # fluid: row of x at t^n; row SAVED + k holds row k at t^n
FLUID_ROWS = 14
RHO_N, Z0, GX, GY, GZ = 7, 8, 9, 10, 11       # boundary rows after the first seven
TVX, TVY, TVZ, ON = 12, 13, 14, 15            # mDBC2: viscous velocity, 1 = on / 0 = switched off (dry)
BOUND_ROWS = 16
BODY, GATE, MODE = 0, 1, 2                    # boundary int rows


class Particles(NamedTuple):
    """One particle set as the pair loops read it: positions [m], velocities [m/s], density
    [kg/m^3], pressure [Pa], sound speed [m/s] and 1/density [m^3/kg], each a 1-D array in cell
    order."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    c: np.ndarray
    inv_rho: np.ndarray


# rows of the per-particle EOS array (filled once per evaluation by eos.pressure_and_sound_speed)
P, C, INV_RHO = range(3)
EOS_ROWS = 3


def particles(state: np.ndarray, eos_rows: np.ndarray) -> Particles:
    """The pair-loop view of a state array and its EOS rows (pressure, sound speed, 1/rho)."""
    return Particles(state[X], state[Y], state[Z], state[VX], state[VY], state[VZ], state[RHO],
                     eos_rows[P], eos_rows[C], eos_rows[INV_RHO])


class PairConstants(NamedTuple):
    """Constants of the pair physics (docs/physics.md), SI units."""

    h: float              # smoothing length [m]
    a_d: float            # kernel normalisation [1/m^3]
    mass: float           # particle mass [kg]
    alpha: float          # artificial viscosity, fluid-fluid [-]
    alpha_bound: float    # artificial viscosity, fluid-boundary [-]
    eta2: float           # 0.01 h^2 regularisation [m^2]
    ddt_coef: float       # 2 delta h c0, density diffusion [m^2/s]
    hydro_coef: float     # rho0 g / c0^2, Fourtakas hydrostatic part, first order in z_ab [kg/m^4]
    gravity: float        # [m/s^2], acting in -z
    rho0: float           # reference density [kg/m^3]
    # parity options (solver/parity.py says where each comes from); each picks a formula by 0/1 factors
    hydro_c2: float       # Fourtakas hydrostatic part, terms in z_ab^2, z_ab^3 (0 = linearised)
    hydro_c3: float       # [kg/m^5], [kg/m^6]
    ddt_partial: float    # 1 = no diffusion for a fluid particle with a boundary neighbour (DDT type 2), else 0
    cbar_c0: float        # viscosity cbar = cbar_c0 + cbar_local (c_a + c_b) [m/s]: (c0, 0) or (0, 1/2)
    cbar_local: float
    cont_one: float       # continuity factor cont_one + cont_ratio rho_a / rho_b: (0, 1) dsph, (1, 0) monaghan
    cont_ratio: float
    visc_dt_mirror: float # dt viscous term max(s, mirror s), s = v_ab . r_ab / (r^2 + eta^2): -1 = |s|, 0 = signed


# rows of the fluid rates array: acceleration [m/s^2], density rate [kg/(m^3 s)], and the viscous
# term of the time step, the largest |v_ab . r_ab| / (r_ab^2 + eta^2) or its signed form [1/s]
AX, AY, AZ, DRHO, VISC_DT = range(5)
RATE_ROWS = 5
