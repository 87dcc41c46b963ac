"""The host's GUI server on the in-process alignment graph: what the page is sent and what
its requests do (parameter sets through the boards' services, Trigger calls, the margin)."""

from __future__ import annotations

import itertools
import time
import urllib.error
import urllib.request
from typing import Any

import pytest

from tests.gui.conftest import GuiGraph, Page, sequencer_state

BOARDS = ["/plant", "/servo_board", "/jr3_board", "/sequencer", "/recorder", "/host"]


def _page(g: GuiGraph) -> Page:
    """A page connected once every board is in the graph with its parameters read."""
    page = Page(g.url)
    for node in BOARDS:
        page.wait_for(lambda e, n=node: page.present(n) and bool(page.values(n)), timeout=120)
    return page


def test_the_page_its_assets_and_every_boards_parameters(gui_graph: GuiGraph) -> None:
    with urllib.request.urlopen(gui_graph.url, timeout=30) as r:
        assert "<title>fg_nodes host</title>" in r.read().decode()
    for asset in ("app.js", "plot.js", "style.css"):
        with urllib.request.urlopen(gui_graph.url + "static/" + asset, timeout=30) as r:
            assert r.status == 200
    page = _page(gui_graph)
    snap = gui_graph.get("/api/state")
    assert sorted(snap["boards"]) == sorted(BOARDS)
    assert all(b["present"] for b in snap["boards"].values())
    seq = {s["name"]: s for s in snap["specs"]["sequencer"]}
    assert seq["b_des"]["units"] and seq["b_des"]["description"]
    assert seq["controller"]["choices"] == ["nac", "accommodation"]
    # the host's experiment parameters carry the sequencer's specs
    host = {s["name"]: s for s in snap["specs"]["host"]}
    assert host["g_v"] == seq["g_v"]
    assert snap["boards"]["/sequencer"]["values"]["controller"] == "nac"
    assert "alignment" in snap["sequences"]
    assert "/sequencer/pause" in snap["services"] and "/jr3_board/calibrate" in snap["services"]
    page.close()


def test_a_set_reaches_the_sequencer_and_a_refusal_names_the_rule(gui_graph: GuiGraph) -> None:
    page = _page(gui_graph)
    r = page.request("set", node="/sequencer", name="b_des", text="[40, 40, 0.4]")
    assert r["ok"], r
    # the node's own parameter event: its value, as ros2 param get would show it
    ev = page.wait_for(lambda e: e.get("type") == "param" and e.get("name") == "b_des")
    assert ev["node"] == "/sequencer" and ev["value"] == [40.0, 40.0, 0.4]
    before = page.values("/sequencer")["accommodation_matrix"]
    r = page.request(
        "set",
        node="/sequencer",
        name="accommodation_matrix",
        text="[0.001, 0, 0, 0, -0.001, 0, 0, 0, 0.01]",
    )
    assert not r["ok"] and "test 3" in r["reason"], r
    assert r["value"] == before  # the page's field returns to the value in force
    r = page.request("set", node="/sequencer", name="g_v", text="fast")
    assert not r["ok"] and "g_v" in r["reason"]
    r = page.request("set", node="/servo_board", name="no_such_gain", text="1.0")
    assert not r["ok"] and "no_such_gain" in r["reason"]
    r = page.request("set", node="/elsewhere", name="x", text="1")
    assert not r["ok"] and "not one of the GUI's boards" in r["reason"]
    page.close()


def test_the_margin_is_the_sequencers_check_and_sends_nothing(gui_graph: GuiGraph) -> None:
    page = _page(gui_graph)
    ok = page.request("check", edits={})["margin"]
    assert ok["ok"] and ok["controller"] == "nac"
    names = [c["name"] for c in ok["checks"]]
    assert "G_tau[q1,q1]" in names and all(c["passed"] for c in ok["checks"])
    scale = ok["max_scale"]
    assert scale > 0.0
    A = page.values("/sequencer")["accommodation_matrix"]
    k = 1.5 * scale  # past the largest factor on A the limits allow
    over = page.request("check", edits={"accommodation_matrix": str([k * a for a in A])})["margin"]
    assert not over["ok"] and "limit" in over["reason"], over
    assert any(not c["passed"] for c in over["checks"])
    at = page.request("check", edits={"accommodation_matrix": str([0.9 * scale * a for a in A])})
    assert at["margin"]["ok"], at
    # nothing was sent: the sequencer's A is what it was
    values = gui_graph.get("/api/state")["boards"]["/sequencer"]["values"]
    assert values["accommodation_matrix"] == A
    page.close()


def test_start_pause_abort_from_the_page(gui_graph: GuiGraph) -> None:
    page = _page(gui_graph)
    r = page.request("call", service="/sequencer/start")
    assert r["ok"], r
    page.wait_for(sequencer_state("align"), timeout=180)
    r = page.request("call", service="/sequencer/pause")
    assert r["ok"] and "holding" in r["message"]
    page.wait_for(sequencer_state("paused"), timeout=60)
    r = page.request("call", service="/sequencer/abort")
    assert r["ok"], r
    page.wait_for(sequencer_state("aborted"), timeout=60)
    r = page.request("call", service="/sequencer/abort")
    assert not r["ok"] and "cannot abort" in r["message"]
    r = page.request("call", service="/rosout/anything")
    assert not r["ok"] and "not a service the GUI calls" in r["message"]
    # the live plots came too, decimated to gui_plot_rate per simulated second
    ev = page.wait_for(lambda e: e.get("type") == "samples" and e["series"] == "joints")
    t = ev["t"]
    assert len(ev["v"][0]) == 3
    assert all(b - a >= 1 / 50 - 1e-9 for a, b in itertools.pairwise(t))
    page.close()


def test_a_page_of_another_site_is_refused(gui_graph: GuiGraph) -> None:
    from websockets.exceptions import InvalidStatus

    with pytest.raises(InvalidStatus):
        Page(gui_graph.url, origin="http://example.com")
    Page(gui_graph.url, origin=gui_graph.url.rstrip("/")).close()


def test_recorded_bags_are_listed_and_plotted(gui_graph: GuiGraph) -> None:
    listing = gui_graph.get("/api/bags")
    assert [b["path"] for b in listing["bags"]] == ["run"]
    # the bag being written, read as far as it goes: once its first chunk is on disk
    end = time.monotonic() + 120
    bag = gui_graph.get("/api/bag?path=run")
    while not bag["series"] and time.monotonic() < end:
        time.sleep(0.2)
        bag = gui_graph.get("/api/bag?path=run")
    assert set(bag["series"]) >= {"joints", "wrench"}
    assert len(bag["series"]["joints"]["t"]) > 10
    for bad in ("../..", "nothing"):
        with pytest.raises(urllib.error.HTTPError) as exc:
            gui_graph.get(f"/api/bag?path={bad}")
        body: Any = exc.value.read().decode()
        assert exc.value.code == 404 and "error" in body
