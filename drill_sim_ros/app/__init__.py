"""The applications built on the run loop: headless runs, benchmarks, the time-step study and
the paper's studies (no ROS import; the node lives in :mod:`drill_sim_ros.ros`)."""
