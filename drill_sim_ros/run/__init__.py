"""The run loop: one :class:`~drill_sim_ros.core.simulation.Simulation` run, no ROS, no bags.

The layer just above the core, below the headless runs (:mod:`drill_sim_ros.app`) and the
node (:mod:`drill_sim_ros.ros`); it imports the core and nothing else of the package.

* :mod:`~drill_sim_ros.run.events`: step-count arithmetic (decimation, duration, settling);
* :mod:`~drill_sim_ros.run.loop`: :class:`~drill_sim_ros.run.loop.RunLoop` — batches of
  solver steps that end on the next event, setpoints, schedules, the statistics window;
* :mod:`~drill_sim_ros.run.schedule`: setpoint schedules (CSV / YAML rows);
* :mod:`~drill_sim_ros.run.stationarity`: the statistics window's two halves compared;
* :mod:`~drill_sim_ros.run.diagnostics`: the one ``/diagnostics`` content builder;
* :mod:`~drill_sim_ros.run.summary`: :class:`~drill_sim_ros.run.summary.RunSummary`, its
  stop reason, text and JSON forms;
* :mod:`~drill_sim_ros.run.paths`: default output paths (``bags/run_<UTC timestamp>``).
"""
