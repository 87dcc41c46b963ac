"""The node executables of fg_nodes: what ``ros2 run fg_nodes <name>`` and ``fg run <name>`` start.

Each entry names the ``main(args)`` entry point and the node class (for
composing several nodes in one process). This module imports nothing, so
``setup.py`` can read it without the package's dependencies.
"""

from __future__ import annotations

#: executable name -> (entry point "module:function", node class "module:Class")
EXECUTABLES: dict[str, tuple[str, str]] = {
    "plant": ("fg_nodes.boards.plant:main", "fg_nodes.boards.plant:PlantNode"),
    "servo_board": ("fg_nodes.boards.servo_board:main", "fg_nodes.boards.servo_board:ServoBoard"),
    "jr3_board": ("fg_nodes.boards.jr3_board:main", "fg_nodes.boards.jr3_board:Jr3Board"),
    "sequencer": ("fg_nodes.boards.sequencer:main", "fg_nodes.boards.sequencer:Sequencer"),
    "host": ("fg_nodes.boards.host:main", "fg_nodes.boards.host:Host"),
    "recorder": ("fg_nodes.boards.recorder:main", "fg_nodes.boards.recorder:Recorder"),
    "contact_estimator": (
        "fg_nodes.boards.contact_estimator:main",
        "fg_nodes.boards.contact_estimator:ContactEstimator",
    ),
    "contact_rig": (
        "fg_nodes.boards.contact_rig:main",
        "fg_nodes.boards.contact_rig:ContactRig",
    ),
    "contact_sequencer": (
        "fg_nodes.boards.contact_sequencer:main",
        "fg_nodes.boards.contact_sequencer:ContactSequencer",
    ),
    "coop_sequencer": (
        "fg_nodes.boards.coop_sequencer:main",
        "fg_nodes.boards.coop_sequencer:CoopSequencer",
    ),
    "truss_stage": (
        "fg_nodes.boards.truss_stage:main",
        "fg_nodes.boards.truss_stage:TrussStage",
    ),
    "fault_relay": (
        "fg_nodes.boards.fault_relay:main",
        "fg_nodes.boards.fault_relay:FaultRelay",
    ),
    "mobile_plant": (
        "fg_nodes.boards.mobile_plant:main",
        "fg_nodes.boards.mobile_plant:MobilePlantNode",
    ),
    "mobile_sequencer": (
        "fg_nodes.boards.mobile_sequencer:main",
        "fg_nodes.boards.mobile_sequencer:MobileSequencer",
    ),
    "mobile_servo_board": (
        "fg_nodes.boards.mobile_servo_board:main",
        "fg_nodes.boards.mobile_servo_board:MobileServoBoard",
    ),
    "talker": ("fg_nodes.examples.talker:main", "fg_nodes.examples.talker:Talker"),
    "listener": ("fg_nodes.examples.listener:main", "fg_nodes.examples.listener:Listener"),
    "toy_plant": (
        "fg_nodes.examples.toy_lockstep:main_plant",
        "fg_nodes.examples.toy_lockstep:ToyPlant",
    ),
    "toy_controller": (
        "fg_nodes.examples.toy_lockstep:main_controller",
        "fg_nodes.examples.toy_lockstep:ToyController",
    ),
}


def console_scripts() -> list[str]:
    """``name = module:function`` lines for setuptools' console_scripts."""
    return [f"{name} = {entry}" for name, (entry, _cls) in sorted(EXECUTABLES.items())]
