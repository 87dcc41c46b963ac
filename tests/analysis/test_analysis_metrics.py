"""Analysis on synthetic bags written with BagWriter: known contact, convergence, final forces."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

import fg_msgs_py
from fg_msgs_py.diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from fg_msgs_py.geometry_msgs.msg import WrenchStamped
from fg_msgs_py.sensor_msgs.msg import JointState
from fg_msgs_py.views import FixelForces
from fg_nodes.analysis import (
    AnalysisError,
    MetricSettings,
    compute_metrics,
    load_run,
    metrics_csv,
    metrics_markdown,
)
from fg_nodes.bag import BagWriter
from fg_nodes.runtime import time_msg

T = 0.001  # s, sample period
T_CONTACT = 0.4  # s
TAU = 0.05  # s, first-order approach to the final force
FINAL = np.array([-3.0, 5.0, 0.2])  # N, N, N·m
T_OUTCOME = 1.5  # s


def _add(w: BagWriter, topic: str, type_name: str) -> None:
    w.add_topic(
        topic, type_name, fg_msgs_py.msgdef(type_name), type_hash=fg_msgs_py.type_hash(type_name)
    )


def status(state: str, outcome: str = "", reason: str = "") -> DiagnosticArray:
    kv = [KeyValue(key="state", value=state), KeyValue(key="outcome", value=outcome)]
    if reason:
        kv.append(KeyValue(key="reason", value=reason))
    return DiagnosticArray(status=[DiagnosticStatus(name="sequencer", values=kv)])


def write_run(
    path: Path,
    *,
    duration: float = 2.0,
    contact_topic: bool = True,
    chatter_cycles: int = 0,
    chatter_at_end: bool = False,
    noise: float = 0.0,
    seed: int = 0,
    log_offset_ns: int = 0,
) -> None:
    """A synthetic run: no force until T_CONTACT, then f_e → FINAL with time constant TAU.

    With ``chatter_cycles`` the contact is lost and regained that many times after
    first contact (20 ms on, 20 ms off); with ``chatter_at_end`` they start 0.4 s
    before the outcome instead (contact unstable when the run ends).
    """
    rng = np.random.default_rng(seed)
    n = int(round(duration / T)) + 1
    k_contact = int(round(T_CONTACT / T))
    with BagWriter(path) as w:
        write = w.write
        w.write = lambda topic, data, t: write(topic, data, t + log_offset_ns)  # type: ignore[method-assign]
        _add(w, "/plant/true_joint_states", "sensor_msgs/msg/JointState")
        _add(w, "/jr3/wrench", "geometry_msgs/msg/WrenchStamped")
        _add(w, "/sequencer/status", "diagnostic_msgs/msg/DiagnosticArray")
        if contact_topic:
            _add(w, "/plant/contact_forces", "std_msgs/msg/Float64MultiArray")
        for k in range(n):
            t_ns = k * 1_000_000
            t = k * T
            touching = k >= k_contact
            if chatter_cycles and touching:
                k0 = int(round(T_OUTCOME / T)) - 400 if chatter_at_end else k_contact
                phase = int((k - k0) // 20)
                touching = k < k0 or phase >= 2 * chatter_cycles or phase % 2 == 0
            x = max(0.0, t - T_CONTACT)
            f = FINAL * (1.0 - math.exp(-x / TAU)) if k >= k_contact else np.zeros(3)
            if not touching:
                f = np.zeros(3)
            f = f + noise * rng.standard_normal(3)
            js = JointState(name=["j1", "j2", "j4"], position=[0.1 * t, 1.5 - 0.05 * t, -0.2 * t])
            js.header.stamp = time_msg(t_ns)
            w.write("/plant/true_joint_states", fg_msgs_py.serialize(js), t_ns)
            ws = WrenchStamped()
            ws.header.stamp = time_msg(t_ns)
            ws.wrench.force.x, ws.wrench.force.y, ws.wrench.torque.z = (float(v) for v in f)
            w.write("/jr3/wrench", fg_msgs_py.serialize(ws), t_ns)
            if contact_topic:
                forces = (1.0, 2.0, 2.5) if touching else (0.0, 0.0, 0.0)
                view = FixelForces(stamp_ns=t_ns, forces=forces)
                w.write("/plant/contact_forces", fg_msgs_py.serialize(view.to_msg()), t_ns)
            if k in (0, k_contact, int(round(T_OUTCOME / T))):
                st = (
                    status("approach")
                    if k == 0
                    else status("align")
                    if k == k_contact
                    else status("done", "success", "all fixels in contact")
                )
                st.header.stamp = time_msg(t_ns)
                w.write("/sequencer/status", fg_msgs_py.serialize(st), t_ns)


def test_times_are_the_samples_own_not_the_receive_times(tmp_path: Path) -> None:
    """A bag recorded without sim time (log times = wall-clock receive times, ~1.8e9 s)
    gives the same metrics as one whose log times are the stamps."""
    write_run(tmp_path / "sim")
    write_run(tmp_path / "wall", log_offset_ns=1_797_000_000_123_456_789)
    sim = compute_metrics(load_run(tmp_path / "sim"))
    wall = compute_metrics(load_run(tmp_path / "wall"))
    assert wall == sim
    assert sim.first_contact_s == pytest.approx(T_CONTACT)


def test_known_contact_convergence_and_final_forces(tmp_path: Path) -> None:
    write_run(tmp_path / "run")
    m = compute_metrics(load_run(tmp_path / "run"))
    assert m.first_contact_s == pytest.approx(T_CONTACT, abs=1e-9)
    # f_y is slowest to enter its band: 5 e^(-x/τ) <= 0.5 N  ->  x = τ ln 10
    expected = T_CONTACT + TAU * math.log(10.0)
    assert m.settled_s == pytest.approx(expected, abs=1.5 * T)
    assert m.settled_after_contact_s == pytest.approx(TAU * math.log(10.0), abs=1.5 * T)
    assert (m.final_fx, m.final_fy, m.final_mz) == pytest.approx(tuple(FINAL), abs=1e-6)
    assert m.peak_force == pytest.approx(float(np.hypot(FINAL[0], FINAL[1])), rel=1e-6)
    assert m.peak_mz == pytest.approx(0.2, rel=1e-6)
    assert (m.outcome, m.outcome_reason) == ("success", "all fixels in contact")
    assert m.outcome_s == pytest.approx(T_OUTCOME)
    assert m.contact_losses == 0 and not m.chattering
    assert m.duration_s == pytest.approx(2.0)


def test_contact_from_wrench_when_no_contact_topic(tmp_path: Path) -> None:
    write_run(tmp_path / "run", contact_topic=False)
    data = load_run(tmp_path / "run")
    assert data.contact is None
    m = compute_metrics(data, MetricSettings(contact_threshold=0.5))
    # |f| = |FINAL_xy| (1 - e^(-x/τ)) first exceeds 0.5 N at x = -τ ln(1 - 0.5/|FINAL_xy|)
    x = -TAU * math.log(1.0 - 0.5 / float(np.hypot(FINAL[0], FINAL[1])))
    assert T_CONTACT + x - T <= m.first_contact_s <= T_CONTACT + x + T  # type: ignore[operator]


def test_chatter_counts_contact_losses(tmp_path: Path) -> None:
    settings = MetricSettings(chatter_tail=0.5)  # the synthetic run is 2 s long
    write_run(tmp_path / "chat", chatter_cycles=5, chatter_at_end=True)
    m = compute_metrics(load_run(tmp_path / "chat"), settings)
    assert m.contact_losses == 5 and m.contact_losses_at_end == 5 and m.chattering
    # the same losses as bounces after first contact that die out: not chatter
    write_run(tmp_path / "bounce", chatter_cycles=5)
    bounce = compute_metrics(load_run(tmp_path / "bounce"), settings)
    assert bounce.contact_losses == 5 and bounce.contact_losses_at_end == 0
    assert not bounce.chattering
    write_run(tmp_path / "calm")
    calm = compute_metrics(load_run(tmp_path / "calm"))
    assert m.chatter_rms is not None and calm.chatter_rms is not None
    assert m.chatter_rms > 10 * calm.chatter_rms


def test_noise_does_not_move_final_forces(tmp_path: Path) -> None:
    write_run(tmp_path / "noisy", noise=0.05, seed=3)
    m = compute_metrics(load_run(tmp_path / "noisy"))
    # mean of 201 samples with σ = 0.05: within 5 σ/√n
    assert (m.final_fx, m.final_fy, m.final_mz) == pytest.approx(
        tuple(FINAL), abs=5 * 0.05 / math.sqrt(201)
    )
    assert m.first_contact_s == pytest.approx(T_CONTACT)


def test_tables(tmp_path: Path) -> None:
    write_run(tmp_path / "run")
    m = compute_metrics(load_run(tmp_path / "run"))
    md = metrics_markdown({"run": m})
    assert "| first_contact_s | s | 0.4 |" in md
    assert "| outcome |  | success |" in md
    rows = list(csv.DictReader(io.StringIO(metrics_csv({"run": m}))))
    assert rows[0]["run"] == "run" and float(rows[0]["final_fy"]) == pytest.approx(5.0)


def test_bag_without_run_topics_and_bad_settings(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "empty") as w:
        _add(w, "/chatter", "std_msgs/msg/String")
    with pytest.raises(AnalysisError, match="no joint, wrench or contact topic"):
        compute_metrics(load_run(tmp_path / "empty"))
    with pytest.raises(AnalysisError, match="final_window"):
        MetricSettings(final_window=-1.0)
