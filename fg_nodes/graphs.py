"""The node graphs that ``fg launch <name>`` and the Jazzy launch files start.

A graph is a function of its launch arguments (``name:=value`` strings)
returning a ``Graph``; ``fg_nodes/launch/<name>.launch.py`` turns the same
specs into ``launch_ros`` actions on a ROS 2 machine.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from fg_nodes.runtime.compose import Graph, NodeSpec


def talker_listener(args: Mapping[str, str]) -> Graph:
    """A talker and a listener; ``message:=text`` sets the talker's message."""
    params = {"message": args["message"]} if "message" in args else {}
    return Graph(
        "talker_listener",
        [NodeSpec("talker", parameters=[params] if params else []), NodeSpec("listener")],
        "two-node example",
    )


def toy_lockstep(args: Mapping[str, str]) -> Graph:
    """The toy lock-step plant and PD controller; ``ticks:=N`` sets the run length."""
    ticks = int(args.get("ticks", "200"))
    return Graph(
        "toy_lockstep",
        [NodeSpec("toy_plant", parameters=[{"ticks": ticks}]), NodeSpec("toy_controller")],
        "1-DOF mass and PD controller on two rates, in lock-step",
    )


def alignment(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """The thesis' force-guided alignment (section 5): plant and the five boards.

    Launch arguments: ``controller:=nac|accommodation`` (default nac), ``n:=1..6``
    (nominal-twist multiple, default 3: section 5.2), ``seed:=S`` (plant noise seed),
    ``bag_path:=DIR``, ``max_time:=SECONDS`` (simulated-time limit; 0 or absent: until
    shut down; the Jazzy launch file's default is 20),
    ``gui:=true`` (the host serves its GUI and the sequencer waits for Start on the page;
    ``gui_port:=N``, default 8765, 0 for a free port). Each node reads
    ``configs/thesis/alignment.yaml`` and then
    ``configs/thesis/alignment_<controller>.yaml`` (the thesis' laws on the fitted
    setup, docs/fidelity.md); ``overrides`` adds
    ``{node_name: {param: value}}`` last.
    """
    from fg_nodes.params.sequencer import ALIGNMENT_MULTIPLE, check_experiment
    from fg_nodes.paths import config_path

    controller = args.get("controller", "nac")
    try:
        n = int(args.get("n", str(ALIGNMENT_MULTIPLE)))
    except ValueError as exc:
        raise ValueError(f"n must be an integer, got {args['n']!r}") from exc
    reason = check_experiment(controller, n)
    if reason:
        raise ValueError(reason)
    files: list[str | Path | dict[str, Any]] = [
        config_path("thesis/alignment.yaml"),
        config_path(f"thesis/alignment_{controller}.yaml"),
    ]
    per_node: dict[str, dict[str, Any]] = {
        "plant": {"noise_seed": int(args.get("seed", "0"))},
        "sequencer": {"controller": controller, "nominal_twist_multiple": n},
        "host": {"controller": controller, "nominal_twist_multiple": n},
        # /parameter_events and /rosout carry no tick stamp and land at times set by
        # scheduling (the host's pushes, its log lines); leaving them out keeps two runs'
        # bags identical
        "recorder": {"exclude": ["/parameter_events", "/rosout"]},
    }
    if _flag(args, "gui"):
        # the page starts the run: the sequencer waits for ~/start, the plant runs on
        per_node["host"].update({"gui": True, "gui_port": int(args.get("gui_port", "8765"))})
        per_node["sequencer"]["autostart"] = False
    try:
        max_time = float(args.get("max_time", "0") or "0")
    except ValueError as exc:
        raise ValueError(f"max_time must be seconds, got {args['max_time']!r}") from exc
    if max_time > 0.0:
        per_node["plant"]["max_ticks"] = _ticks(float(args["max_time"]))
        # what the boards say while the graph shuts down after the last tick is not the run's
        per_node["recorder"]["end_time"] = float(args["max_time"])
    if "bag_path" in args:
        per_node["recorder"]["bag_path"] = args["bag_path"]
    for node, params in (overrides or {}).items():
        per_node.setdefault(node, {}).update(params)
    order = ["plant", "servo_board", "jr3_board", "sequencer", "host", "recorder"]
    return Graph(
        "alignment",
        [NodeSpec(name, parameters=[*files, per_node.get(name, {})]) for name in order],
        f"force-guided alignment with {controller}",
    )


def peg_insert(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """The second paper's insertion strategy on the AdeptOne: the alignment graph's plant
    and boards with the plant's ``slot`` environment (a rectangular peg on the fixture, a
    slot in front of it) and the sequence ``insert`` (fg_nodes.core.peg).

    Launch arguments: ``controller:=accommodation|nac`` (default accommodation),
    ``feel:=true|false`` (the strategy from the estimated contact state, or straight down
    the slot's axis; default true), ``offset:=M`` (the slot's mouth beside the peg's tip,
    across the axis, default 0.004), ``guess:=M`` (the robot's error on where the slot
    is, default 0.002),
    ``seed:=S``, ``max_time:=SECONDS`` (default 12), ``bag_path:=DIR``. The plant's
    contacts take a friction coefficient of 0.2 (a steel peg) and the estimator assumes
    it. ``overrides`` adds ``{node_name: {param: value}}`` last.
    """
    import math

    import yaml

    from fg_nodes.loaders import load_arm, load_plant_params
    from fg_nodes.paths import config_path

    try:
        offset = float(args.get("offset", "0.004"))
        guess = float(args.get("guess", "0.002"))
        max_time = float(args.get("max_time", "12") or "12")
    except ValueError as exc:
        raise ValueError(f"offset, guess and max_time must be numbers: {exc}") from exc
    p = load_plant_params()
    # the alignment graph's plant starts where configs/thesis/alignment.yaml puts it
    thesis = yaml.safe_load(config_path("thesis/alignment.yaml").read_text(encoding="utf-8"))
    q0 = thesis["plant"]["ros__parameters"]["initial_configuration"]
    arm = load_arm(p.urdf or None, joint3_position=p.joint3_position)
    fx, fy, fth = (float(c) for c in arm.fixture_pose(q0))
    px, py, axis = p.peg_pose
    c, s = math.cos(fth), math.sin(fth)
    tip = (fx + c * px - s * py, fy + s * px + c * py)
    alpha = fth + axis  # from tip to root: the slot's y axis, out of the slot
    inward = (-math.cos(alpha), -math.sin(alpha))
    across = (-inward[1], inward[0])
    gap = 0.01  # the tip's distance from the slot's mouth at the start, m
    mouth = (
        tip[0] + gap * inward[0] + offset * across[0],
        tip[1] + gap * inward[1] + offset * across[1],
    )
    sa = alpha - 0.5 * math.pi
    believed = (mouth[0] - guess * across[0], mouth[1] - guess * across[1])
    feel = _flag(args, "feel") if "feel" in args else True
    per_node: dict[str, dict[str, Any]] = {
        "plant": {
            "environment": "slot",
            "slot_pose": [mouth[0], mouth[1], sa],
            "contact_friction": 0.2,
            "max_ticks": _ticks(max_time),
        },
        "sequencer": {
            "sequence": "insert",
            "insert_slot_guess": [believed[0], believed[1], sa],
            "insert_peg_size": list(p.peg_size),
            "insert_peg_pose": list(p.peg_pose),
            "insert_slot_depth": p.slot_size[1],
            "insert_friction": 0.2,
            "insert_feel": feel,
        },
        "recorder": {
            "experiment": f"peg_insert feel {'on' if feel else 'off'}",
            "end_time": max_time,
        },
    }
    for node, params in (overrides or {}).items():
        per_node.setdefault(node, {}).update(params)
    picked = {k: v for k, v in args.items() if k in ("seed", "bag_path")}
    base = alignment({**picked, "controller": args.get("controller", "accommodation")}, per_node)
    return Graph("peg_insert", base.nodes, f"peg-in-slot insertion, feel {'on' if feel else 'off'}")


def _assemble(
    name: str,
    order: list[str],
    per_node: dict[str, dict[str, Any]],
    args: Mapping[str, str],
    overrides: Mapping[str, Mapping[str, Any]] | None,
    description: str,
) -> Graph:
    """A graph of the nodes ``order`` with their parameters ``per_node``, the recorder's
    ``bag_path`` from the launch arguments and ``overrides`` applied last."""
    if "bag_path" in args:
        per_node.setdefault("recorder", {})["bag_path"] = args["bag_path"]
    for node, params in (overrides or {}).items():
        per_node.setdefault(node, {}).update(params)
    return Graph(
        name,
        [NodeSpec(n, parameters=[per_node.get(n, {})]) for n in order],
        description,
    )


def ddc(args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None) -> Graph:
    """The mobile field robot holding a pose on oscillating ground (the mobile robot
    paper's Table 2): ``mobile_plant``, ``mobile_servo_board`` and the recorder.

    Launch arguments: ``freq:=HZ`` (base oscillation, default 1), ``ddc:=on|off``
    (default on), ``pitch:=DEG`` (the oscillation's amplitude, default 2), ``seed:=S``
    (the vehicle sensor's noise seed), ``bag_path:=DIR``, ``max_time:=SECONDS``
    (simulated-time limit; 0 or absent: until shut down). ``overrides`` adds
    ``{node_name: {param: value}}`` last.
    """
    import math

    mode = args.get("ddc", "on").strip().lower()
    if mode not in ("on", "off"):
        raise ValueError(f"ddc must be on or off, got {args['ddc']!r}")
    try:
        freq = float(args.get("freq", "1"))
        pitch = float(args.get("pitch", "2"))
        seed = int(args.get("seed", "0"))
        max_time = float(args.get("max_time", "0") or "0")
    except ValueError as exc:
        raise ValueError(
            f"freq, pitch, max_time must be numbers and seed an integer: {exc}"
        ) from exc
    if not (math.isfinite(freq) and freq > 0.0):
        raise ValueError(f"freq must be a positive number of Hz, got {args['freq']!r}")
    per_node: dict[str, dict[str, Any]] = {
        "mobile_plant": {
            "base_frequency": freq,
            "base_amplitude": math.radians(pitch),
            "sensor_seed": seed,
            # at least 20 substeps per base period, and never fewer than 10 per tick
            "substeps": max(10, math.ceil(20 * freq * 1e-3)),
        },
        "mobile_servo_board": {"ddc": mode == "on"},
        "recorder": {
            "experiment": f"ddc {mode} {freq:g} Hz",
            "exclude": ["/parameter_events", "/rosout"],
        },
    }
    if max_time > 0.0:
        per_node["mobile_plant"]["max_ticks"] = _ticks(max_time)
        per_node["recorder"]["end_time"] = max_time
    return _assemble(
        "ddc",
        ["mobile_plant", "mobile_servo_board", "recorder"],
        per_node,
        args,
        overrides,
        f"mobile robot on {freq:g} Hz base oscillation, DDC {mode}",
    )


def mobile_reach(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """The mobile field robot's arm reaching under the tip-over guard: ``mobile_plant``,
    ``mobile_servo_board`` (commanded), ``mobile_sequencer`` and the recorder, the ground
    at rest.

    Launch arguments: ``start:=A,B,C`` and ``target:=A,B,C`` (joint angles, rad; default
    upright (π/2, 0, 0) to stretched out (0, 0, 0)), ``duration:=S`` (the reach at full
    pace, default 2), ``guard:=true|false`` (default true), ``margin:=M`` (m, default
    0.05), ``ddc:=on|off`` (default off), ``robot:=FILE`` (the robot file of all three
    boards), ``bag_path:=DIR``, ``max_time:=SECONDS``. ``overrides`` adds
    ``{node_name: {param: value}}`` last.
    """
    import math

    def angles(name: str, default: list[float]) -> list[float]:
        if name not in args:
            return default
        try:
            out = [float(x) for x in args[name].split(",")]
        except ValueError as exc:
            raise ValueError(f"{name} must be three angles in rad, got {args[name]!r}") from exc
        if len(out) != 3 or not all(math.isfinite(x) for x in out):
            raise ValueError(f"{name} must be three finite angles in rad, got {args[name]!r}")
        return out

    start = angles("start", [math.pi / 2, 0.0, 0.0])
    target = angles("target", [0.0, 0.0, 0.0])
    mode = args.get("ddc", "off").strip().lower()
    if mode not in ("on", "off"):
        raise ValueError(f"ddc must be on or off, got {args['ddc']!r}")
    try:
        duration = float(args.get("duration", "2"))
        margin = float(args.get("margin", "0.05"))
        max_time = float(args.get("max_time", "0") or "0")
    except ValueError as exc:
        raise ValueError(f"duration, margin and max_time must be numbers: {exc}") from exc
    robot = {"robot": args["robot"]} if args.get("robot") else {}
    per_node: dict[str, dict[str, Any]] = {
        "mobile_plant": {**robot, "initial_joint_angles": start, "base_amplitude": 0.0},
        "mobile_servo_board": {**robot, "command_input": True, "set_point": start},
        "mobile_sequencer": {
            **robot,
            "motion": "reach",
            "start_angles": start,
            "target_angles": target,
            "motion_duration": duration,
            "motion_start": 0.0,
            "guard": _flag(args, "guard") if "guard" in args else True,
            "zmp_margin": margin,
            "ddc": mode == "on",
        },
        "recorder": {"exclude": ["/parameter_events", "/rosout"]},
    }
    if max_time > 0.0:
        per_node["mobile_plant"]["max_ticks"] = _ticks(max_time)
        per_node["recorder"]["end_time"] = max_time
    guarded = "guarded" if per_node["mobile_sequencer"]["guard"] else "unguarded"
    per_node["recorder"]["experiment"] = f"mobile_reach {guarded}"
    return _assemble(
        "mobile_reach",
        ["mobile_plant", "mobile_servo_board", "mobile_sequencer", "recorder"],
        per_node,
        args,
        overrides,
        f"mobile robot reach, {guarded}",
    )


def contact(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """The contact-state estimator on the contact rig (the mobile robot paper's Figs. 5–11):
    ``contact_rig``, ``contact_estimator`` and the recorder.

    Launch arguments: ``noise:=FRACTION`` (the reading's noise, a fraction of the
    sensor's limits, default 0.01), ``samples:=N`` (readings per state, default 100),
    ``seed:=S``, ``bag_path:=DIR``. The rig stops after its last reading. ``overrides``
    adds ``{node_name: {param: value}}`` last.
    """
    try:
        noise = float(args.get("noise", "0.01"))
        samples = int(args.get("samples", "100"))
        seed = int(args.get("seed", "0"))
    except ValueError as exc:
        raise ValueError(f"noise must be a number, samples and seed integers: {exc}") from exc
    per_node: dict[str, dict[str, Any]] = {
        "contact_rig": {"noise": noise, "samples": samples, "seed": seed},
        # the estimator's noise: the rig's, on the sensor's limits (200 N, 20 N·m)
        "contact_estimator": {
            "force_noise": max(noise * 200.0, 0.5),
            "moment_noise": max(noise * 20.0, 0.05),
        },
        "recorder": {
            "experiment": f"contact noise {noise:g}",
            "exclude": ["/parameter_events", "/rosout"],
        },
    }
    return _assemble(
        "contact",
        ["contact_rig", "contact_estimator", "recorder"],
        per_node,
        args,
        overrides,
        f"contact-state estimation at {100 * noise:g} % noise",
    )


def contact_insert(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """Insertion by feeling the way (the mobile robot paper's surrogate sensing):
    ``contact_rig`` (motion ``insert``), ``contact_estimator``, ``contact_sequencer`` and
    the recorder.

    Launch arguments: ``start:=X,Y,THETA`` (m, m, rad; default 0.008,0.02,0.03),
    ``guess:=X`` (the site's rough x, m, default 0.003), ``noise:=FRACTION`` (of the
    sensor's limits, default 0.01), ``feel:=true|false``, ``seed:=S``,
    ``max_time:=SECONDS`` (default 10), ``bag_path:=DIR``. ``overrides`` adds
    ``{node_name: {param: value}}`` last.
    """
    try:
        start = [float(x) for x in args.get("start", "0.008,0.02,0.03").split(",")]
        guess = float(args.get("guess", "0.003"))
        noise = float(args.get("noise", "0.01"))
        seed = int(args.get("seed", "0"))
        max_time = float(args.get("max_time", "10") or "10")
    except ValueError as exc:
        raise ValueError(f"start, guess, noise, max_time must be numbers: {exc}") from exc
    if len(start) != 3:
        raise ValueError(f"start must be X,Y,THETA, got {args['start']!r}")
    per_node: dict[str, dict[str, Any]] = {
        "contact_rig": {
            "motion": "insert",
            "start": start,
            "noise": noise,
            "seed": seed,
            "max_ticks": _ticks(max_time),
            "peer_nodes": ["/contact_sequencer"],
        },
        "contact_estimator": {
            "force_noise": max(noise * 200.0, 0.5),
            "moment_noise": max(noise * 20.0, 0.05),
        },
        "contact_sequencer": {
            "site_guess": guess,
            "feel": _flag(args, "feel") if "feel" in args else True,
        },
        "recorder": {
            "experiment": "contact_insert",
            "exclude": ["/parameter_events", "/rosout"],
            "end_time": max_time,
        },
    }
    return _assemble(
        "contact_insert",
        ["contact_rig", "contact_estimator", "contact_sequencer", "recorder"],
        per_node,
        args,
        overrides,
        "insertion by feeling the way",
    )


def cooperative(
    args: Mapping[str, str], overrides: Mapping[str, Mapping[str, Any]] | None = None
) -> Graph:
    """Two mobile robots inserting a truss segment into a slanted stage (the mobile robot
    paper's Figs. 12–16): in ``/robot_a`` the master's ``mobile_plant``,
    ``mobile_servo_board`` and ``coop_sequencer``, in ``/robot_b`` the slave's
    ``mobile_plant`` and ``mobile_servo_board`` (hybrid: the vertical force its share of
    the segment's weight), the ``truss_stage`` and the recorder.

    Launch arguments: ``ddc:=on|off`` (the servo law both robots are commanded with,
    default on), ``feel:=true|false`` (the plan's surrogate sensing, default true),
    ``task:=FILE`` (default configs/mobile/cooperative.yaml), ``max_time:=SECONDS``
    (default 16), ``bag_path:=DIR``. ``overrides`` adds ``{node_name: {param: value}}``
    last (the names ``robot_a/mobile_plant`` ... for the namespaced nodes).
    """
    from fg_nodes.loaders import load_cooperative_setup
    from fg_nodes.paths import config_path

    mode = args.get("ddc", "on").strip().lower()
    if mode not in ("on", "off"):
        raise ValueError(f"ddc must be on or off, got {args['ddc']!r}")
    try:
        max_time = float(args.get("max_time", "16") or "16")
    except ValueError as exc:
        raise ValueError(f"max_time must be a number of seconds: {exc}") from exc
    task = str(args.get("task") or config_path("mobile/cooperative.yaml"))
    su = load_cooperative_setup(task)
    (_, theta_a), (_, theta_b) = su.start_angles()
    ticks = _ticks(max_time)
    on = mode == "on"
    plant = {"robot": task, "base_amplitude": 0.0, "tip_wrench_input": True, "max_ticks": ticks}
    servo = {"robot": task, "wrench_input": True, "command_input": True, "ddc": on}
    per_node: dict[str, dict[str, Any]] = {
        "robot_a/mobile_plant": {
            **plant,
            "initial_joint_angles": [float(x) for x in theta_a],
            "peer_nodes": ["/robot_a/mobile_servo_board"],
        },
        "robot_a/mobile_servo_board": {
            **servo,
            "set_point": [float(x) for x in theta_a],
            "peer_nodes": ["/robot_a/mobile_plant"],
        },
        "robot_b/mobile_plant": {
            **plant,
            "publish_clock": False,
            "initial_joint_angles": [float(x) for x in theta_b],
            "peer_nodes": ["/robot_b/mobile_servo_board"],
        },
        "robot_b/mobile_servo_board": {
            **servo,
            "set_point": [float(x) for x in theta_b],
            "force_axes": [0.0, 1.0, 0.0],
            "force_setpoint": [float(x) for x in su.slave_force()],
            "peer_nodes": ["/robot_b/mobile_plant"],
        },
        "truss_stage": {"task": task},
        "robot_a/coop_sequencer": {
            "task": task,
            "ddc": on,
            "feel": _flag(args, "feel") if "feel" in args else True,
        },
        "recorder": {
            "experiment": f"cooperative ddc {mode}",
            "exclude": ["/parameter_events", "/rosout"],
            "end_time": max_time,
        },
    }
    if "bag_path" in args:
        per_node["recorder"]["bag_path"] = args["bag_path"]
    for node, params in (overrides or {}).items():
        per_node.setdefault(node, {}).update(params)
    nodes = []
    for key, params in per_node.items():
        ns, _, name = key.rpartition("/")
        nodes.append(NodeSpec(name, namespace=ns or None, parameters=[params]))
    return Graph("cooperative", nodes, f"cooperative truss insertion, DDC {mode}")


def with_fault_relay(
    graph: Graph,
    consumer: str,
    topic: str,
    message_type: str,
    **fault: Any,
) -> Graph:
    """``graph`` with the ``fault_relay`` board between ``topic`` and the node named
    ``consumer``: the consumer reads ``<topic>/faulty``, which the relay publishes with
    the link faults ``fault`` (its parameters: ``drop``, ``delay``, ``fault_start``,
    ``fault_end``, ``seed``). The relay is named ``fault_relay`` (ValueError if the graph
    has no such consumer)."""
    if not any(s.node_name == consumer for s in graph.nodes):
        raise ValueError(f"graph {graph.name} has no node {consumer!r} to put a fault before")
    faulty = f"{topic}/faulty"
    nodes = [
        dataclasses.replace(s, remappings=[*s.remappings, (topic, faulty)])
        if s.node_name == consumer
        else s
        for s in graph.nodes
    ]
    relay = NodeSpec(
        "fault_relay",
        parameters=[{"message_type": message_type, "input": topic, "output": faulty, **fault}],
    )
    recorders = [i for i, s in enumerate(nodes) if s.executable == "recorder"]
    nodes.insert(recorders[0] if recorders else len(nodes), relay)
    return dataclasses.replace(graph, nodes=nodes)


def _flag(args: Mapping[str, str], name: str) -> bool:
    """A true/false launch argument (ValueError names anything else)."""
    text = args.get(name, "false").strip().lower()
    if text not in ("true", "false"):
        raise ValueError(f"{name} must be true or false, got {args[name]!r}")
    return text == "true"


def _ticks(seconds: float, tick_period: float = 0.001) -> int:
    return int(round(seconds / tick_period))


GRAPHS: dict[str, Callable[[Mapping[str, str]], Graph]] = {
    "alignment": alignment,
    "contact": contact,
    "contact_insert": contact_insert,
    "cooperative": cooperative,
    "ddc": ddc,
    "mobile_reach": mobile_reach,
    "peg_insert": peg_insert,
    "talker_listener": talker_listener,
    "toy_lockstep": toy_lockstep,
}


#: the launch arguments each graph reads
GRAPH_ARGS: dict[str, tuple[str, ...]] = {
    "alignment": ("controller", "n", "seed", "bag_path", "max_time", "gui", "gui_port"),
    "contact": ("noise", "samples", "seed", "bag_path"),
    "contact_insert": ("start", "guess", "noise", "feel", "seed", "max_time", "bag_path"),
    "cooperative": ("ddc", "feel", "task", "max_time", "bag_path"),
    "ddc": ("freq", "ddc", "pitch", "seed", "bag_path", "max_time"),
    "mobile_reach": (
        "start",
        "target",
        "duration",
        "guard",
        "margin",
        "ddc",
        "robot",
        "bag_path",
        "max_time",
    ),
    "peg_insert": ("controller", "feel", "offset", "guess", "seed", "max_time", "bag_path"),
    "talker_listener": ("message",),
    "toy_lockstep": ("ticks",),
}


def unknown_launch_args(name: str, args: Mapping[str, str]) -> list[str]:
    """One warning per launch argument graph ``name`` does not read, with the closest known."""
    from fg_nodes.runtime.names import did_you_mean

    known = GRAPH_ARGS.get(name.removesuffix(".launch.py"), ())
    return [
        f"launch argument {arg!r} is not one of {name}'s ({', '.join(known)}): ignored"
        + did_you_mean(arg, known)
        for arg in args
        if arg not in known
    ]


#: the boards that own a graph's time and stop at ``max_ticks``
TIME_OWNERS = ("plant", "mobile_plant", "contact_rig")


def _param(spec: NodeSpec, name: str) -> Any:
    """The last value ``spec``'s parameter dicts give ``name`` (None: none)."""
    values = [p[name] for p in spec.parameters if isinstance(p, dict) and name in p]
    return values[-1] if values else None


def ending(specs: Sequence[NodeSpec]) -> list[NodeSpec]:
    """The specs of a launch of processes that ends when its run is over.

    When the recorder has an ``end_time`` and the boards that own time a ``max_ticks``,
    those boards run ``OVERRUN_TICKS`` past it (nothing after ``end_time`` is recorded)
    and the recorder gets ``exit_when_complete``: once every topic is recorded through
    the end it closes the bag and its process finishes cleanly, which ends the launch.
    The launch starts every process at once, so the time owners also get ``start_after``
    naming the recorder: their first tick waits for its subscriptions, and the bag holds
    the run from its start however long the recorder takes to come up. Other graphs run
    until they are stopped."""
    from fg_nodes.experiment import with_overrun

    specs = list(specs)
    recorders = [
        s for s in specs if s.executable == "recorder" and (_param(s, "end_time") or 0) > 0
    ]
    owners = [s for s in specs if s.executable in TIME_OWNERS and (_param(s, "max_ticks") or 0) > 0]
    if not recorders or not owners:
        return specs
    from fg_nodes.runtime.names import fully_qualified_node_name

    names = [fully_qualified_node_name(r.namespace or "/", r.node_name) for r in recorders]
    out = []
    for s in specs:
        if s in owners:
            s = with_overrun(s)
            s = dataclasses.replace(s, parameters=[*s.parameters, {"start_after": names}])
        elif s in recorders:
            s = dataclasses.replace(s, parameters=[*s.parameters, {"exit_when_complete": True}])
        out.append(s)
    return out


def launch_actions(graph: Graph) -> list[Any]:
    """The graph as ``launch_ros.actions.Node`` actions (for the Jazzy launch files).

    As ``fg launch --processes``: a node process that finishes cleanly (exit 0: the
    recorder once its bag is complete, :func:`ending`) shuts the launch down with a reason naming it
    (``launch.actions.Shutdown``): the run is over. One that dies does not: launch
    logs "process has died [pid, exit code]" and the other boards notice the loss,
    command zero torque and report it (docs/graph.md, Node loss).
    """
    from launch.actions import Shutdown
    from launch_ros.actions import Node as LaunchNode

    def on_exit(spec: NodeSpec) -> Callable[[Any, Any], list[Any] | None]:
        def handler(event: Any, context: Any) -> list[Any] | None:
            if getattr(event, "returncode", None) == 0:
                return [Shutdown(reason=f"node {spec.node_name} ({spec.executable}) finished")]
            return None

        return handler

    return [
        LaunchNode(
            package="fg_nodes",
            executable=spec.executable,
            name=spec.name,
            namespace=spec.namespace,
            parameters=[p if isinstance(p, dict) else str(p) for p in spec.parameters],
            remappings=list(spec.remappings),
            arguments=list(spec.arguments),
            output="screen",
            on_exit=on_exit(spec),
        )
        for spec in ending(graph.nodes)
    ]


def get_graph(name: str, args: Mapping[str, str]) -> Graph:
    """The graph ``name`` for launch arguments ``args``; KeyError lists the known graphs."""
    key = name.removesuffix(".launch.py")
    if key not in GRAPHS:
        raise KeyError(f"no graph {name!r}; available: {', '.join(sorted(GRAPHS))}")
    return GRAPHS[key](args)
