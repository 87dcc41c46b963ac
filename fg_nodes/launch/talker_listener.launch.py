"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes talker_listener.launch.py message:=hi``.

It starts the same nodes with the same parameters as ``fg launch talker_listener``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from fg_nodes.graphs import get_graph


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {"message": LaunchConfiguration("message").perform(context)}
    graph = get_graph("talker_listener", args)
    return [
        Node(
            package="fg_nodes",
            executable=spec.executable,
            name=spec.name,
            namespace=spec.namespace,
            parameters=[p if isinstance(p, dict) else str(p) for p in spec.parameters],
            remappings=list(spec.remappings),
            arguments=list(spec.arguments),
        )
        for spec in graph.nodes
    ]


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument("message", default_value="hello"), OpaqueFunction(function=_nodes)]
    )
