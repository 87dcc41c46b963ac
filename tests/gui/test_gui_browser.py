"""The host's GUI in a real browser: Playwright driving Debian's Chromium, headless.

Each test acts on the page as a person would (types in a field, presses a button) and
checks what the page shows and what the node holds. A screenshot of the page during the
run is saved as a test artifact (``FG_TEST_ARTIFACTS``, default ``test-artifacts/``).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.gui.conftest import GuiGraph

CHROMIUM = os.environ.get("FG_CHROMIUM", shutil.which("chromium") or "/usr/bin/chromium")
#: CI sets FG_REQUIRE_BROWSER=1: a missing Chromium fails the tests instead of skipping them
REQUIRED = os.environ.get("FG_REQUIRE_BROWSER", "").strip() not in ("", "0")
pytestmark = pytest.mark.skipif(
    not Path(CHROMIUM).exists() and not REQUIRED,
    reason=f"no Chromium at {CHROMIUM} (Debian's package chromium; .ci/run installs it)",
)
#: Chromium as a root process in a container, with nothing reaching beyond loopback
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
#: ms; generous, the machines are shared and often busy
TIMEOUT = 240_000


def artifacts() -> Path:
    d = Path(os.environ.get("FG_TEST_ARTIFACTS", "test-artifacts"))
    d.mkdir(parents=True, exist_ok=True)
    return d


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()


def _open(browser: Any, graph: GuiGraph) -> Any:
    pg = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.set_default_timeout(TIMEOUT)
    pg.errors = errors
    pg.goto(graph.url)
    pg.wait_for_selector("#conn.ok")
    # every board's parameters are in
    pg.wait_for_selector('#tabs button[data-node="/recorder"]:not(.absent)')
    pg.click('#tabs button[data-node="/sequencer"]')
    pg.wait_for_selector('input[data-node="/sequencer"][data-name="b_des"]')
    return pg


@pytest.fixture
def page(browser: Any, gui_graph: GuiGraph) -> Iterator[Any]:
    """The page of the module's graph (the arm moved by earlier tests)."""
    pg = _open(browser, gui_graph)
    yield pg
    pg.close()
    assert not pg.errors, pg.errors


@pytest.fixture
def fresh_page(browser: Any, tmp_path: Path) -> Iterator[Any]:
    """The page of a graph of its own: the arm at the thesis' start pose."""
    graph = GuiGraph(tmp_path)
    try:
        pg = _open(browser, graph)
        yield pg
        pg.close()
        assert not pg.errors, pg.errors
    finally:
        graph.stop()


def _field(pg: Any, node: str, name: str) -> Any:
    return pg.locator(f'[data-node="{node}"][data-name="{name}"]')


def test_a_gain_changed_on_the_page_changes_the_nodes_parameter(
    page: Any, gui_graph: GuiGraph
) -> None:
    f = _field(page, "/sequencer", "b_des")
    f.fill("[36, 36, 0.36]")
    f.press("Enter")
    row = "document.querySelector('[data-row=\"/sequencer:b_des\"]')"
    field = 'document.querySelector(\'[data-node="/sequencer"][data-name="b_des"]\')'
    page.wait_for_function(
        f"() => !{row}.classList.contains('refused') && !{field}.classList.contains('dirty')"
    )
    # the node's value, as its own parameter event reported it to the host
    end_values = gui_graph.get("/api/state")["boards"]["/sequencer"]["values"]
    assert end_values["b_des"] == [36.0, 36.0, 0.36]
    assert f.input_value().replace(" ", "") == "[36,36,0.36]"


def test_an_a_the_check_refuses_shows_the_reason_and_the_field_reverts(
    page: Any, gui_graph: GuiGraph
) -> None:
    f = _field(page, "/sequencer", "accommodation_matrix")
    before = f.input_value()
    f.fill("[0.001, 0, 0, 0, -0.001, 0, 0, 0, 0.01]")  # not positive definite
    # the margin is recomputed as the user types, before anything is sent
    page.wait_for_function(
        "() => document.querySelector('#margin-verdict').textContent.includes('test 3')"
    )
    assert "refused" in page.text_content("#margin-verdict")
    f.press("Enter")
    reason = page.locator('[data-msg-for="/sequencer:accommodation_matrix"]')
    reason.wait_for()
    page.wait_for_function(
        "() => document.querySelector('[data-msg-for=\"/sequencer:accommodation_matrix\"]')"
        ".textContent.includes('test 3')"
    )
    assert f.input_value() == before
    values = gui_graph.get("/api/state")["boards"]["/sequencer"]["values"]
    assert values["accommodation_matrix"][4] > 0  # the node kept its A
    page.wait_for_function(
        "() => document.querySelector('#margin-verdict').textContent.startsWith('accepted')"
    )


def test_abort_a_run_from_the_page(page: Any) -> None:
    page.click("#btn-start")
    page.wait_for_function("() => document.querySelector('#seq-state').textContent === 'align'")
    page.click("#btn-pause")
    page.wait_for_function("() => document.querySelector('#seq-state').textContent === 'paused'")
    page.click("#btn-abort")
    page.wait_for_function("() => document.querySelector('#seq-outcome').textContent === 'aborted'")
    assert "aborted" in page.text_content("#seq-message")


@pytest.mark.slow
def test_start_the_alignment_and_watch_it_converge(fresh_page: Any) -> None:
    page = fresh_page
    t0 = float(page.get_attribute("#plot-joints", "data-tmax") or "0")
    page.click("#btn-start")
    page.wait_for_function(
        f"() => parseFloat(document.querySelector('#plot-joints').dataset.tmax) > {t0 + 0.5}"
    )
    page.wait_for_function(
        "() => document.querySelector('#seq-outcome').textContent === 'converged'"
    )
    assert "fixel forces" in page.text_content("#seq-reason")  # completion, not a step by hand
    assert int(page.get_attribute("#plot-fixels", "data-points") or "0") > 10
    page.screenshot(path=str(artifacts() / "gui_converged.png"), full_page=True)
