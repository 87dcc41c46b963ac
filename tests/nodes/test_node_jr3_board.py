"""jr3_board: calibration against the plant's JR3 model, tare, frames, saturation, ~/calibrate."""

from __future__ import annotations

import ast
import inspect
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

import fg_nodes.boards.jr3_board as jr3_mod
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.std_msgs.msg import Float64MultiArray
from fg_msgs_py.std_srvs.srv import Trigger
from fg_msgs_py.views import Jr3Raw
from fg_nodes.boards.jr3_board import Jr3Board
from fg_nodes.core.plant import ExternalPush
from fg_nodes.core.plant.sensors import Jr3Model
from fg_nodes.loaders import build_plant, load_plant_params
from fg_nodes.runtime import Parameter, qos_profile_lockstep, qos_profile_system_default, time_msg
from fg_nodes.runtime.context import Context, create_context
from fg_nodes.runtime.executors import SingleThreadedExecutor
from fg_nodes.runtime.node import Node
from fg_nodes.runtime.schema import SchemaError

DT_NS = 1_000_000


def _vec(w: Any) -> np.ndarray:
    return np.array(
        [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z], dtype=float
    )


@dataclass
class Rig:
    """A driver node feeding the board raw channels and joint states, and probes."""

    ctx: Context
    board: Jr3Board
    ex: SingleThreadedExecutor
    driver: Node
    sensor: list[Any] = field(default_factory=list)
    base: list[Any] = field(default_factory=list)
    diags: list[Any] = field(default_factory=list)

    def feed(self, k: int, raw: np.ndarray, q: np.ndarray) -> None:
        """Publish tick k's raw counts and joint angles, run the graph until idle."""
        self._raw_pub.publish(
            Jr3Raw(stamp_ns=k * DT_NS, channels=tuple(float(x) for x in raw)).to_msg()
        )
        js = JointState(name=["j1", "j2", "j4"], position=[float(x) for x in q])
        js.velocity = [0.0, 0.0, 0.0]
        js.effort = [0.0, 0.0, 0.0]
        js.header.stamp = time_msg(k * DT_NS)
        self._js_pub.publish(js)
        self.ex.spin_until_idle()

    def setup(self) -> None:
        self._raw_pub = self.driver.create_publisher(
            Float64MultiArray, "/plant/jr3_raw", qos_profile_lockstep
        )
        self._js_pub = self.driver.create_publisher(
            JointState, "/joint_states", qos_profile_lockstep
        )
        self.driver.create_subscription(
            WrenchStamped, "/jr3/wrench_sensor", self.sensor.append, qos_profile_lockstep
        )
        self.driver.create_subscription(
            WrenchStamped, "/jr3/wrench", self.base.append, qos_profile_lockstep
        )
        self.driver.create_subscription(
            DiagnosticArray, "/diagnostics", self.diags.append, qos_profile_system_default
        )


