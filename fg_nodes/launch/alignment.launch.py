"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes alignment.launch.py controller:=nac``.

The thesis' force-guided alignment: plant, servo_board, jr3_board, sequencer,
host and recorder with the parameters ``fg launch alignment`` and
``fg experiment alignment`` use (``fg_nodes.graphs.alignment``).
Arguments: controller (nac | accommodation), n (1..6, default 3), seed, bag_path, max_time
(simulated seconds, default 20; 0: until Ctrl-C), gui (true: the host serves its GUI and
the sequence waits for Start on the page; with gui:=true max_time defaults to 0), gui_port.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {
    "controller": "nac",
    "n": "3",
    "seed": "0",
    "bag_path": "",
    "max_time": "",
    "gui": "false",
    "gui_port": "8765",
}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    if not args["bag_path"]:
        del args["bag_path"]
    if not args["max_time"]:
        args["max_time"] = "0" if args["gui"].lower() == "true" else "20.0"
    return launch_actions(get_graph("alignment", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
