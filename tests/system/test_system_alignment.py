"""The alignment end to end on inproc: convergence, NAC vs accommodation, determinism, kill."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fg_nodes.bag import BagReader, reindex
from fg_nodes.experiment import ExperimentResult, run_alignment

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]


def _flushed(bag: Path) -> int:
    """Messages the bag's metadata.yaml says are on disk (0 while it is missing or rewritten)."""
    from fg_nodes.bag.metadata import load_metadata

    try:
        return load_metadata(bag).message_count
    except Exception:
        return 0


def _messages(bag: Path) -> list[tuple[str, int, bytes]]:
    return [(m[0], m[2], bytes(m[3])) for m in BagReader(bag)]


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, ExperimentResult]:
    out = {}
    for controller in ("nac", "accommodation"):
        bag = tmp_path_factory.mktemp(controller) / "bag"
        out[controller] = run_alignment(controller, bag_path=bag, max_time_s=20.0)
    return out


@pytest.mark.parametrize(
    "controller",
    [
        "nac",
        pytest.param(
            "accommodation",
            marks=pytest.mark.xfail(
                strict=True,
                reason="measured on the fitted setup (n = 3): on fixel 1 the contact moment"
                " cancels joint 4's command, the fixture turns clockwise, fixel 2 lands first"
                " and the arm comes to rest on fixels 1, 2 inside the joints' breakaway;"
                " docs/fidelity.md P2",
            ),
        ),
    ],
)
def test_converges_from_the_default_misalignment(
    runs: dict[str, ExperimentResult], controller: str
) -> None:
    r = runs[controller]
    assert r.status is not None, "no sequencer status recorded"
    assert r.status.outcome == "converged", r.status.values
    topics = BagReader(r.bag_path).topics()
    for t in ("/joint_states", "/jr3/wrench", "/sequencer/status", "/plant/true_wrench"):
        assert t in topics and topics[t].message_count > 0, t
        assert topics[t].msgdef


def test_nac_final_interaction_forces_lower_than_accommodation(
    runs: dict[str, ExperimentResult],
) -> None:
    """The issue's comparison: final interaction forces (|(f_x, f_y)| at the end of each run)."""
    import math

    from fg_nodes.analysis import compute_metrics, load_run

    nac = compute_metrics(load_run(runs["nac"].bag_path))
    acc = compute_metrics(load_run(runs["accommodation"].bag_path))
    assert nac.final_fx is not None and nac.final_fy is not None
    assert acc.final_fx is not None and acc.final_fy is not None
    f_nac = math.hypot(nac.final_fx, nac.final_fy)
    f_acc = math.hypot(acc.final_fx, acc.final_fy)
    print(
        f"final interaction force NAC / accommodation = {f_nac / f_acc:.3f}"
        f" ({f_nac:.2f} N / {f_acc:.2f} N; peaks {nac.peak_force} N / {acc.peak_force} N)"
    )
    assert f_nac < f_acc


def test_two_runs_give_identical_bags(tmp_path: Path, runs: dict[str, ExperimentResult]) -> None:
    """The same run with the callbacks in another order records the same messages at the
    same log times; the latched, unstamped /robot_description is logged at the sim time
    it was received, which the order decides, so only its content is compared."""
    again = run_alignment("nac", bag_path=tmp_path / "bag", max_time_s=20.0, shuffle_seed=7)
    got, ref = _messages(again.bag_path), _messages(runs["nac"].bag_path)

    def latched(ms: list[tuple[str, int, bytes]]) -> list[bytes]:
        return [b for t, _, b in ms if t == "/robot_description"]

    assert latched(got) == latched(ref) and len(latched(ref)) == 1
    assert [m for m in got if m[0] != "/robot_description"] == [
        m for m in ref if m[0] != "/robot_description"
    ]


def test_killing_the_graph_leaves_a_readable_bag(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fg_nodes",
            "experiment",
            "alignment",
            "--quiet",
            "--no-plots",
            "--bag",
            str(bag),
            "--max-time",
            "20",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    # kill once the bag has been flushed with something in it (how long that takes in
    # wall time depends on the machine's load)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and _flushed(bag) <= 100:
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert (bag / "metadata.yaml").is_file()
    reindex(bag)
    msgs = _messages(bag)
    assert len(msgs) > 100
    stamps = [t for topic, t, _ in msgs if topic == "/joint_states"]
    assert stamps == sorted(stamps) and stamps
