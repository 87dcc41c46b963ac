"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes peg_insert.launch.py feel:=false``.

The second paper's insertion strategy on the AdeptOne: the alignment graph's plant and
boards with the plant's slot environment (a rectangular peg on the fixture, a slot in
front of it) and the sequence ``insert``, with the parameters ``fg launch peg_insert``
uses (``fg_nodes.graphs.peg_insert``). Arguments: controller (accommodation | nac),
feel (true | false), offset (m), guess (m), seed, max_time (s), bag_path.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {
    "controller": "accommodation",
    "feel": "true",
    "offset": "0.004",
    "guess": "0.002",
    "seed": "0",
    "max_time": "12",
    "bag_path": "",
}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    if not args["bag_path"]:
        del args["bag_path"]
    return launch_actions(get_graph("peg_insert", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
