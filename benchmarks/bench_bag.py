"""Bag write/read speed for JointState-sized messages (prints messages/s and MB/s).

Usage: ``python benchmarks/bench_bag.py [--messages N] [--compression none|zstd|lz4]``

Payloads are real CDR of a three-joint ``sensor_msgs/msg/JointState`` made
once with rosbags' typestore (≈ 150 bytes); the timings cover only the bag
layer: ``BagWriter.write`` (with its periodic flushes and metadata.yaml
rewrites at the default 1 s of log time at 1 kHz) and ``BagReader`` iteration,
plus rosbags' reader on the same bag for comparison.  MB = 10^6 bytes of
message payload.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_typestore

from fg_nodes.bag import BagReader, BagWriter

JS = "sensor_msgs/msg/JointState"
JS_DEF = (
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
    "float64[] effort\n"
)


def _payload() -> bytes:
    ts = get_typestore(Stores.ROS2_JAZZY)
    t = ts.types
    msg = t[JS](
        header=t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=2), frame_id="base_link"
        ),
        name=["j1", "j2", "j4"],
        position=np.array([0.1, -0.2, 0.3]),
        velocity=np.array([0.0, 0.5, -0.5]),
        effort=np.array([1.0, 2.0, 3.0]),
    )
    return bytes(ts.serialize_cdr(msg, JS))


def _rate(n: int, nbytes: int, seconds: float) -> str:
    return f"{n / seconds:12,.0f} msg/s  {nbytes / seconds / 1e6:8.1f} MB/s  ({seconds:.3f} s)"


def main() -> None:
    """Run the benchmark and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--messages", type=int, default=200_000)
    parser.add_argument("--compression", default="none", choices=["none", "zstd", "lz4"])
    args = parser.parse_args()
    n = args.messages
    data = _payload()
    comp = None if args.compression == "none" else args.compression
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bench"
        t0 = time.perf_counter()
        with BagWriter(bag, compression=comp) as w:
            w.add_topic("/fg/joint_states", JS, JS_DEF)
            for i in range(n):
                w.write("/fg/joint_states", data, 1_000_000 * i)  # 1 kHz of log time
        t_write = time.perf_counter() - t0
        size = (bag / "bench_0.mcap").stat().st_size

        t0 = time.perf_counter()
        count = sum(len(m.data) for m in BagReader(bag))
        t_read = time.perf_counter() - t0
        assert count == n * len(data)

        t0 = time.perf_counter()
        with RosbagsReader(bag) as r:
            got = sum(1 for _ in r.messages())
        t_rosbags = time.perf_counter() - t0
        assert got == n

    total = n * len(data)
    print(f"bag layer, {n} JointState messages of {len(data)} B, compression {args.compression}")
    print(f"  file size        {size / 1e6:8.2f} MB")
    print(f"  write (BagWriter)   {_rate(n, total, t_write)}")
    print(f"  read  (BagReader)   {_rate(n, total, t_read)}")
    print(f"  read  (rosbags)     {_rate(n, total, t_rosbags)}")


if __name__ == "__main__":
    main()
