"""Start the virtual rig: ``ros2 launch drill_sim_ros drill_sim.launch.py case:=my_case.yaml``.

Launch arguments (each maps to the node parameter of the same name, see docs/node.md):
    case: path of a case YAML file; empty (default) uses the embedded paper case.
    real_time_factor: sim time per wall time; 1.0 = wall clock, 0 = as fast as possible.
    msg_config: telemetry config YAML; empty uses the package's msg_configs/default.yaml.
    publish_clock: publish /clock (true / false).
    record: record every published message to a bag (true / false).
    bag_path: bag directory when recording; empty = bags/run_<UTC timestamp>.
    duration_s: stop after this much sim time (s); 0 = run until stopped.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

_ARGUMENTS = (
    ("case", "", str, "Case YAML file; empty uses the embedded paper case."),
    (
        "real_time_factor",
        "1.0",
        float,
        "Sim time per wall time (1.0 = wall clock, 0 = as fast as possible).",
    ),
    ("msg_config", "", str, "Telemetry config YAML; empty uses msg_configs/default.yaml."),
    ("publish_clock", "true", bool, "Publish the simulation time on /clock."),
    ("record", "false", bool, "Record every published message to a rosbag2 MCAP bag."),
    ("bag_path", "", str, "Bag directory when recording; empty = bags/run_<UTC timestamp>."),
    ("duration_s", "0.0", float, "Stop after this much sim time (s); 0 = until stopped."),
)


def generate_launch_description() -> LaunchDescription:
    """Declare the launch arguments and the ``drill_sim`` node."""
    declared = [
        DeclareLaunchArgument(name, default_value=default, description=description)
        for name, default, _, description in _ARGUMENTS
    ]
    parameters = {
        name: ParameterValue(LaunchConfiguration(name), value_type=kind)
        for name, _, kind, _ in _ARGUMENTS
    }
    return LaunchDescription(
        [
            *declared,
            Node(
                package="drill_sim_ros",
                executable="drill_sim_node",
                name="drill_sim",
                output="screen",
                emulate_tty=True,
                parameters=[parameters],
            ),
        ]
    )
