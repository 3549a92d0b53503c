# Backward whirl of a collar section after a lateral kick.
#
#   drill-sim simulate --case docs/examples/backward_whirl.yaml --duration 30 --bag bags/backward_whirl
#   drill-sim report bags/backward_whirl       # orbits, whirl indicator, lateral acceleration
#
# The default case with: a vertical hole, 300 m of drill pipe (tool joints) over 60 m of 121 mm
# collars and a free bit end (off bottom), 120 rpm, wall friction 0.5 / 0.33, and one blow of
# 1500 N s to the collars' middle at 6 s (operation.kicks). Nothing here is tuned to a number:
# what the run gives, and the runs beside it, are in docs/examples/README.md.
name: backward_whirl
description: 'Backward whirl of a collar section after a lateral blow: 300 m of drill pipe and 60 m of
  121 mm collars hanging off bottom in a vertical 165 mm hole at 120 rpm; at 6 s the collars'' middle
  is struck sideways (1500 N s). With wall friction mu_s 0.5 / mu_k 0.33 the collars roll back round the
  hole (backward whirl); with the default 0.3 / 0.2 they bounce and settle. docs/examples/README.md.'
gravity_m_s2: 9.81
well:
  hole_diameter_m: 0.165
  survey:
    type: stations
    stations:
    - md_m: 0.0
      inclination_deg: 0.0
      azimuth_deg: 0.0
    - md_m: 372.0
      inclination_deg: 0.0
      azimuth_deg: 0.0
string:
  material:
    density_kg_m3: 7850.0
    youngs_modulus_pa: 210000000000.0
    poisson_ratio: 0.3
  eccentricity_m: 0.003
  stress_free_shape: straight
  sections:
  - name: drill_pipe
    length_m: 300.0
    outer_diameter_m: 0.101
    inner_diameter_m: 0.082
    tool_joint_diameter_m: 0.1334
    joint_length_m: 9.144
  - name: drill_collar
    length_m: 60.0
    outer_diameter_m: 0.121
    inner_diameter_m: 0.057
    element_length_m: 5.0
  - name: bit
    length_m: 2.0
    outer_diameter_m: 0.165
    inner_diameter_m: 0.057
    element_length_m: 2.0
mesh:
  vertical_element_length_m: 10.0
  deviated_element_length_m: 4.0
  vertical_limit_deg: 1.0
fluid:
  density_kg_m3: 1200.0
  added_mass_coefficient: 1.0
  lateral_damping_n_s_m2: 30.0
  torsional_damping_n_m_s_m: 0.05
contact:
  stiffness_n_m: 200000000.0
  restitution: 0.5
  mu_static: 0.5
  mu_kinetic: 0.3333333333333333
  stribeck_velocity_m_s: 0.05
  between_nodes: auto
damping:
  lateral_alpha_1_s: 0.1
  axial_alpha_1_s: 0.0
  torsional_alpha_1_s: 0.0
  stiffness_beta_s: 0.0001
top_drive:
  inertia_kg_m2: 500.0
  kp_n_m_s_rad: 20000.0
  ki_n_m_rad: 20000.0
  ramp_rpm_per_s: 30.0
  max_torque_n_m: 60000.0
  max_rpm: 250.0
hoist:
  hook_stiffness_n_m: 100000000.0
  hook_damping_n_s_m: 100000.0
  kp_m_s_per_n: 2.0e-06
  ki_1_s_per_n: 1.0e-06
  wob_ramp_n_per_s: 20000.0
  tag_speed_m_s: 0.05
  max_block_speed_m_s: 0.2
  max_wob_n: 200000.0
  off_bottom_m: 0.02
bit:
  type: off_bottom
solver:
  dt_s: 0.00025
  newmark_gamma: 0.5
  newmark_beta: 0.25
  max_iterations: 3
  tolerance: 1.0e-05
  jacobian: reuse
operation:
  rpm: 120.0
  wob_n: 0.0
  statistics_start_s: 10.0
  kicks:
  - time_s: 6.0
    md_m: 330.0
    impulse_n_s: 1500.0
    direction_deg: 0.0
telemetry:
  burst_interval_s: 1.0
  points:
  - name: collar_mid
    md_m: 330.0
  - name: collar_top
    md_m: 305.0
  - name: pipe
    md_m: 150.0
