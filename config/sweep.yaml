# Sweep configuration for the dam-break sensitivity study (validated against
# workflow/schemas/config.schema.json; semantic checks in workflow/scripts/sweep.py).
#
# The top-level keys `case`, `axes`, `exclude`, `fixed`, `estimates`, `experimental`
# describe the *default* sweep. `preset: NAME` overlays `presets.NAME` on them:
# a preset replaces `axes` and `exclude` wholesale and merges the other mappings
# key by key. Select one with `snakemake --config preset=paper`.
#
# Grid = Cartesian product of `axes` (axis names sorted, so key order never matters)
# minus every point matching all pairs of some `exclude` entry. Each point runs
#   <solver_cmd> run <case file> --out <results>/runs/<a~v/b~w/...>/run.nc --set KEY=VALUE ...
# Axis `n_p` sets dp = s / n_p; `dp` may be swept directly instead. Any other case key
# (dotted for nested keys) can be an axis or a fixed value without code changes.

preset: default

# --- the default sweep: the paper's grid (3 resolutions x kappa x DBC/mDBC, no mDBC at the
# coarsest: 10 runs) at resolutions and a window sized for a 2-core machine (README, "What it
# costs").
case: capasso2021          # config/cases/<case>.yaml (or a path to a case file)
s: 0.01                    # [m] gate-wall thickness; dp = s / n_p
axes:
  n_p: [0.4, 0.6, 0.8]     # dp = 25, 16.7, 12.5 mm: the paper's s/2, s/3, s/4 (n_p 2, 3, 4) times 5.
                           # Each divides the reservoir's 0.25 x 0.5 x 0.15 m, so every run holds
                           # the nominal water; n_p 0.5 (dp 20 mm) would build 10 % less (README)
  kappa: [1.0, 1.2]        # h = kappa * sqrt(3) * dp
  bc: [dbc, mdbc]          # the paper's two treatments ("DBC" = mDBC on dry surfaces, see README)
exclude:
  - {n_p: 0.4, bc: mdbc}   # as in the paper: mDBC is not run at the coarsest resolution
fixed:
  t_end: 2.0               # [s] gate opening, the impact on the obstacle, the wave reflected from
                           # the end wall; P5 (behind the obstacle) gets wet at about 1.5 s
  output_interval: 0.01    # [s]

# Cost model used only to request resources (mem_mb, runtime) per run, e.g. on SLURM.
# particles: fluid ~ (ref_dp/dp)^3, boundary ~ (ref_dp/dp)^2 (kappa/ref_kappa);
# dt ~ ref_dt (dp/ref_dp)(kappa/ref_kappa); work ~ particles * steps * (kappa/ref_kappa)^3.
# Calibrated 2026-12-24 (solver code of 6c452ba, 2 threads on the 2-core AMD EPYC machine, its host
# in a slow hour; README, Performance): capasso2021 at n_p = 4 (dp 2.5 mm), kappa 1.2, mDBC:
# 2,716,800 particles, 1.21 and 1.45 s per step over 50 steps from t = 0 in two runs (17:42 and
# 18:05 UTC) and 1.43 GB peak RSS; at dp 1 cm (kappa 1.2, mDBC, thickened wall and gate) the mean
# step over 0-1 s costs 0.915 x the first 50 (the gate's re-sorting and the ghost stencils not yet
# stored make the first steps dearer) and the mean dt is 0.767 x the first one, so n_p = 4
# averages 1.10-1.33 s per step and ~183,000 steps for 6 s.  Rate per thread, from the slower
# run = particles * 1.2^3 / 1.33 s / (2 threads * parallel_efficiency) = 2.2e6.
# (At b2f2fed, 2026-12-15, on the Emerald Rapids Xeon of the earlier measurements: 3.00 s per
# step and 7.6e5.)
estimates:
  ref_dp: 0.005                  # [m]
  ref_kappa: 1.0
  ref_particles: 448320          # measured at ref_dp: 150,000 fluid + 298,320 boundary
  ref_boundary_particles: 298320
  ref_dt: 5.47e-5                # [s] mean CFL step at ref_dp, ref_kappa (0.767 x the first, 7.14e-5)
  particle_steps_per_s_per_thread: 2.2e+6    # n_p = 4 above, mean over a moving flow, per thread
  parallel_efficiency: 0.8
  runtime_safety: 2.0
  startup_min: 2                 # [min] numba compilation, set-up
  runtime_min: 5                 # [min]
  runtime_max: 10080             # [min] (7 days)
  mem_base_mb: 1000
  bytes_per_particle: 600        # measured ~440 B per particle (1.43 GB at 2.7 M particles; a 31,158-particle run peaks at 222 MB)

