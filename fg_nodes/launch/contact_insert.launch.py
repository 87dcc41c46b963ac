"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes contact_insert.launch.py guess:=0.003``.

Insertion of a held object by feeling its way (the mobile robot paper's surrogate
sensing): contact_rig (motion insert), contact_estimator, contact_sequencer and recorder
with the parameters ``fg launch contact_insert`` uses (``fg_nodes.graphs.contact_insert``).
Arguments: start (X,Y,THETA in m, m, rad), guess (the site's rough x, m), noise (a
fraction of the sensor's limits), feel (true | false), seed, max_time (s), bag_path.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {
    "start": "0.008,0.02,0.03",
    "guess": "0.003",
    "noise": "0.01",
    "feel": "true",
    "seed": "0",
    "max_time": "10",
    "bag_path": "",
}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    if not args["bag_path"]:
        del args["bag_path"]
    return launch_actions(get_graph("contact_insert", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
