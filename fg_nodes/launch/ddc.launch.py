"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes ddc.launch.py freq:=1 ddc:=on``.

The mobile field robot holding its pose on oscillating ground (the mobile robot paper's
Table 2): mobile_plant, mobile_servo_board and recorder with the parameters
``fg launch ddc`` and ``fg experiment ddc`` use (``fg_nodes.graphs.ddc``).
Arguments: freq (Hz, default 1), ddc (on | off), pitch (deg, default 2), seed, bag_path,
max_time (simulated seconds, default 6; 0: until Ctrl-C).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {
    "freq": "1",
    "ddc": "on",
    "pitch": "2",
    "seed": "0",
    "bag_path": "",
    "max_time": "6.0",
}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    if not args["bag_path"]:
        del args["bag_path"]
    return launch_actions(get_graph("ddc", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