experimental:
  data_dir: null           # null: $DAMBREAK_DATA_DIR if set, else ../shared/data/reference beside
                           # the checkout (analysis/experimental.py: data_dir); relative = from the project root
  required: false          # false: without measurements every run is compared with the finest run (a warning says so)

presets:
  # The 0.01 m wall and gate are thinner than one dp in the default sweep; mDBC needs 3 layers, so
  # both are built 3 layers thick on their dry side (docs/case-geometry.md), in every run so that
  # DBC and mDBC share one geometry. (Here, not in the top-level `fixed`, so that the other
  # presets do not inherit it: the paper's resolutions give the wall 2-4 layers of its own.)
  default:
    fixed:
      walls.0.thicken: true
      walls.1.thicken: true
      gate.thicken: true
      # mDBC as DualSPHysics v5.4's mDBC2 with its no-penetration correction (solver/mdbc2.py):
      # at these dp plain mDBC lets the thin sheet sink into the floor (12.6 % of the fluid
      # inside the solids at 0.7 s at dp 20 mm, kappa 1.0); the correction keeps it out (README)
      mdbc_slip: noslip
      mdbc_no_penetration: true
    analysis:
      # No measured data for this case: compare with the finest mDBC run at kappa 1.2. mDBC has
      # no DBC gap at the walls, and its finest run wets every gauge at these dp (some DBC runs
      # keep P3-P5 dry); kappa 1.2 gives each particle ~300 neighbours instead of ~170.
      reference: {bc: mdbc, kappa: 1.2}

  # Capasso et al. (2021): dp = s/2, s/3, s/4; kappa 1.0, 1.2; DBC (paper's label) and mDBC;
  # mDBC needs three wall layers, which dp = s/2 does not give -> excluded. 10 runs.
  paper:
    case: capasso2021
    axes:
      n_p: [2, 3, 4]
      kappa: [1.0, 1.2]
      bc: [dbc, mdbc]
    exclude:
      - {n_p: 2, bc: mdbc}
    fixed:
      t_end: 6.0
      output_interval: 0.01
    analysis:
      reference: {bc: mdbc, kappa: 1.2}   # until the measured levels are in the data directory

  # SPHERIC Test 2 (issue 7): the DualSPHysics v5.4 reference configuration (dp 0.047 m,
  # h = 2 dp, c0 = 42.9 m/s, 6 s; all other keys in config/cases/spheric_test2.yaml) and a
  # resolution sweep: DBC at 0.06 / 0.047 / 0.035 m; mDBC beside DBC at the reference dp (mDBC
  # needs 3 layers across the 0.161 m box: dp <= 0.053 m), and mDBC2 (no-slip, with its
  # no-penetration correction) there, at 0.035 m and at 0.025 m, the finest dp that runs in about
  # an hour on 2 cores (mDBC2 is the treatment that loses no fluid; plain mDBC at 0.035 m needs
  # 28,719 steps against 22,568 and loses 1.9 % of the fluid, README), and the paper's DBC label
  # (`dbc`: DBC on the surfaces the water touches at t = 0, mDBC on the dry ones, the box among
  # them; Capasso et al. 2021, section 4.1). 8 runs.
  # The tables put the reference run's row (data/experimental/spheric_test2/) beside ours.
  spheric2:
    case: spheric_test2
    axes:
      dp: [0.06, 0.047, 0.035, 0.025]
      bc: [dbc_all, dbc, mdbc]           # dbc: the paper's DBC label (mDBC on the surfaces dry at t = 0: the box, ...)
      mdbc_slip: [vel0, noslip]          # noslip: mDBC2 (solver/mdbc2.py) ...
      mdbc_no_penetration: [false, true]  # ... which runs with its no-penetration correction
    exclude:
      - {dp: 0.06, bc: mdbc}
      - {dp: 0.035, bc: mdbc, mdbc_slip: vel0}    # mDBC2 (noslip) does run at 0.035 m
      - {dp: 0.06, bc: dbc}
      - {dp: 0.035, bc: dbc}
      - {dp: 0.025, bc: dbc_all}                   # dp 0.025 m: mDBC2 only, the finest dp that
      - {dp: 0.025, bc: dbc}                       # runs in about an hour here (issue 12)
      - {dp: 0.025, bc: mdbc, mdbc_slip: vel0}
      - {bc: dbc_all, mdbc_slip: noslip}           # mDBC settings: DBC runs keep the defaults
      - {bc: dbc_all, mdbc_no_penetration: true}
      - {bc: dbc, mdbc_slip: noslip}
      - {bc: dbc, mdbc_no_penetration: true}
      - {mdbc_slip: vel0, mdbc_no_penetration: true}
      - {mdbc_slip: noslip, mdbc_no_penetration: false}
    fixed:
      t_end: 6.0
      output_interval: 0.01
    experimental:
      required: true             # the point of this preset is the comparison with the measurements
    estimates:
      ref_dp: 0.047
      ref_kappa: 1.1547005383792517
      ref_particles: 3.1e+4      # measured: 6,804 fluid + 24,354 boundary at dp 0.047 m (lattice solids)
      ref_boundary_particles: 2.43e+4
      ref_dt: 3.6e-4             # [s] mean CFL step of the 6 s run at dp 0.047 m (16,646 steps)
      particle_steps_per_s_per_thread: 1.4e+6   # 0-1.5 s window: 2.26e6 particle-steps/s on 2 threads (b2f2fed) / (2 x 0.8)
      cost_factors:              # 6 s at dp 0.047 m, 2 threads, one after the other (6ac75fd, 2026-12-21): DBC
        - {match: {bc: mdbc}, factor: 1.67}             # 164.4 s, mDBC 274.4 s, mDBC2 with no-penetration 255.3 s
        - {match: {mdbc_slip: noslip}, factor: 0.93}    # (0.93 x mDBC: cheaper passes, fewer steps)

