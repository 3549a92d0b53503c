# drill_sim_ros shipped case `field`, the default: the paper's horizontal-well drill string with the
# project's cited choices (docs/model.md, "The two shipped cases"; docs/case_format.md).
#
# Copy this file to start your own case. Units are SI and named in every key (m, s, kg, N, Pa,
# rad only inside the solver; deg, rpm and /30 m appear where the key says so).
# Sources: Table 1 of the paper "Dynamic Analysis of a Horizontal Well Drillstring System"
# (string, materials, contact) and docs/model.md §1, §2, §6 (well, mesh, bit).
# Exponents carry a sign (2.0e+8) so that any YAML 1.1 reader sees numbers, not strings.

name: field
description: >-
  Horizontal well of the paper (Fig. 5 shape; geometry numbers are ours, docs/model.md §1):
  vertical to 1200 m, build and turn at 4 deg/30 m to 90 deg while the azimuth turns
  0 -> 20 deg, horizontal; the bit at 2175 m MD, planned TD 2475 m; 165 mm hole; string of
  paper Table 1.
gravity_m_s2: 9.81

well:
  hole_diameter_m: 0.165            # = bit diameter, 165 mm (paper Table 1)
  survey:
    # Our default well (the paper gives no survey numbers), docs/model.md §1.
    type: build_and_turn
    kop_md_m: 1200.0                # kick-off point (m MD)
    build_rate_deg_per_30m: 4.0     # build rate (deg / 30 m): end of build at 1875 m MD
    final_inclination_deg: 90.0     # horizontal
    azimuth_start_deg: 0.0          # north at the kick-off ...
    azimuth_end_deg: 20.0           # ... turning to N20E by the end of build (a 3-D well)
    td_md_m: 2475.0                 # planned TD (m MD): 300 m of hole to drill below the bit
    station_spacing_m: 30.0         # survey station spacing (m)

string:
  material:                         # steel, paper Table 1
    density_kg_m3: 7850.0
    # Table 1 prints 210x10^8 Pa: a typo for steel's 210 GPa. G = E / (2 (1 + nu)).
    youngs_modulus_pa: 2.1e+11
    poisson_ratio: 0.3
  eccentricity_m: 0.003             # mass imbalance, 3 mm (paper Table 1)
  stress_free_shape: straight       # straight pipe bent into the well (stiff string); chord: soft string (docs/model.md 3)
  sections:                         # top to bottom (paper Table 1); total 2175 m
    - name: drill_pipe
      length_m: 1650.0
      outer_diameter_m: 0.101
      inner_diameter_m: 0.082
      tool_joint_diameter_m: 0.1334   # 4 in. 15.70 lb/ft pipe, NC40 tool joint 5-1/4 in. OD (API RP 7G)
      joint_length_m: 9.144           # range 2 joint, 30 ft (API Spec 5DP: 27-30 ft); a node at each
      # no element_length_m: each joint in the whole number of elements nearest the mesh's
      # vertical / deviated lengths (10 m / 4 m, paper 5): 9.144 m and 4.572 m (docs/model.md 2)
    - name: hwdp
      length_m: 320.0
      outer_diameter_m: 0.101
      inner_diameter_m: 0.065
      tool_joint_diameter_m: 0.1334   # 4 in. HWDP: NC40, 5-1/4 in. tool joints, 30 ft joints
      joint_length_m: 9.144           # (centre wear pad 4-1/2 in. not modelled: docs/model.md 2)
      element_length_m: 10.0          # one element per joint (paper 5); its mid-element wall
                                      # contact halves the unsupported span (docs/model.md 2)
    - name: drill_collar
      length_m: 200.0
      outer_diameter_m: 0.121
      inner_diameter_m: 0.057
      element_length_m: 10.0
    - name: stabilizer
      length_m: 3.0
      outer_diameter_m: 0.160
      inner_diameter_m: 0.057         # Table 1 gives none: the collar ID is taken
      element_length_m: 3.0
    - name: bit
      length_m: 2.0
      outer_diameter_m: 0.165         # full gauge (only the bottom section may equal the hole)
      inner_diameter_m: 0.057         # our choice: the collar bore (a bit is hollow for mud)
      element_length_m: 2.0

mesh:
  vertical_element_length_m: 10.0   # paper §5: drill pipe elements 10 m in the vertical part
  deviated_element_length_m: 4.0    # ... and 4 m in the build and horizontal parts
  vertical_limit_deg: 1.0           # inclination below which the vertical length applies

fluid:
  density_kg_m3: 1200.0             # drilling fluid (paper Table 1)
  added_mass_coefficient: 1.0       # lateral added mass = C_a x displaced fluid mass
  lateral_damping_n_s_m2: 30.0      # viscous lateral damping per metre of string
  torsional_damping_n_m_s_m: 0.05   # viscous torsional damping per metre of string

