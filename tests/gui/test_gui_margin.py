"""The GUI's pure parts: reading a typed value, the stability margin against the sequencer's
own check, the hub between the threads, and the server's refusals."""

from __future__ import annotations

import asyncio
import socket
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fg_nodes.core.sequence import StrategyRejectedError
from fg_nodes.gui.hub import Hub
from fg_nodes.gui.margin import parse_text, stability_margin
from fg_nodes.gui.server import GuiError, GuiServer, is_loopback, make_app
from fg_nodes.loaders import load_arm
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.runtime.schema import board_schema

SEQ = board_schema("sequencer").params


@pytest.mark.parametrize(
    ("name", "text", "value"),
    [
        ("b_des", "[40, 40, 0.4]", [40.0, 40.0, 0.4]),  # YAML alone refuses the mixed list
        ("g_v", "35", 35.0),  # a double field: 35 means 35.0
        ("nominal_twist_multiple", "4", 4),
        ("sequence", "1.0", "1.0"),  # a string field takes the text as typed
        ("allow_unstable_gains", "true", True),
        ("g_v", "fast", "fast"),  # left for the board to refuse, naming the rule
    ],
)
def test_a_typed_value_is_read_as_its_field_means_it(name: str, text: str, value: Any) -> None:
    got = parse_text(SEQ[name], text)
    assert got == value and type(got) is type(value)


def test_the_margin_is_the_sequencers_verdict_and_numbers() -> None:
    current = board_schema("sequencer").defaults()
    m = stability_margin(current, {})
    assert m["ok"] and m["reason"] == ""
    p = SequencerParams.from_values(current)
    J = load_arm().jacobian(np.asarray(p.joint_configuration))
    report = p.stability_report(J)
    assert [c["name"] for c in m["checks"]] == [c.name for c in report.checks]
    assert [c["value"] for c in m["checks"]] == pytest.approx([c.value for c in report.checks])
    assert m["max_scale"] == pytest.approx(report.max_scale())
    # past the largest factor on A: the sequencer would refuse it, and so does the margin
    k = 1.3 * report.max_scale()
    A = [k * a for a in current["accommodation_matrix"]]
    over = stability_margin(current, {"accommodation_matrix": str(A)})
    with pytest.raises(StrategyRejectedError) as exc:
        SequencerParams.from_values({**current, "accommodation_matrix": A}).strategy_check(J)
    assert not over["ok"] and over["reason"] == str(exc.value)
    assert [c["name"] for c in over["checks"] if not c["passed"]]


@pytest.mark.parametrize(
    ("edits", "needle"),
    [
        ({"accommodation_matrix": "[1, 0, 0, 0, -1, 0, 0, 0, 1]"}, "test 3"),
        ({"g_v": "fast"}, "g_v"),
        ({"b_des": "[1, 2]"}, "b_des"),
        ({"no_such": "1"}, "no parameter 'no_such'"),
        ({"controller": "pid"}, "controller"),
    ],
)
def test_a_refused_set_names_the_parameter_or_test(edits: dict[str, str], needle: str) -> None:
    m = stability_margin(board_schema("sequencer").defaults(), edits)
    assert not m["ok"] and needle in m["reason"], m["reason"]


def test_the_hub_folds_events_and_hands_them_to_each_page() -> None:
    hub = Hub()

    async def run() -> list[Any]:
        q = hub.subscribe(asyncio.get_running_loop())
        hub.publish({"type": "board", "node": "/sequencer", "present": True})
        hub.publish({"type": "param", "node": "/sequencer", "name": "g_v", "value": 2.0})
        hub.publish(
            {"type": "samples", "series": "joints", "labels": ["a"], "t": [1.0], "v": [[3.0]]}
        )
        got = [await asyncio.wait_for(q.get(), 5) for _ in range(3)]
        hub.unsubscribe(q)
        return got

    got = asyncio.run(run())
    assert [e["type"] for e in got] == ["board", "param", "samples"]
    snap = hub.snapshot()
    assert snap["boards"]["/sequencer"] == {"values": {"g_v": 2.0}, "present": True}
    assert snap["series"]["joints"] == {"labels": ["a"], "t": [1.0], "v": [[3.0]]}
    assert snap["sim_time"] == 1.0 and hub.subscriber_count == 0
    assert hub.values("/sequencer") == {"g_v": 2.0}


def test_loopback_addresses() -> None:
    assert is_loopback("127.0.0.1") and is_loopback("127.3.0.1") and is_loopback("::1")
    assert is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("10.0.0.2") and not is_loopback("x")


def test_a_busy_port_is_refused_naming_the_parameter() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        with pytest.raises(
            GuiError, match=rf"gui_address/gui_port: cannot listen on 127.0.0.1:{port}"
        ):
            GuiServer(make_app(Hub(), Path(".")), "127.0.0.1", port)
