"""The alignment graph on the real rclpy records what the inproc graph records.

* In one process (``fg experiment alignment --backend rclpy``: every board an
  rclpy node of one context, on rclpy's executor), the bag holds the inproc
  bag's messages byte for byte at the same log times, except ``/tf``: the rclpy
  wheels bring no ``tf2_msgs``, so the plant does not publish it there.
* One process per board on rclpy, started as ``ros2 launch`` would: the same.
* A mixed graph, host, sequencer and servo board on rclpy (Fast DDS) and the
  plant, JR3 board and recorder on the dds backend (Cyclone DDS): topics cross
  the vendors both ways and the bag is the inproc bag, ``/tf`` included. The
  services (parameters, triggers) stay within a vendor, as they do in ROS 2.
The runs are short (0.5 s of simulated time: the tare, the approach); the full
run to convergence is the same code for longer.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import pytest

from fg_nodes.experiment import run_alignment

SIM_S = 0.5


@pytest.fixture(scope="module")
def inproc_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The reference: the same run on the inproc backend, in this process."""
    bag = tmp_path_factory.mktemp("inproc") / "bag"
    run_alignment("nac", bag_path=bag, max_time_s=SIM_S)
    return bag


@pytest.mark.slow
def test_one_rclpy_process_records_the_inproc_bag(
    tier: ModuleType, rclpy_env: dict[str, str], inproc_bag: Path, tmp_path: Path
) -> None:
    bag = tmp_path / "rclpy"
    args = ["experiment", "alignment", "--backend", "rclpy", "--max-time", str(SIM_S)]
    res = tier.fg(*args, "--bag", str(bag), "--no-plots", "--quiet", env=rclpy_env, timeout=600)
    assert res.returncode in (0, 1), res.stdout[-2000:] + res.stderr[-3000:]  # 1: not converged
    assert f"simulated {SIM_S:.3f} s" in res.stdout, res.stdout
    tier.assert_same_messages(bag, inproc_bag, absent=("/tf",))


@pytest.mark.slow
def test_rclpy_processes_record_the_inproc_bag(
    tier: ModuleType, rclpy_env: dict[str, str], inproc_bag: Path, tmp_path: Path
) -> None:
    bag = tmp_path / "rclpy_processes"
    args = ["experiment", "alignment", "--processes", "--backend", "rclpy"]
    res = tier.fg(
        *args,
        "--max-time",
        str(SIM_S),
        "--bag",
        str(bag),
        "--no-plots",
        "--quiet",
        env=rclpy_env,
        timeout=600,
    )
    assert res.returncode in (0, 1), res.stdout[-2000:] + res.stderr[-3000:]
    tier.assert_same_messages(bag, inproc_bag, absent=("/tf",))


@pytest.mark.slow
def test_mixed_rclpy_and_dds_graph_records_the_inproc_bag(
    tier: ModuleType,
    rclpy_env: dict[str, str],
    inproc_bag: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The watching node runs here, on dds: it sets the plant's and the recorder's ends."""
    pytest.importorskip("cyclonedds")
    monkeypatch.setenv("PYTHONUNBUFFERED", "1")
    bag = tmp_path / "mixed"
    on_rclpy = {"host": "rclpy", "sequencer": "rclpy", "servo_board": "rclpy"}
    result = run_alignment(
        "nac",
        bag_path=bag,
        max_time_s=SIM_S,
        processes=True,
        backend="dds",
        backends=on_rclpy,
    )
    assert result.sim_time_s == pytest.approx(SIM_S)
    logs = bag.parent / f"{bag.name}_logs"
    for node in ("plant", "servo_board", "jr3_board", "sequencer", "host", "recorder"):
        backend = on_rclpy.get(node, "dds")
        log = (logs / f"{node}.log").read_text()
        assert f"on the {backend} backend" in log, (node, log[-1000:])
    tier.assert_same_messages(bag, inproc_bag)
