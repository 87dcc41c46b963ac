"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes talker_listener.launch.py message:=hi``.

It starts the same nodes with the same parameters as ``fg launch talker_listener``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {"message": LaunchConfiguration("message").perform(context)}
    return launch_actions(get_graph("talker_listener", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument("message", default_value="hello"), OpaqueFunction(function=_nodes)]
    )
