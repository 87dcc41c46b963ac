"""A recorder that runs out of space for real: its process may not write files larger
than a few kB (``RLIMIT_FSIZE``, so ``write`` fails with ``EFBIG`` as on a full disk).
The first failed write stops the recording with an error naming the bag, the graph goes
on, and what reached the disk is recovered whole by ``fg bag reindex``: the messages of
the unlimited run, up to the last complete chunk."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from fg_nodes.bag import BagReader, reindex
from fg_nodes.cli import main as fg_main

LIMIT = 16_384
TICKS = 600
CHILD = """
import json, resource, signal, sys
limit = int(sys.argv[2])
if limit:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a failed write, not a killed process
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
from fg_nodes.boards.recorder import Recorder
from fg_nodes.examples.toy_lockstep import ToyController, ToyPlant
from fg_nodes.runtime import SingleThreadedExecutor
from fg_nodes.runtime.context import create_context
ctx = create_context([])
args = ["--ros-args", "-p", "bag_path:=" + sys.argv[1], "-p", "flush_period:=0.01",
        "-p", "reorder_window:=0.0", "-p", "topics:=[/toy/state, /toy/force]"]
rec = Recorder(context=ctx, cli_args=args)
plant = ToyPlant(context=ctx, cli_args=["--ros-args", "-p", "ticks:=" + sys.argv[3]])
ex = SingleThreadedExecutor(context=ctx)
for n in (rec, plant, ToyController(context=ctx)):
    ex.add_node(n)
ex.spin_until_idle()
stats = {"ticks": plant.sync.ticks_fired, "written": rec.stats.written,
         "write_errors": rec.stats.write_errors, "open": rec.is_open}
ctx.shutdown()
print(json.dumps(stats))
"""


def record(bag: Path, limit: int) -> tuple[dict[str, int], str]:
    res = subprocess.run(
        [sys.executable, "-c", CHILD, str(bag), str(limit), str(TICKS)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1]), res.stderr


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE and EFBIG as on Linux")
def test_a_full_disk_stops_the_recording_and_keeps_what_was_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    full, _ = record(tmp_path / "unlimited", 0)
    assert full["write_errors"] == 0 and full["ticks"] > TICKS
    reference = [(m.topic, m.log_time_ns, m.data) for m in BagReader(tmp_path / "unlimited")]

    bag = tmp_path / "limited"
    stats, log = record(bag, LIMIT)
    # the graph ran to its end; the recording stopped at the first failed write, said so
    assert stats["ticks"] == full["ticks"] and stats["write_errors"] == 1 and not stats["open"]
    assert f"cannot write to {bag}" in log and "recording stopped" in log
    mcap = bag / f"{bag.name}_0.mcap"
    assert 0 < mcap.stat().st_size <= LIMIT
    # fg bag info says what is readable; reindex recovers every whole chunk
    assert fg_main(["bag", "info", str(bag)]) != 0
    said = capsys.readouterr()
    assert "fg bag reindex" in said.err and "--recover" in said.err
    recovered = reindex(bag).metadata.message_count
    got = [(m.topic, m.log_time_ns, m.data) for m in BagReader(bag)]
    assert 0 < recovered == len(got) < len(reference)
    assert got == reference[:recovered]
