"""Internals of the ROS 2 node ``drill_sim_node`` (see ``docs/node.md``).

* :mod:`~drill_sim_ros.ros.msg_config`: the telemetry config (``msg_configs/*.yaml``) loader,
  no ROS needed;
* :mod:`~drill_sim_ros.ros.pacing`: real-time-scaled step accounting, no ROS needed;
* :mod:`~drill_sim_ros.ros.publishers`: message building, serialisation once, raw publishing and
  in-node recording;
* :mod:`~drill_sim_ros.ros.sim_node`: the rclpy node itself;
* :mod:`~drill_sim_ros.ros.main_job`: the README's first command (node + schedule + bag);
* :mod:`~drill_sim_ros.ros.recorder`, :mod:`~drill_sim_ros.ros.player`: ``drill-sim record``
  and ``drill-sim play`` (DDS ↔ bag);
* :mod:`~drill_sim_ros.ros.environment`: loopback-only defaults for this package's processes.

rclpy is imported only inside functions or by ``publishers``, ``sim_node``, ``recorder``,
``player`` and ``main_job``.
"""
