"""The friction-rejection push (thesis 3.4, 4.2, Fig. 7-9) on the plant's joint 1.

What is asserted comes out of the plant's stick/slip friction and the laws: at rest the
accommodation loop adds G_v G_A τ_e to the push, so the arm breaks away at 1/(1 + G_v G_A)
of the open-loop force; NAC's model velocity integrates the push, so it moves at a
fraction of that, the smaller the slower the push rises.
"""

from __future__ import annotations

import io
import math
from contextlib import redirect_stdout
from pathlib import Path

import pytest

import fg_msgs_py
from fg_nodes.analysis import load_run
from fg_nodes.bag import BagReader
from fg_nodes.cli.experiment import main as experiment_main
from fg_nodes.core.rigs import Joint1Law, RigError, push_breakaway
from fg_nodes.loaders import build_plant
from fg_nodes.push import PUSH_TOPICS, STABLE_PRODUCT, _params, law, write_push_bag


@pytest.fixture(scope="module")
def forces() -> dict[str, float]:
    out = {}
    for kind in ("off", "accommodation", "nac"):
        plant = build_plant(_params())
        run = push_breakaway(plant, law(kind, plant.arm), rate=2.0, peak=30.0)
        assert run.breakaway_force is not None, f"{kind}: the arm never moved"
        out[kind] = run.breakaway_force
    return out


def test_open_loop_breaks_away_at_the_static_friction(forces: dict[str, float]) -> None:
    p = _params()
    plant = build_plant(p)
    col = plant.arm.jacobian(plant.encoder_angles())[:2, 0]
    lever = math.hypot(col[0], col[1])  # the push is along ∂x/∂q1, so τ_e1 = lever · F
    assert forces["off"] * lever == pytest.approx(p.friction_static[0], rel=0.1)


def test_accommodation_halves_the_breakaway_force_as_in_fig_8(forces: dict[str, float]) -> None:
    """F3: 'the force at which the robot started moving was about half of the open-loop force'."""
    ratio = forces["accommodation"] / forces["off"]
    assert ratio == pytest.approx(1.0 / (1.0 + STABLE_PRODUCT), abs=0.05)


def test_nac_moves_at_a_fraction_of_accommodations_force(forces: dict[str, float]) -> None:
    assert forces["nac"] < 0.35 * forces["accommodation"]


def test_a_slower_push_makes_nac_more_sensitive() -> None:
    fast, slow = (
        push_breakaway(plant, law("nac", plant.arm), rate=rate, peak=30.0)
        for plant, rate in ((build_plant(_params()), 2.0), (build_plant(_params()), 0.5))
    )
    assert fast.breakaway_force is not None and slow.breakaway_force is not None
    assert slow.breakaway_force < 0.7 * fast.breakaway_force


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"kind": "hold"}, "law"),
        ({"kind": "nac", "k_v": -1.0}, "k_v"),
        ({"kind": "nac", "inertia": 0.0}, "inertia"),
    ],
)
def test_bad_laws_are_refused_naming_the_value(kwargs: dict, name: str) -> None:
    with pytest.raises(RigError, match=name):
        Joint1Law(**kwargs)


def test_the_bag_holds_every_sample_of_the_run(tmp_path: Path) -> None:
    plant = build_plant(_params())
    run = push_breakaway(plant, law("accommodation", plant.arm), rate=5.0, peak=30.0)
    write_push_bag(run, tmp_path / "bag")
    pushes = [
        fg_msgs_py.deserialize(data, ty)
        for _, ty, _, data in BagReader(tmp_path / "bag").messages(["/plant/push"])
    ]
    assert len(pushes) == len(run.t)
    dx, dy = run.direction
    last = pushes[-1].wrench.force
    assert (last.x, last.y) == pytest.approx((dx * run.push[-1], dy * run.push[-1]))
    data = load_run(tmp_path / "bag")  # the analysis reads it as any run
    assert data.joints is not None and len(data.joints) == len(run.t)


def test_bad_push_rates_are_refused() -> None:
    with pytest.raises(RigError, match="rate"):
        plant = build_plant(_params())
        push_breakaway(plant, law("off", plant.arm), rate=0.0, peak=1.0)


def test_the_cli_prints_the_table_and_writes_a_bag_per_run(tmp_path: Path) -> None:
    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = experiment_main(
            ["push", "--laws", "accommodation", "--rate", "5", "--out", str(tmp_path / "p")]
        )
    assert rc == 0
    assert "| accommodation | G_v 37.5" in buf.getvalue()
    bag = tmp_path / "p" / "accommodation_rate5"
    assert f"wrote {bag}" in buf.getvalue()
    topics = BagReader(bag).topics()
    assert set(topics) == set(PUSH_TOPICS)
    with redirect_stdout(io.StringIO()):
        assert experiment_main(["push", "--rate", "-1"]) == 2
