# A reference SIMULATION of SPHERIC Test 2 (not a measurement): DualSPHysics v5.4, CPU build,
# 2 OpenMP threads on a 2-core machine, as reported in this project's issue 7. Same case and
# parameters as config/cases/spheric_test2.yaml: dp 0.047 m, h = 2 dp, Wendland, symplectic,
# DBC with 3 boundary layers, alpha 0.001 (ViscoBoundFactor 0), Fourtakas diffusion on all fluid
# particles (DDT 3) with delta 0.1, CFL 0.2, coef_sound 20 (c0 = 42.9 m/s), t_end 6 s, gauges
# every 0.01 s by its in-solver mass-rule gauges. Metrics against the measurements on the
# measurement time base over 0-6 s. analysis.spheric adds it as a row of the validation tables.
run: DualSPHysics v5.4 (reference)
dp: 0.047                 # [m]
bc: dbc_all
t_end: 6.0                # [s]
n_fluid: 5720
n_boundary: 22944
steps: 15813
wall_time_s: 2440.0       # [s] on 2 cores
excluded_particles: 0
levels:                   # W* [-], Pearson r [-], RMSE [m]; arrival [s] = first level above 0.01 m
  H1: {w_star: 0.664, pearson_r: 0.835, rmse: 0.084, arrival: 1.270}
  H2: {w_star: 0.507, pearson_r: 0.759, rmse: 0.101, arrival: 0.470}
  H3: {w_star: 0.462, pearson_r: 0.848, rmse: 0.081, arrival: 0.290}
  H4: {w_star: 0.609, pearson_r: 0.972, rmse: 0.064}
pressures:                # W* [-]; P1, P2 read no pressure (too little fluid in the kernel)
  P1: {w_star: null}
  P2: {w_star: null}
  P3: {w_star: 0.39}
  P4: {w_star: 0.45}
notes:
  - "P1 and P2 (z = 0.021, 0.061 m) read nothing at this resolution; P3, P4 peaks about twice the measured ones"
