"""Every physical and numerical default of the solver, in one place, with its source.

A case file may override any entry of ``PARAMETERS`` at its top level; ``--set KEY=VALUE``
on the command line overrides the case file.  Units are SI.

Sources
-------
- DualSPHysics v5 user guide and XML defaults (Dominguez et al. 2022, "DualSPHysics: from fluid
  dynamics to multiphysics problems", Comp. Part. Mech. 9, 867-895), cited as [DSPH].
- Capasso et al. 2021, Water 13, 2133, section 4 (kappa, dp = s / n_p), cited as [CAP].
- Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543 (artificial viscosity), cited as [MON].
- Molteni & Colagrossi 2009, Comput. Phys. Commun. 180, 861, and Fourtakas et al. 2019,
  Comput. Fluids 190, 346 (density diffusion), cited as [MC09] and [FOU19].
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import probe_mean


@dataclass(frozen=True)
class Parameter:
    """One run parameter: default value, accepted type, allowed values or range, and doc."""

    default: Any
    kind: type
    doc: str
    choices: tuple | None = None
    minimum: float | None = None   # inclusive lower bound
    above: float | None = None     # exclusive lower bound
    maximum: float | None = None   # inclusive upper bound


PARAMETERS: dict[str, Parameter] = {
    "dp": Parameter(0.005, float, "initial inter-particle spacing [m] ([CAP] dp = s / n_p)", above=0.0),
    "kappa": Parameter(1.0, float, "smoothing coefficient: h = kappa * sqrt(3 dp^2) [-] ([CAP], [DSPH] CoefH)",
                       above=0.0, maximum=3.0),
    "bc": Parameter("dbc_all", str, "boundary treatment: dbc_all = DBC on every surface ([DSPH] DBC), "
                    "mdbc = mDBC on every surface (English et al. 2022), dbc = the paper's label: DBC on "
                    "surfaces wet at t = 0, mDBC on dry ones ([CAP] section 4.1)",
                    choices=("dbc_all", "dbc", "mdbc")),
    "t_end": Parameter(1.0, float, "simulated time [s]", above=0.0),
    "output_interval": Parameter(0.01, float, "interval between sampled measurements [s]", above=0.0),
    "alpha": Parameter(0.01, float, "Monaghan artificial viscosity coefficient [-] ([MON]; [DSPH] Visco)",
                       minimum=0.0, maximum=1.0),
    "visco_bound_factor": Parameter(1.0, float, "multiplier of alpha between fluid and boundary [-] "
                                    "([DSPH] ViscoBoundFactor)", minimum=0.0),
    "diffusion": Parameter("fourtakas", str, "density diffusion: molteni [MC09], fourtakas [FOU19] (hydrostatic "
                           "part removed; every fluid particle: [DSPH] DensityDT 3, 'Fourtakas full'), "
                           "fourtakas_partial (the same, but none for a fluid particle with a boundary particle "
                           "within 2h: [DSPH] DensityDT 2) or none; the default is the reference run's DDT 3 "
                           "(issue 7)", choices=("fourtakas", "fourtakas_partial", "molteni", "none")),
    "ddt_hydrostatic": Parameter("exact", str, "hydrostatic part of the Fourtakas term: exact, "
                                 "rho0 ((1 + rho0 g z_ab / B)^(1/gamma) - 1) ([FOU19] eq. 9, as [DSPH] "
                                 "JSphCpu.cpp evaluates it), or linear, its first term rho0 g z_ab / c0^2",
                                 choices=("exact", "linear")),
    "visc_cbar": Parameter("c0", str, "sound speed cbar_ab of the artificial viscosity: c0 ([DSPH] "
                           "JSphCpu.cpp InteractionForcesFluid) or local, (c_a + c_b) / 2 ([MON])",
                           choices=("c0", "local")),
    "continuity": Parameter("dsph", str, "continuity sum of fluid and DBC particles: dsph, "
                            "sum_b m_b v_ab . grad W_ab rho_a / rho_b ([DSPH] JSphCpu.cpp "
                            "InteractionForcesFluid / InteractionForcesBound), or monaghan, without "
                            "rho_a / rho_b ([MON] eq. 4.3)", choices=("dsph", "monaghan")),
    "dt_rule": Parameter("dsph", str, "inputs of the CFL time step: dsph, max(c0, 10 v_max), |dv/dt| without "
                         "gravity and the largest signed v_ab . r_ab / (r^2 + eta^2) ([DSPH] "
                         "JSphCpu::DtVariable), or local, the largest local sound speed, |dv/dt| with gravity "
                         "and the largest |v_ab . r_ab| / (r^2 + eta^2)", choices=("dsph", "local")),
    "delta": Parameter(0.1, float, "density diffusion coefficient [-] ([DSPH] DensityDT value)",
                       minimum=0.0, maximum=1.0),
    "coef_sound": Parameter(20.0, float, "c0 = coef_sound * sqrt(g h_swl) [-] ([DSPH] CoefSound)", above=0.0),
    "h_swl": Parameter(0.0, float, "still-water depth in c0 = coef_sound * sqrt(g h_swl) [m]; 0 = the top of the "
                       "highest fluid block ([DSPH] HSwl, which is automatic from the particle positions)",
                       minimum=0.0),
    "cfl": Parameter(0.2, float, "Courant number of the variable time step [-] ([DSPH] CFLnumber)",
                     above=0.0, maximum=1.0),
    "integrator": Parameter("symplectic", str, "time integrator ([DSPH] StepAlgorithm=2)",
                            choices=("symplectic",)),
    "mdbc_corrector": Parameter(False, bool, "recompute the mDBC boundary densities in the symplectic corrector too; "
                                "false = once per step, in the predictor, and the corrector reuses them: DualSPHysics' "
                                "default ([DSPH] JSphCpuSingle::Interaction_Forces, MdbcCorrector = false)"),
    "mdbc_slip": Parameter("vel0", str, "velocity of mDBC boundary particles: vel0, the wall's own (mDBC, "
                           "[DSPH] SlipMode 1 'DBC vel=0'), or mDBC2 ([DSPH] v5.4 SlipMode 2 / 3: dry particles "
                           "switched off, pressure cloning, the fluid's viscosity sees the tangential part of "
                           "2 v_wall - v_ghost) with noslip, or of v_ghost with freeslip; solver/mdbc2.py",
                           choices=("vel0", "noslip", "freeslip")),
    "mdbc_no_penetration": Parameter(False, bool, "mDBC2's no-penetration correction of fluid particles moving "
                                     "into the first boundary layer ([DSPH] v5.4 MDBC2_NoPen); needs mdbc_slip "
                                     "noslip or freeslip"),
    # DualSPHysics' choice stays the default although offset measured better against SPHERIC Test 2
    # (dp 0.047 m, 0-6 s, mDBC2 no-slip: W* at P1-P4 0.771 / 0.741 / 0.707 / 0.628 against 0.595 /
    # 0.579 / 0.575 / 0.512, levels within 0.03, none lost): offset is fragile.  There its step fell
    # to 4e-5 s at the impact (3.5e-4 s otherwise), and the Capasso case (dp 16.7 mm, kappa 1.2,
    # gate lifting) stopped at t = 0.30 s with dt below dt_min, where dsph ran on (docs/physics.md).
    "mdbc_nopen_ratio": Parameter("dsph", str, "distance ratio of the no-penetration factor 3 - 4 max(ratio, "
                                  "0.25): dsph = |r_c / n_c| in metres, as DualSPHysics v5.4 releases it (the factor "
                                  "is 2 at every spacing below 0.25 m), or offset = the same in units of the ghost "
                                  "offset |x_g - x_b|, so the factor falls from 2 near the boundary particle to 0 at "
                                  "the layer limit 0.75 |x_g - x_b|; solver/mdbc2.py", choices=("dsph", "offset")),
    "rho0": Parameter(1000.0, float, "reference density of water [kg/m^3]", above=0.0),
    "gravity": Parameter(9.81, float, "gravitational acceleration, acting along -z [m/s^2]", minimum=0.0),
    "rho_min": Parameter(700.0, float, "fluid density below which a particle is excluded [kg/m^3] "
                         "([DSPH] RhopOutMin)", above=0.0),
    "rho_max": Parameter(1300.0, float, "fluid density above which a particle is excluded [kg/m^3] "
                         "([DSPH] RhopOutMax)", above=0.0),
    "boundary_init": Parameter("rho0", str, "initial density of boundary particles: rho0 (DualSPHysics "
                               "GenCase) or hydrostatic (the still-water density at their depth)",
                               choices=("rho0", "hydrostatic")),
    "boundary_layers": Parameter(0, int, "boundary particle layers; 0 = enough to fill the kernel support "
                                 "(ceil(2h/dp))", minimum=0, maximum=20),
    "gauge_spacing": Parameter(0.5, float, "vertical spacing of water-level gauge samples, in units of dp [-] "
                               "([DSPH] MeasureTool)", above=0.0, maximum=2.0),
    "gauge_mass_limit": Parameter(0.5, float, "free surface where the kernel-weighted mass falls to this "
                                  "fraction of the in-fluid reference [-] (Capasso eq. 15)",
                                  above=0.0, maximum=1.0),
    "probe_min_shepard": Parameter(0.1, float, "a pressure probe reads 0 Pa (dry) where the Shepard sum of the fluid, "
                                   "sum V_b W, is below this [-] ([DSPH] MeasureTool -kclimit)", minimum=0.0,
                                   maximum=1.0),
    "probe_offset": Parameter(1.0, float, "pressure probes sit this many h in front of their face, along its "
                              "outward normal [-]", minimum=0.0, maximum=4.0),
    "probe_sampling": Parameter("instant", str, "what a probe sample is: instant (the reading at the output time, "
                                "as [DSPH] MeasureTool) or interval_mean (the time mean of the reading over the "
                                "output interval that ends there, from every time step; solver/probe_mean.py)",
                                choices=probe_mean.MODES),
    "threads": Parameter(0, int, "numba threads; 0 = all cores", minimum=0),
    # --- reliability: guards that stop a run (exit code 3) and checkpoints (solver/checkpoint.py)
    "max_excluded_fraction": Parameter(0.05, float, "the run stops when more than this fraction of the initial "
                                       "fluid particles has been excluded (left the domain, or density outside "
                                       "rho_min..rho_max); excluded particles are counted either way; 1 = never "
                                       "stop [-] ([DSPH] PartsOutMax, whose default 1 lets a run lose every particle)",
                                       minimum=0.0, maximum=1.0),
    "dt_min": Parameter(0.0, float, "the run stops when the CFL time step falls below this [s]; 0 = automatic, "
                        "DT_MIN_FACTOR * cfl * h / c0 (see below) ([DSPH] DtMin, which clamps instead of stopping)",
                        minimum=0.0),
    "checkpoint_interval": Parameter(0.0, float, "simulated time between checkpoints [s]; 0 = none by simulated "
                                     "time (wall-time checkpoints: CLI --checkpoint-every)", minimum=0.0),
    # --- visualisation (solver/snapshots.py)
    "snapshot_interval": Parameter(0.0, float, "simulated time between particle snapshots for ParaView (VTK .vtu "
                                   "files with a .pvd index in RUN.snapshots/ beside RUN.nc) [s]; 0 = none; else "
                                   "a whole multiple of output_interval (snapshots are taken at sample times)",
                                   minimum=0.0),
}

# The parity options (visc_cbar, continuity, ddt_hydrostatic, dt_rule; issue 12 item 5) default to
# DualSPHysics v5.4's choice.  Measured on SPHERIC Test 2 as shipped (dp 0.047 m, DBC, 0-6 s, 2
# threads, commit 74f3981), all four at DualSPHysics' choice against all four at the solver's old
# formulas (integ a0d30d2): W* at H1-H4 0.688 / 0.481 / 0.460 / 0.631 against 0.678 / 0.488 /
# 0.458 / 0.628, the same arrivals (H3 / H2 / H1 0.271 / 0.431 / 1.19 s), W* at P1-P4 0.391 /
# 0.429 / 0.453 / 0.433 against 0.396 / 0.442 / 0.468 / 0.458 (DBC face pressures correlate with
# nothing either way: r -0.13..0.24), 16,286 steps against 16,629.  No level is measurably worse,
# so DualSPHysics' choices stay the defaults.  The options were measured together, not one by one.
# `diffusion` stays `fourtakas` (DDT type 3), the reference run's choice (issue 7).

# Automatic dt_min (dt_min = 0): this fraction of the sound-speed step cfl * h / c0.  The viscous
# part of the CFL step cannot fall below about h / (6 c0) while particle speeds stay below c0, and
# the force part falls 100-fold only for accelerations of ~1e4 c0^2 / h (about 1e8 m/s^2 in the
# Capasso case): a step 100 times below cfl h / c0 means the run has blown up, and it would take
# 100 times longer anyway.
DT_MIN_FACTOR = 0.01
# Default of `python -m solver run --checkpoint-every`: seconds of wall time between checkpoints.
# A 2-core run of the paper's finest case takes days; losing at most 10 minutes on a kill costs
# little, and a run shorter than this writes none (no overhead).
CHECKPOINT_EVERY_S = 600.0
# Checkpoints kept in RUN.nc.ckpt/: the newest two, so that a checkpoint cut short by a kill (or a
# full disk) still leaves a valid older one.
CHECKPOINT_KEEP = 2
# Case keys that never change the computed trajectory (threads: the per-particle sums do not depend
# on the thread count, see solver/checkpoint.py; the guards only stop a run): a checkpoint written
# with other values of these keys may be resumed.
RESUME_FREE_KEYS = ("threads", "checkpoint_interval", "max_excluded_fraction", "dt_min", "description")
# Keys that may differ when a run goes on from a checkpoint, under conditions
# (checkpoint.extension_problems): a later t_end extends the run; an output_interval that is a
# whole multiple of the old one thins the samples already taken.
RESUME_EXTEND_KEYS = ("t_end", "output_interval")

# Artificial-viscosity singularity guard: eta^2 = 0.01 h^2 ([MON]; docs/physics.md section 5).
ETA2_FACTOR = 0.01
# mDBC needs three particle layers normal to the fluid (Capasso et al. 2021, section 4.1); a wall or
# gate with `thicken: true` is built this many layers thick (solver/lattice.py).
MIN_MDBC_LAYERS = 3
# A case whose fluid, built on the dp lattice, holds a mass that differs from the nominal one
# (block volume * rho0) by more than this fraction gets a warning (solver/geometry.py) [-].
FLUID_MASS_WARN_FRACTION = 0.02


def default_values() -> dict[str, Any]:
    """All defaults as a plain dict."""
    return {name: p.default for name, p in PARAMETERS.items()}