contact:                            # wall contact (paper Table 1, eq. 5)
  stiffness_n_m: 2.0e+8
  restitution: 0.5                  # Hunt-Crossley normal law; rock impacts 0.3-0.7 (docs/model.md 4)
  mu_static: 0.3
  mu_kinetic: 0.2
  stribeck_velocity_m_s: 0.05       # slip speed of the static -> kinetic decay
  between_nodes: auto               # mid-element contact where a chord or a sag leaves the axis (docs/model.md 4)
  bit_gauge_clearance_m: 1.0e-3     # the bit free in its hole by 1 mm radially (docs/model.md 4)

damping:                            # Rayleigh-type structural damping
  lateral_alpha_1_s: 0.1
  axial_alpha_1_s: 0.0
  torsional_alpha_1_s: 0.0
  stiffness_beta_s: 1.0e-4          # docs/model.md 3 "Damping": what it does, why it stays

top_drive:                          # PI speed controller (docs/model.md §5): stiff by default
  inertia_kg_m2: 500.0
  kp_n_m_s_rad: 2.0e+4
  ki_n_m_rad: 2.0e+4
  ramp_rpm_per_s: 30.0              # setpoint rate limit
  max_torque_n_m: 60000.0
  max_rpm: 250.0

hoist:                              # hook + autodriller (docs/model.md §5)
  hook_stiffness_n_m: 1.0e+8
  hook_damping_n_s_m: 1.0e+5
  kp_m_s_per_n: 2.0e-6              # block speed per newton of WOB error
  ki_1_s_per_n: 1.0e-6
  wob_ramp_n_per_s: 20000.0        # WOB setpoint rate limit
  tag_speed_m_s: 0.05               # lowering speed when tagging bottom
  max_block_speed_m_s: 0.2
  max_wob_n: 200000.0
  off_bottom_m: 0.02                # bit distance off bottom at the static start

bit:
  # PDC bit with state-dependent delays (paper eqs. 6-8, docs/model.md §6): each cutter's
  # depth of cut is its axial advance since the N_r predecessors on its track swept the same
  # angle; cutting forces eps*A (tangential) and zeta*eps*A (axial) on the engaged
  # circular-segment area, wear-flat friction sigma*a*l and mu*gamma*a*W_f/2
  # (Richard-Germay-Detournay form). Rock and bit values: an RGD-type set used in public
  # axial-torsional codes, docs/model.md §6 (eps 60 MPa, zeta 0.6, sigma 60 MPa, mu 0.6,
  # gamma 1, 4 blades).
  type: pdc
  radius_m: 0.0825                  # 165 mm bit
  intrinsic_specific_energy_pa: 60.0e+6   # epsilon
  zeta: 0.6
  contact_strength_pa: 60.0e+6      # sigma
  wear_flat_length_m: 1.0e-3        # l (total)
  friction_coefficient: 0.6         # mu
  gamma: 1.0
  predecessors: 4                   # N_r: previous passes searched per cutter
  history_revolutions: 4.0          # angular span of the delay history
  contact_depth_m: 1.0e-4           # wear-flat contact ramps in over this depth of cut
  layout:                           # generated: same radii on every blade (full redundancy)
    blades: 4
    cutters_per_blade: 6
    cutter_diameter_m: 0.013
    back_rake_deg: 20.0
    inner_radius_m: 0.012
  # Alternatives (see docs/case_format.md):
  #   {type: roller_cone, radius_m: 0.0825, cones: 3, formation_stiffness_n_m: 5.0e+7,
  #    formation_damping_n_s_m: 2.0e+4, lobe_amplitude_m: 1.0e-3, friction_coefficient: 0.25,
  #    drillability_m_per_n_rev: 1.5e-7}
  #   {type: quasi_static, ...}  delay-free Detournay reaction on a stiff bottom
  #   {type: off_bottom}         free bit end

solver:                             # Newmark + modified Newton (paper §4, docs/model.md §7)
  dt_s: 2.5e-4                      # convergence study: docs/model.md §7 (whole ns)
  newmark_gamma: 0.5
  newmark_beta: 0.25
  max_iterations: 3
  tolerance: 1.0e-5
  jacobian: reuse                   # reuse | per_step
  acceptance: bounded               # bounded | applied (docs/model.md §7)
  threads: 2                        # 1 | 2: K0 product on a second core (same steps)

operation:                          # initial setpoints
  rpm: 60.0
  wob_n: 40000.0
  statistics_start_s: 8.0           # statistics ignore the start-up before this time

connection:                         # adding a stand at the top (docs/model.md 7 "Connections")
  stand_length_m: 27.432            # 3 joints of the top section's 9.144 m pipe
  pickup_m: 1.0                     # block raised off bottom before the rotation stops
  pickup_speed_m_s: 0.1
  spin_down_s: 10.0                 # rotation stopped, the string left to unwind
  slips_time_s: 90.0                # in slips while the stand is made up

telemetry:
  burst_interval_s: 1.0             # vibration sub's burst log: RMS, peak, shocks per interval (docs/topics.md)
  # The paper's monitored nodes 100, 200, 250, 280 (docs/model.md §2).
  points:
    - {name: md1000, md_m: 1000.0}  # vertical section
    - {name: md1530, md_m: 1530.0}  # build
    - {name: md1840, md_m: 1840.0}  # late build
    - {name: md2140, md_m: 2140.0}  # near the bit (35 m above it)
