"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes contact.launch.py noise:=0.01``.

Contact-state estimation of a held object at its insertion site (the mobile robot paper's
Figs. 5-11): contact_rig, contact_estimator and recorder with the parameters
``fg launch contact`` and ``fg experiment contact`` use (``fg_nodes.graphs.contact``).
Arguments: noise (a fraction of the sensor's limits, default 0.01), samples (readings per
state, default 100), seed, bag_path.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {"noise": "0.01", "samples": "100", "seed": "0", "bag_path": ""}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    if not args["bag_path"]:
        del args["bag_path"]
    return launch_actions(get_graph("contact", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