# --- where things go (relative to the working directory; {preset} and {case} are filled in)
results_dir: results/{preset}
logs_dir: logs/{preset}
benchmarks_dir: benchmarks/runs/{preset}

solver_cmd: python -m solver   # command prefix; `run CASE --out RUN.nc ...` is appended
cases_dir: config/cases        # relative to the project root
threads: 1                     # per run (--threads): `snakemake --cores 2` then runs two runs at a time,
                               # which on 2 cores gets more done than one run on 2 threads (README, "What
                               # it costs"); results are the same for any thread count. Raise it for a
                               # preset with one long run (--config threads=2), or on a cluster (--set-threads)
check_case_values: true        # every grid point through the solver's case validation at start
snapshots:
  interval: 0              # [s] particle snapshots for ParaView every so many simulated seconds, in
                           # runs/<point>/run.snapshots/ (open run.pvd); 0 = off. A whole multiple
                           # of output_interval; about 46 MB per million particles per snapshot

analysis:
  window: null             # [t0, t1] in s for the metrics; null = overlap of run and reference
  pressure_mean: null      # [s] centred moving mean on both pressure series before their metrics
                           # (e.g. 0.03 hides the ~46 Hz acoustic ringing of SPHERIC2 under mDBC2,
                           # README); null = compared as sampled
  heatmap_axes: null       # [x, y] axes of the W* heat map; null = resolution axis, kappa, ...
  h_still: null            # [m] hydrostatic reference line in the pressure figure (null: none)
  reference: null          # without measured data: axis values of the run to compare with, e.g.
                           # {bc: mdbc, kappa: 1.2} (its finest dp); null = finest run of the grid
