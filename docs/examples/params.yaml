# Parameters of drill_sim_node as a ROS 2 params file (docs/node.md has the full table):
#   drill_sim_node --ros-args --params-file docs/examples/params.yaml
#   ros2 run drill_sim_ros drill_sim_node --ros-args --params-file docs/examples/params.yaml
# The top key is the node's name (`drill_sim`; `/**` would match any node name).
drill_sim:
  ros__parameters:
    real_time_factor: 1.0
    rpm: 60.0
    wob_n: 40000.0
    record: false
