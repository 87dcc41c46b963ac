"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes cooperative.launch.py ddc:=off``.

Two mobile robots inserting a truss segment into a slanted stage (the mobile robot
paper's Figs. 12-16): in ``/robot_a`` the master's mobile_plant, mobile_servo_board and
coop_sequencer, in ``/robot_b`` the slave's mobile_plant and mobile_servo_board (force
control of its share of the weight), the truss_stage and the recorder, with the
parameters ``fg launch cooperative`` uses (``fg_nodes.graphs.cooperative``). Arguments:
ddc (on | off), feel (true | false), task (the task file), max_time (s), bag_path.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {"ddc": "on", "feel": "true", "task": "", "max_time": "16", "bag_path": ""}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    for k in ("task", "bag_path"):
        if not args[k]:
            del args[k]
    return launch_actions(get_graph("cooperative", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
