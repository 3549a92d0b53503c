"""Start the virtual rig: ``ros2 launch drill_sim_ros drill_sim.launch.py case:=my_case.yaml``.

Launch arguments:
    case: path of a case YAML file; empty (default) uses the embedded paper case.
    real_time_factor: sim time per wall time; 1.0 = wall clock, 0 = as fast as possible.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description() -> LaunchDescription:
    """Declare the launch arguments and the ``drill_sim`` node."""
    case = LaunchConfiguration("case")
    real_time_factor = LaunchConfiguration("real_time_factor")
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "case",
                default_value="",
                description="Case YAML file; empty uses the embedded paper case.",
            ),
            DeclareLaunchArgument(
                "real_time_factor",
                default_value="1.0",
                description="Sim time per wall time (1.0 = wall clock, 0 = as fast as possible).",
            ),
            Node(
                package="drill_sim_ros",
                executable="drill_sim_node",
                name="drill_sim",
                output="screen",
                emulate_tty=True,
                parameters=[
                    {
                        "case": ParameterValue(case, value_type=str),
                        "real_time_factor": ParameterValue(real_time_factor, value_type=float),
                    }
                ],
            ),
        ]
    )
