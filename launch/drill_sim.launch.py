"""Start the virtual rig: ``ros2 launch drill_sim_ros drill_sim.launch.py case:=my_case.yaml``.

Every node parameter is a launch argument of the same name, with the node's default and
description: both come from the one parameter table, :mod:`drill_sim_ros.ros.parameters` (see
``docs/node.md``). ``rpm`` and ``wob_n`` default to '' — the case's ``operation.rpm`` /
``operation.wob_n``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from drill_sim_ros.ros.parameters import (
    EXECUTABLE,
    NODE_NAME,
    PARAMETERS,
    launch_default,
    launch_parameters,
)


def _node(context: object) -> list[Node]:
    """The ``drill_sim`` node with the launch arguments as typed parameters (an argument left
    '' where the default is the case's is not passed)."""
    texts = {p.name: LaunchConfiguration(p.name).perform(context) for p in PARAMETERS}
    return [
        Node(
            package="drill_sim_ros",
            executable=EXECUTABLE,
            name=NODE_NAME,
            output="screen",
            emulate_tty=True,
            parameters=[launch_parameters(texts)],
        )
    ]


def generate_launch_description() -> LaunchDescription:
    """Declare one launch argument per node parameter, then the ``drill_sim`` node."""
    declared = [
        DeclareLaunchArgument(p.name, default_value=launch_default(p), description=p.description)
        for p in PARAMETERS
    ]
    return LaunchDescription([*declared, OpaqueFunction(function=_node)])
