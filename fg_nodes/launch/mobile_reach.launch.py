"""ROS 2 Jazzy launch file: ``ros2 launch fg_nodes mobile_reach.launch.py guard:=true``.

The mobile field robot's arm reaching under the tip-over guard: mobile_plant,
mobile_servo_board, mobile_sequencer and recorder with the parameters
``fg launch mobile_reach`` uses (``fg_nodes.graphs.mobile_reach``).
Arguments: start and target (three joint angles in rad, comma-separated), duration (s),
guard (true | false), margin (m), ddc (on | off), robot (robot file), bag_path, max_time
(simulated seconds, default 3; 0: until Ctrl-C).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration

from fg_nodes.graphs import get_graph, launch_actions

_ARGS = {
    "start": "1.5707963267948966,0,0",
    "target": "0,0,0",
    "duration": "2",
    "guard": "true",
    "margin": "0.05",
    "ddc": "off",
    "robot": "",
    "bag_path": "",
    "max_time": "3.0",
}


def _nodes(context):  # type: ignore[no-untyped-def]
    args = {k: LaunchConfiguration(k).perform(context) for k in _ARGS}
    for optional in ("robot", "bag_path"):
        if not args[optional]:
            del args[optional]
    return launch_actions(get_graph("mobile_reach", args))


def generate_launch_description():  # type: ignore[no-untyped-def]
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in _ARGS.items()]
        + [OpaqueFunction(function=_nodes)]
    )