def make_rig(params: list[str] | None = None, shuffle_seed: int | None = None) -> Rig:
    ctx = create_context([], shuffle_seed=shuffle_seed)
    args = ["--ros-args"]
    for p in params or []:
        args += ["-p", p]
    board = Jr3Board(context=ctx, cli_args=args)
    driver = Node("jr3_driver", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(board)
    ex.add_node(driver)
    rig = Rig(ctx, board, ex, driver)
    rig.setup()
    return rig


@pytest.fixture
def rig_factory() -> Iterator[Any]:
    made: list[Rig] = []

    def make(params: list[str] | None = None, shuffle_seed: int | None = None) -> Rig:
        r = make_rig(params, shuffle_seed)
        made.append(r)
        return r

    yield make
    for r in made:
        r.ctx.shutdown()


def run_plant(rig: Rig, ticks: int, push: ExternalPush | None, seed: int = 7) -> list[Any]:
    """Step the real plant (zero motor torque) and feed its raw JR3 and q; return truths."""
    plant = build_plant(load_plant_params().replace(noise_seed=seed))
    if push is not None:
        plant.set_external_push(push)
    truths = []
    for k in range(ticks):
        if k > 0:
            plant.step(0.001, np.zeros(3))
        gt = plant.ground_truth()
        truths.append(gt)
        rig.feed(k, plant.jr3_raw().astype(float), gt.q)
    return truths


def test_default_calibration_inverts_the_plant_sensor_model() -> None:
    """Board defaults: D = C⁻¹ and the same full scale, so raw → wrench is the plant's w."""
    from fg_nodes.core.jr3 import decouple
    from fg_nodes.params.jr3_board import Jr3BoardParams

    p = Jr3BoardParams.from_values().processor_params()
    model = Jr3Model.from_params(load_plant_params())
    rng = np.random.default_rng(3)
    res = model.resolution
    for _ in range(50):
        w = rng.uniform(-0.5, 0.5, 6) * model.full_scale
        raw = model.raw(w, None).astype(float)
        got = decouple(raw, p, bias=model.offset)
        # A/D rounding is ±0.5 count on each raw channel, mixed by D ≈ I
        assert np.all(np.abs(got - w) <= 0.6 * res), (got - w) / res


def test_board_wrench_equals_plant_truth_in_both_frames(rig_factory: Any) -> None:
    rig = rig_factory(["filter_stage:=-1", "tare_samples:=100"])
    push = ExternalPush(start=0.15, rate=100.0, peak=4.0, direction=(0.6, -0.8), point=(0.03, 0.04))
    truths = run_plant(rig, 260, push)
    assert len(rig.sensor) == len(rig.base) == 260
    assert rig.board.tares_completed == 1
    assert [m.header.frame_id for m in rig.sensor[:1] + rig.base[:1]] == ["jr3", "base_link"]
    model = Jr3Model.from_params(load_plant_params())
    noise = model.resolution * np.asarray(load_plant_params().jr3_noise)
    # the tare removes the offsets and the plate's weight (gz, mx, my) measured at rest
    rest = truths[0].sensor_wrench
    errs_s, errs_b = [], []
    for k in range(120, 260):
        got_s = _vec(rig.sensor[k].wrench)
        errs_s.append((got_s - (truths[k].sensor_wrench - rest)) / noise)
        got_b = _vec(rig.base[k].wrench)
        fe = np.array([got_b[0], got_b[1], got_b[5]])
        errs_b.append(fe - truths[k].wrench_base)
    es = np.abs(np.array(errs_s))
    assert np.max(es) < 6.0  # within a few noise sigmas (tare noise + sample noise)
    eb = np.abs(np.array(errs_b))
    assert np.max(eb[:, :2]) < 0.1 and np.max(eb[:, 2]) < 0.01
    # the push actually loaded the sensor: the comparison is not between zeros
    loaded = np.array([truths[k].wrench_base for k in range(200, 260)])
    assert np.min(np.linalg.norm(loaded[:, :2], axis=1)) > 3.0


def test_tare_on_start_removes_offsets_and_its_absence_keeps_them(rig_factory: Any) -> None:
    tared = rig_factory(["tare_samples:=50"])
    run_plant(tared, 120, None)
    raw_rig = rig_factory(["tare_on_start:=false"])
    run_plant(raw_rig, 120, None)
    w_tared = np.array([_vec(m.wrench) for m in tared.sensor[60:]])
    w_raw = np.array([_vec(m.wrench) for m in raw_rig.sensor[60:]])
    assert np.max(np.abs(w_tared[:, :3])) < 0.1
    # untared: the plant's A/D offsets (120, -85, 300 counts ...) read as a load
    assert abs(np.mean(w_raw[:, 2])) > 2.0
    assert raw_rig.board.tares_completed == 0 and tared.board.tares_completed == 1


def test_calibrate_service_tares_over_the_next_samples(rig_factory: Any) -> None:
    rig = rig_factory(["tare_on_start:=false", "tare_samples:=20", "filter_stage:=-1"])
    plant = build_plant(load_plant_params().replace(noise_seed=1))
    q = plant.ground_truth().q
    k = 0
    for _ in range(10):
        rig.feed(k, plant.jr3_raw().astype(float), q)
        k += 1
    cli = rig.driver.create_client(Trigger, "/jr3_board/calibrate")
    fut = cli.call_async(Trigger.Request())
    rig.ex.spin_until_future_complete(fut, timeout_sec=2.0)
    resp = fut.result()
    assert resp.success and "next 20 samples" in resp.message
    # a second request while the window fills is refused, naming the progress
    fut2 = cli.call_async(Trigger.Request())
    rig.ex.spin_until_future_complete(fut2, timeout_sec=2.0)
    assert not fut2.result().success and "in progress" in fut2.result().message
    before = _vec(rig.sensor[-1].wrench)
    assert abs(before[2]) > 2.0
    raws = []
    for _ in range(25):
        plant.step(0.001, np.zeros(3))
        r = plant.jr3_raw().astype(float)
        raws.append(r)
        rig.feed(k, r, q)
        k += 1
    assert rig.board.tares_completed == 1
    np.testing.assert_allclose(rig.board.processor.bias, np.mean(raws[:20], axis=0))
    after = np.array([_vec(m.wrench) for m in rig.sensor[-5:]])
    assert np.max(np.abs(after[:, :3])) < 0.1


def test_saturation_is_reported_on_diagnostics(rig_factory: Any) -> None:
    rig = rig_factory(["tare_on_start:=false"])
    q = np.array([-0.35, 1.75, -1.4])
    rig.feed(0, np.zeros(6), q)
    rig.feed(1, np.array([0.0, 20000.0, 0, 0, 0, 0]), q)
    rig.feed(2, np.array([0.0, 0.0, -32767.0, 0, 0, 0]), q)
    rig.feed(3, np.zeros(6), q)
    msgs = [(m.status[0].level, m.status[0].message) for m in rig.diags]
    levels = [int.from_bytes(lv, "little") if isinstance(lv, bytes) else int(lv) for lv, _ in msgs]
    texts = [t for _, t in msgs]
    assert any("beyond full scale on fy" in t for t in texts)
    assert any("A/D saturated on fz" in t for t in texts)
    assert levels[texts.index(next(t for t in texts if "A/D saturated" in t))] == 2
    assert texts[-1] == "ok"
    assert rig.board.last_saturated == (False,) * 6


def test_a_count_outside_the_ad_word_is_refused_and_the_reading_held(rig_factory: Any) -> None:
    """Counts the 16-bit A/D cannot give (a faulty source; 1e308 overflowed the decoupling,
    and the filter then raised out of the tick): refused, the last reading published again,
    counted and reported; -32768 and 32767 are still readings."""
    rig = rig_factory(["tare_on_start:=false"])
    q = np.array([-0.35, 1.75, -1.4])
    rig.feed(0, np.array([0.0, 100.0, 0, 0, 0, 0]), q)
    rig.feed(1, np.array([1e308, 2e16, 0, 0, 0, -3e16]), q)
    rig.feed(2, np.array([0.0, 0.0, 0, 0, 0, 32768.0]), q)
    rig.feed(3, np.array([0.0, -32768.0, 0, 0, 0, 32767.0]), q)
    texts = [m.status[0].message for m in rig.diags]
    assert len(rig.sensor) == 4
    assert _vec(rig.sensor[1].wrench).tolist() == _vec(rig.sensor[0].wrench).tolist()
    assert _vec(rig.sensor[2].wrench).tolist() == _vec(rig.sensor[0].wrench).tolist()
    assert _vec(rig.sensor[3].wrench).tolist() != _vec(rig.sensor[0].wrench).tolist()
    assert rig.board.rejected == 2
    assert any("outside the A/D's 16-bit word" in t for t in texts), texts


def test_filter_stage_smooths_and_converges(rig_factory: Any) -> None:
    rig = rig_factory(["tare_on_start:=false", "filter_stage:=1"])  # 31.25 Hz
    q = np.array([-0.35, 1.75, -1.4])
    for k in range(200):
        rig.feed(k, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1000.0 if k >= 20 else 0.0]), q)
    mz = np.array([m.wrench.torque.z for m in rig.sensor])
    step = 1000.0 * 20.0 / 16384 * 1.00010100984
    assert mz[21] < 0.5 * step  # lagged, not a jump
    assert abs(mz[-1] - step) < 1e-3 * step


