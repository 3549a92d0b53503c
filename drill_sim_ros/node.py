"""``drill_sim_node``: the virtual rig as a ROS 2 node (node name ``drill_sim``).

Usage::

    drill_sim_node [--ros-args -p real_time_factor:=1.0 -p case:=my_case.yaml ...]
    ros2 run drill_sim_ros drill_sim_node --ros-args -p record:=true

Parameters, topics, services and exit codes: ``docs/node.md``. Exit codes: 0 stopped cleanly
(SIGINT / SIGTERM / ``duration_s`` reached; the bag, if recording, is closed and readable),
2 invalid input (a parameter out of range or of the wrong type, a bad case or msg_config; one
``drill_sim_node: error: ...`` line, no traceback), 3 the solver diverged (the static start,
or a step with ``duration_s`` set).

The node honours the user's ROS environment (``ROS_DOMAIN_ID``,
``ROS_AUTOMATIC_DISCOVERY_RANGE``, ...); scripts and tests should set
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a domain id of their own.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

__all__ = ["main"]

PROG = "drill_sim_node"
EXIT_USAGE = 2
EXIT_DIVERGED = 3

_HELP = """\
usage: drill_sim_node [--ros-args -p NAME:=VALUE ...]

The drill_sim ROS 2 node: steps the drillstring simulator in real-time-scaled loops, takes
setpoints on /drill/setpoint/rpm (rev/min) and /drill/setpoint/wob (N), std_msgs/Float64, and
publishes the telemetry of msg_configs/default.yaml (see docs/node.md).

parameters (-p NAME:=VALUE):
  case:=FILE              case YAML ('' = embedded paper case)
  real_time_factor:=F     sim time per wall time, 0..100 (1.0; 0 = as fast as possible)
  dt_s:=S                 solver step override (s, 0 = case default)
  msg_config:=FILE        telemetry config ('' = package default)
  rpm:=R  wob_n:=N        initial setpoints (rev/min, N); settable at run time
  publish_clock:=BOOL     publish /clock (true)
  record:=BOOL            record every published message to a bag (false)
  bag_path:=DIR           bag directory ('' = bags/run_<UTC timestamp>)
  duration_s:=S           stop after S of sim time (0 = until stopped)
services: ~/reset ~/pause ~/resume (std_srvs/Trigger)
exit codes: 0 ok, 2 invalid input, 3 solver diverged (with duration_s)
"""


def _split_ros_args(args: Sequence[str]) -> tuple[list[str], list[str]]:
    """(non-ROS arguments, everything from the first ``--ros-args`` on)."""
    args = list(args)
    if "--ros-args" in args:
        i = args.index("--ros-args")
        return args[:i], args[i:]
    return args, []


def main(argv: Sequence[str] | None = None) -> int:
    """Run the node until SIGINT / SIGTERM or ``duration_s``.

    Args:
        argv: arguments without the program name (default: ``sys.argv[1:]``); ROS arguments
            after ``--ros-args``.

    Returns:
        The exit code (0 ok, 2 invalid input, 3 diverged).
    """
    args = list(sys.argv[1:] if argv is None else argv)
    plain, ros_args = _split_ros_args(args)
    if any(a in ("-h", "--help") for a in plain):
        sys.stdout.write(_HELP)
        return 0
    if plain:
        print(
            f"{PROG}: error: unexpected arguments {plain!r}; parameters go after --ros-args "
            "(e.g. --ros-args -p real_time_factor:=0.5)",
            file=sys.stderr,
        )
        return EXIT_USAGE

    from drill_sim_ros.core.errors import DrillSimError, SolverDivergedError
    from drill_sim_ros.ros.sim_node import NodeSession

    try:
        session = NodeSession(args=[PROG, *ros_args])
    except SolverDivergedError as err:  # the static start could not be found
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return EXIT_DIVERGED
    except DrillSimError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted during start-up", file=sys.stderr)
        return 0
    node = session.node
    session.install_signal_handlers()
    code = 0
    try:
        session.spin()
        code = node.exit_code
        reason = node.stop_reason or "stopped"
        node.get_logger().info(
            f"{reason}; t = {node.stamp_ns * 1e-9:.3f} s sim, achieved RTF "
            f"{node.bench_summary()['achieved_real_time_factor']:.3g}"
        )
    except DrillSimError as err:
        print(f"{PROG}: error: {err}", file=sys.stderr)
        code = EXIT_USAGE
    finally:
        try:
            session.close()
            if node.recorder is not None:
                print(f"{PROG}: bag closed: {node.recorder.path}", file=sys.stderr)
        except DrillSimError as err:
            print(f"{PROG}: error: {err}", file=sys.stderr)
            code = code or EXIT_USAGE
    return code


if __name__ == "__main__":
    sys.exit(main())
