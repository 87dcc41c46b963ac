"""The two-node example in one process: live tuning with ``fg param`` via parameter services."""

from __future__ import annotations

import ast
import inspect
from collections.abc import Iterator
from pathlib import Path

import pytest

import fg_nodes.examples.listener as listener_mod
import fg_nodes.examples.talker as talker_mod
from fg_nodes.cli import main as fg_main
from fg_nodes.examples.listener import Listener
from fg_nodes.examples.talker import Talker
from fg_nodes.runtime import context as ctxmod
from fg_nodes.runtime.executors import SingleThreadedExecutor


@pytest.fixture
def graph() -> Iterator[tuple[Talker, Listener, SingleThreadedExecutor]]:
    ctx = ctxmod.init(backend="inproc")
    talker = Talker(cli_args=["--ros-args", "-p", "period:=0.01"])
    listener = Listener()
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(talker)
    ex.add_node(listener)
    yield talker, listener, ex
    ctxmod.shutdown()


def test_fg_param_changes_the_running_talker(
    graph: tuple[Talker, Listener, SingleThreadedExecutor], capsys: pytest.CaptureFixture[str]
) -> None:
    _talker, listener, ex = graph
    assert ex.spin_until(lambda: len(listener.heard) >= 2, timeout_sec=5)
    assert listener.heard[0] == "hello 1"
    assert fg_main(["param", "set", "/talker", "message", "tuned"]) == 0
    assert "Set parameter successful" in capsys.readouterr().out
    n = len(listener.heard)
    assert ex.spin_until(lambda: len(listener.heard) >= n + 2, timeout_sec=5)
    assert listener.heard[-1].startswith("tuned ")

    # a rejected value prints the node's reason and changes nothing
    assert fg_main(["param", "set", "/talker", "message", "'  '"]) == 1
    assert "message must not be empty" in capsys.readouterr().err
    assert fg_main(["param", "set", "/talker", "period", "1"]) == 1
    assert "Wrong parameter type" in capsys.readouterr().err
    assert fg_main(["param", "get", "/talker", "message"]) == 0
    assert capsys.readouterr().out.strip() == "String value is: tuned"

    assert fg_main(["param", "list"]) == 0
    out = capsys.readouterr().out
    assert "/talker:\n  message\n  period\n  start_type_description_service\n  use_sim_time" in out
    assert "/listener:" in out
    assert fg_main(["param", "--timeout", "0.1", "get", "/nobody", "x"]) == 1
    assert "Node not found" in capsys.readouterr().err


def test_fg_param_dump_and_load(
    graph: tuple[Talker, Listener, SingleThreadedExecutor],
    capsys: pytest.CaptureFixture[str],
    tmp_path: object,
) -> None:
    from pathlib import Path

    out = Path(str(tmp_path)) / "talker.yaml"
    assert fg_main(["param", "dump", "/talker", "-o", str(out)]) == 0
    text = out.read_text()
    assert "/talker:" in text and "ros__parameters:" in text and "period: 0.01" in text
    out.write_text(text.replace("message: hello", "message: loaded"))
    assert fg_main(["param", "load", "/talker", str(out)]) == 0
    talker = graph[0]
    assert talker.get_parameter("message").value == "loaded"
    # the dump holds the read-only start_type_description_service: unchanged, it is skipped
    assert "start_type_description_service: true" in text
    assert "start_type_description_service skipped" in capsys.readouterr().out
    # changed, the node refuses it by name
    out.write_text(
        text.replace(
            "start_type_description_service: true", "start_type_description_service: false"
        )
    )
    assert fg_main(["param", "load", "/talker", str(out)]) == 1
    assert "start_type_description_service failed" in capsys.readouterr().err


@pytest.mark.parametrize("module", [talker_mod, listener_mod])
def test_node_files_have_no_backend_checks(module: object) -> None:
    """The same node file runs under rclpy: it imports only the seam and message modules."""
    tree = ast.parse(inspect.getsource(module))  # type: ignore[arg-type]
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module)
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    allowed_prefixes = (
        "fg_nodes.runtime",
        "fg_msgs_py",
        "__future__",
        "typing",
        "math",
        "collections",
    )
    assert all(m.startswith(allowed_prefixes) for m in imported), imported
    src = inspect.getsource(module)  # type: ignore[arg-type]
    for word in ("inproc", "rclpy", "backend", "cyclonedds"):
        assert word not in src


def test_fg_help_and_every_verb_help(capsys: pytest.CaptureFixture[str]) -> None:
    from fg_nodes.cli import VERBS

    assert fg_main(["--help"]) == 0
    text = capsys.readouterr().out
    for verb in VERBS:
        assert verb in text
    for verb in ("run", "launch", "param", "topic", "node"):
        with pytest.raises(SystemExit) as exc:
            rc = fg_main([verb, "--help"])
            raise SystemExit(rc)
        assert exc.value.code == 0
        assert "usage" in capsys.readouterr().out.lower()
    assert fg_main(["nonsense"]) == 2


