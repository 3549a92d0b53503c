# drill_sim_ros node: default telemetry config (msg_config), see docs/node.md.
#
# Copy this file and pass it with `-p msg_config:=my_config.yaml`. Validated at start: an
# unknown key, an unknown channel, a rate <= 0 or above the solver rate 1/dt, or a QoS word
# other than those below is refused with the key named, and the node exits with code 2.
#
# Rates are in simulation time (solver-step decimation, never interpolation), except
# `diagnostics`, which is paced by wall time. A channel left out (or `enabled: false`) is not
# published. `type` is optional: each channel has exactly one message type (given here for
# reference); another type is refused.
# QoS: reliability reliable | best_effort; durability volatile | transient_local; depth >= 1
# (history is always keep-last).
# Topic names without a leading '/' are relative: they resolve under the node's namespace
# (`--ros-args -r __ns:=/rig1` gives /rig1/drill/...), so several rigs share one domain; /clock
# and /diagnostics stay global, as ROS expects.

# The paper's monitored points (same names as the embedded case). These override the case's
# telemetry points; delete the list to use the case's own.
telemetry_points:
  - {name: md1000, md_m: 1000.0}   # vertical section
  - {name: md1530, md_m: 1530.0}   # build
  - {name: md1840, md_m: 1840.0}   # late build
  - {name: md2140, md_m: 2140.0}   # near the bit (35 m above it)

# Rates: the vibration channels (IMU, whirl orbit, bit motion, loads and depth of cut) at
# 200 Hz; slower-moving channels (wall force, bit state, rig floor) at 50 Hz, the applied
# setpoints at 10 Hz and /clock at 100 Hz — together ≈ 3.5 k messages per sim second, which
# keeps publishing under ~5 % of a tick (docs/performance.md).
channels:
  # Per telemetry point: {point} is replaced by the point name.
  point_imu:
    topic: drill/points/{point}/imu
    type: sensor_msgs/msg/Imu
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  point_lateral:
    topic: drill/points/{point}/lateral
    type: geometry_msgs/msg/PointStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  point_contact:
    topic: drill/points/{point}/contact
    type: geometry_msgs/msg/Vector3Stamped
    rate_hz: 50.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  point_loads:                     # section loads: tension, shear, torque, bending moments
    topic: drill/points/{point}/loads
    type: geometry_msgs/msg/WrenchStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  point_vibration:                 # burst log: RMS, peak, shocks; once per telemetry.burst_interval_s (no rate_hz)
    topic: drill/points/{point}/vibration
    type: sensor_msgs/msg/JointState
    qos: {reliability: reliable, durability: volatile, depth: 10}
  # The bit.
  bit_twist:
    topic: drill/bit/twist
    type: geometry_msgs/msg/TwistStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_wrench:
    topic: drill/bit/wrench
    type: geometry_msgs/msg/WrenchStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_depth_of_cut:
    topic: drill/bit/depth_of_cut
    type: sensor_msgs/msg/JointState
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_state:
    topic: drill/bit/state
    type: sensor_msgs/msg/JointState
    rate_hz: 50.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  # The bit's own sensor (as a point's channels): its motion in its hole (free within the
  # gauge clearance), the gauge pads' wall force, the loads above it, its burst log.
  bit_imu:
    topic: drill/bit/imu
    type: sensor_msgs/msg/Imu
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_lateral:
    topic: drill/bit/lateral
    type: geometry_msgs/msg/PointStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_contact:
    topic: drill/bit/contact
    type: geometry_msgs/msg/Vector3Stamped
    rate_hz: 50.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_loads:
    topic: drill/bit/loads
    type: geometry_msgs/msg/WrenchStamped
    rate_hz: 200.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  bit_vibration:
    topic: drill/bit/vibration
    type: sensor_msgs/msg/JointState
    qos: {reliability: reliable, durability: volatile, depth: 10}
  # The rig floor.
  surface_wrench:
    topic: drill/surface/wrench
    type: geometry_msgs/msg/WrenchStamped
    rate_hz: 50.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  surface_twist:
    topic: drill/surface/twist
    type: geometry_msgs/msg/TwistStamped
    rate_hz: 50.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  setpoint_applied:
    topic: drill/setpoint/applied
    type: sensor_msgs/msg/JointState
    rate_hz: 10.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  # Once at start (and after a reset), transient local so late joiners get it; no rate_hz.
  well_path:
    topic: drill/well_path
    type: nav_msgs/msg/Path
    qos: {reliability: reliable, durability: transient_local, depth: 1}
  # RViz: the current string centre line, LINE_STRIP in frame `well` (NED).
  string_shape:
    topic: drill/string_shape
    type: visualization_msgs/msg/MarkerArray
    rate_hz: 2.0
    qos: {reliability: reliable, durability: volatile, depth: 1}
  # Simulation time, only while the parameter publish_clock is true.
  clock:
    topic: /clock
    type: rosgraph_msgs/msg/Clock
    rate_hz: 100.0
    qos: {reliability: reliable, durability: volatile, depth: 10}
  # Wall-time rate.
  diagnostics:
    topic: /diagnostics
    type: diagnostic_msgs/msg/DiagnosticArray
    rate_hz: 1.0
    qos: {reliability: reliable, durability: volatile, depth: 10}

# Setpoint inputs, std_msgs/msg/Float64: rpm in rev/min, wob in N.
inputs:
  rpm: {topic: drill/setpoint/rpm, qos: {reliability: reliable, durability: volatile, depth: 10}}
  wob: {topic: drill/setpoint/wob, qos: {reliability: reliable, durability: volatile, depth: 10}}