def test_bad_parameters_are_rejected_with_the_reason(rig_factory: Any) -> None:
    rig = rig_factory()
    res = rig.board.set_parameters([Parameter("decoupling_matrix", value=[0.0] * 36)])
    assert not res[0].successful and "singular" in res[0].reason
    res = rig.board.set_parameters([Parameter("filter_stage", value=7)])
    assert not res[0].successful and "filter_stage" in res[0].reason
    res = rig.board.set_parameters([Parameter("full_scale", value=[1.0] * 5)])
    assert not res[0].successful and "full_scale" in res[0].reason
    with pytest.raises(SchemaError, match="decoupling_matrix"):
        make_rig(["decoupling_matrix:=[1.0, 2.0]"])


def test_a_refused_set_changes_nothing(rig_factory: Any) -> None:
    """A set is validated whole and applied whole: with one bad value, none of it lands."""
    rig = rig_factory()
    before = rig.board.params
    processor = rig.board.processor
    res = rig.board.set_parameters_atomically(
        [Parameter("adc_limit", value=1000), Parameter("filter_stage", value=7)]
    )
    assert not res.successful and "filter_stage" in res.reason
    assert rig.board.params == before and rig.board.params.adc_limit != 1000
    assert rig.board.get_parameter("adc_limit").value == before.adc_limit
    assert rig.board.processor is processor
    res = rig.board.set_parameters_atomically(
        [Parameter("adc_limit", value=1000), Parameter("filter_stage", value=1)]
    )
    assert res.successful, res.reason
    assert rig.board.params.adc_limit == 1000 and rig.board.processor is not processor


def test_deterministic_under_shuffled_callbacks(rig_factory: Any) -> None:
    outs = []
    for seed in (None, 11, 12):
        rig = rig_factory(["tare_samples:=30"], shuffle_seed=seed)
        run_plant(rig, 80, ExternalPush(start=0.04, rate=200.0, peak=3.0))
        outs.append([tuple(_vec(m.wrench)) for m in rig.base])
    assert outs[0] == outs[1] == outs[2]


def test_board_file_uses_only_the_seam() -> None:
    tree = ast.parse(inspect.getsource(jr3_mod))
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(m and ("inproc" in m or "rclpy" in m or "dds" in m) for m in mods)