def test_fg_launch_toy_graph_until_idle(capsys: pytest.CaptureFixture[str]) -> None:
    assert fg_main(["launch", "toy_lockstep", "ticks:=50", "--until-idle"]) == 0
    assert fg_main(["launch", "nope"]) == 2
    assert "available" in capsys.readouterr().err


def test_fg_topic_and_node_verbs_in_process(
    graph: tuple[Talker, Listener, SingleThreadedExecutor], capsys: pytest.CaptureFixture[str]
) -> None:
    assert fg_main(["topic", "list", "-t"]) == 0
    out = capsys.readouterr().out
    assert "/chatter [std_msgs/msg/String]" in out and "/parameter_events" in out
    assert fg_main(["topic", "echo", "/chatter", "--once", "--timeout", "5"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("data: hello ") and out.endswith("\n---\n"), out  # YAML, as ros2
    assert fg_main(["topic", "echo", "/chatter", "std_msgs/msg/String", "-n", "2"]) == 0
    assert capsys.readouterr().out.count("\n---\n") == 2
    assert fg_main(["topic", "hz", "/chatter", "--window", "0.3"]) == 0
    rate = float(capsys.readouterr().out.split("average rate:")[1].split()[0])
    assert 10 < rate < 200  # the talker runs at period 0.01 s (loose: wall-clock timing)
    assert fg_main(["topic", "echo", "/nothing", "--once", "--timeout", "0.5"]) == 1
    err = capsys.readouterr().err
    assert "WARNING: topic [/nothing] does not appear to be published yet" in err
    assert fg_main(["topic", "echo", "/chatter", "no_such/msg/Type"]) == 2
    assert "no_such" in capsys.readouterr().err
    assert fg_main(["service", "list", "-t"]) == 0
    out = capsys.readouterr().out
    assert "/talker/get_parameters [rcl_interfaces/srv/GetParameters]" in out
    assert "_fg_service" not in out  # the verb's own node is left out
    assert fg_main(["service", "type", "/talker/list_parameters"]) == 0
    assert capsys.readouterr().out == "rcl_interfaces/srv/ListParameters\n"
    call = ["service", "call", "/talker/get_parameters", "rcl_interfaces/srv/GetParameters"]
    assert fg_main([*call, "{names: [period]}", "--timeout", "10"]) == 0
    out = capsys.readouterr().out
    assert "requester: making request:" in out and "double_value=0.01" in out, out
    assert fg_main([*call, "{nmes: [period]}"]) == 2
    assert "nmes: no such field (fields: names)" in capsys.readouterr().err
    assert fg_main(["service", "call", "/x", "std_msgs/msg/String"]) == 2
    assert fg_main(["service", "call", "/nowhere", "std_srvs/srv/Trigger", "--timeout", "0.3"]) == 1
    assert "waiting for service" in capsys.readouterr().out
    assert fg_main(["node", "list"]) == 0
    assert capsys.readouterr().out.split() == ["/listener", "/talker"]
    assert fg_main(["node", "info", "/talker"]) == 0
    info = capsys.readouterr().out
    assert "/chatter: std_msgs/msg/String" in info and "/talker/set_parameters" in info


def test_fg_bench_lists_and_rejects(capsys: pytest.CaptureFixture[str]) -> None:
    assert fg_main(["bench", "--list"]) == 0
    names = capsys.readouterr().out.split()
    assert "runtime" in names and "plant" in names
    assert fg_main(["bench", "nonexistent"]) == 2


def test_fg_bench_results_judges_the_goals_from_the_figures(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from fg_nodes.cli import bench

    benches = tmp_path / "benchmarks"
    benches.mkdir()
    (benches / "bench_fake.py").write_text(
        "from fg_nodes.cli.bench import record_figure\n"
        "record_figure('inproc_alignment_ticks_s', 250.0, 'ticks/s', [240.0, 250.0, 260.0])\n"
        "record_figure('recording_cost_pct', 7.5, '%')\n"
        "print('fake figures printed')\n"
    )
    monkeypatch.setattr(bench, "benchmarks_dir", lambda: benches)
    out = tmp_path / "RESULTS.md"
    assert fg_main(["bench", "--results", str(out)]) == 0
    text = out.read_text()
    rows = {line.split("|")[1].strip(): line for line in text.splitlines() if line.count("|") == 4}
    inproc = next(v for k, v in rows.items() if k.startswith("in-process alignment graph"))
    assert "250.00 ticks/s" in inproc and "| not met |" in inproc
    recording = next(v for k, v in rows.items() if k.startswith("recording costs"))
    assert "7.50 %" in recording and "| met |" in recording
    dds = next(v for k, v in rows.items() if k.startswith("six dds processes"))
    assert "not measured" in dds
    assert "fake figures printed" in text and "machine:" in text
    assert not (tmp_path / "RESULTS.figures.jsonl").exists()
    capsys.readouterr()
