# SPHERIC Test 2 (Issa & Violeau 2006; MARIN experiment, Kleefsman et al. 2005, J. Comput. Phys.
# 206, 363): 3D dam break on a box.  Geometry in docs/case-geometry.md section 2; run parameters are the
# DualSPHysics v5.4 reference configuration of issue 7 (dp 0.047 m, h = 2 dp, alpha 0.001,
# ViscoBoundFactor 0, Fourtakas diffusion delta 0.1, CFL 0.2, coef_sound 20, 3 boundary layers).
name: spheric_test2
description: 3D dam break of a 1.228 x 1.0 x 0.55 m column in a 3.22 x 1.0 x 1.0 m tank onto a box

dp: 0.047                      # [m]
kappa: 1.1547005383792517      # 2/sqrt(3): h = 2 dp [-]
bc: dbc_all
t_end: 6.0                     # [s]
output_interval: 0.01          # gauges every 0.01 s [s]
alpha: 0.001
visco_bound_factor: 0.0        # no viscosity between fluid and boundary (so mDBC2 noslip walls act as freeslip: docs/physics.md)
diffusion: fourtakas
delta: 0.1
coef_sound: 20.0
h_swl: 0.469                   # [m] c0 = 20 sqrt(9.81 h_swl) = 42.9 m/s, the reference run's c0
                               # (DualSPHysics takes HSwl from its particle positions, not the 0.55 m depth)
cfl: 0.2
integrator: symplectic
boundary_layers: 3

tank: {length: 3.22, width: 1.0, height: 1.0, lid: true}   # closed box, as the reference run

fluid:
  - {name: column, min: [1.992, 0.0, 0.0], max: [3.22, 1.0, 0.55]}

obstacles:
  - {name: box, center: [0.744, 0.5], size: [0.161, 0.403], height: 0.161, angle_deg: 0.0}

gauges:   # centreline; H1 behind the box, H4 in the reservoir (see the data's SOURCE.md)
  - {name: H1, x: 0.496, y: 0.5}
  - {name: H2, x: 0.992, y: 0.5}
  - {name: H3, x: 1.488, y: 0.5}
  - {name: H4, x: 2.638, y: 0.5}

probes:   # sensors at y = 0.471; sampled probe_offset * h in front of the face along its normal
  - {name: P1, x: 0.8245, y: 0.471, z: 0.021, normal: [1, 0, 0]}
  - {name: P2, x: 0.8245, y: 0.471, z: 0.061, normal: [1, 0, 0]}
  - {name: P3, x: 0.8245, y: 0.471, z: 0.101, normal: [1, 0, 0]}
  - {name: P4, x: 0.8245, y: 0.471, z: 0.141, normal: [1, 0, 0]}
  - {name: P5, x: 0.8035, y: 0.471, z: 0.161, normal: [0, 0, 1]}
  - {name: P6, x: 0.7635, y: 0.471, z: 0.161, normal: [0, 0, 1]}
  - {name: P7, x: 0.7235, y: 0.471, z: 0.161, normal: [0, 0, 1]}
  - {name: P8, x: 0.6835, y: 0.471, z: 0.161, normal: [0, 0, 1]}

bodies: [box]
