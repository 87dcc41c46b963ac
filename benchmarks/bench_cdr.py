"""Print µs per CDR serialize/deserialize for JointState and WrenchStamped: fg_msgs_py vs rosbags.

Run: ``python benchmarks/bench_cdr.py [--number N]``. Figures only; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import timeit
from collections.abc import Callable

import numpy as np
from rosbags.typesys import Stores, get_typestore

import fg_msgs_py
from fg_msgs_py.geometry_msgs import Vector3, Wrench, WrenchStamped
from fg_msgs_py.sensor_msgs import JointState
from fg_msgs_py.std_msgs import Header


def _per_call_us(fn: Callable[[], object], number: int, repeat: int = 5) -> float:
    """Best-of-``repeat`` time of one call, µs."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print a table; returns the exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--number", type=int, default=20000, help="calls per timing run")
    ns = ap.parse_args(argv)
    ts = get_typestore(Stores.ROS2_JAZZY)
    header = Header(frame_id="base_link")
    ours = {
        "sensor_msgs/msg/JointState": JointState(
            header=header,
            name=["j1", "j2", "j4"],
            position=[0.1, -0.2, 0.3],
            velocity=[0.0, 0.5, -0.5],
            effort=[1.0, 2.0, 3.0],
        ),
        "geometry_msgs/msg/WrenchStamped": WrenchStamped(
            header=Header(frame_id="jr3"),
            wrench=Wrench(force=Vector3(x=1.5, y=-3.0), torque=Vector3(z=0.25)),
        ),
    }
    print(f"{'type':34s} {'impl':9s} {'ser µs':>8s} {'des µs':>8s}")
    for name, msg in ours.items():
        data = fg_msgs_py.serialize(msg)
        theirs = ts.deserialize_cdr(data, name)
        assert bytes(ts.serialize_cdr(theirs, name)) == data
        cls = type(msg)
        rows = {
            "fg_msgs": (
                _per_call_us(lambda m=msg: fg_msgs_py.serialize(m), ns.number),
                _per_call_us(lambda c=cls, d=data: fg_msgs_py.deserialize(d, c), ns.number),
            ),
            "rosbags": (
                _per_call_us(lambda t=theirs, n=name: ts.serialize_cdr(t, n), ns.number),
                _per_call_us(lambda n=name, d=data: ts.deserialize_cdr(d, n), ns.number),
            ),
        }
        for impl, (ser, des) in rows.items():
            print(f"{name:34s} {impl:9s} {ser:8.2f} {des:8.2f}")
    # numpy input path (construction from arrays + serialize), as the boards publish
    q = np.array([0.1, -0.2, 0.3])

    def build_and_serialize() -> bytes:
        return fg_msgs_py.serialize(
            JointState(header=header, name=["j1", "j2", "j4"], position=q, velocity=q, effort=q)
        )

    print(
        f"JointState from numpy + serialize: {_per_call_us(build_and_serialize, ns.number):.2f} µs"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
