"""fg reproduce: families run as jobs (a process pool), judged from their bags alone."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import fg_msgs_py
from fg_nodes.bag import BagReader, BagWriter
from fg_nodes.cli import main as fg_main
from fg_nodes.reproduce import (
    ReproduceError,
    breakaway_from_bag,
    plan,
    reproduce,
    write_report,
)


@pytest.fixture(scope="module")
def breakaway_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The breakaway family run once, its three pushes in two processes."""
    out = tmp_path_factory.mktemp("reproduce")
    lines: list[str] = []
    reproduce(out, only=["breakaway"], jobs=2, progress=lines.append)
    assert len(lines) == 3 and all("done" in ln for ln in lines), lines
    return out


def _row(report: str, start: str) -> list[str]:
    line = next(ln for ln in report.splitlines() if ln.startswith(f"| {start}"))
    return [c.strip() for c in line.strip("|").split("|")]


@pytest.mark.slow
def test_the_breakaway_family_is_judged_from_its_bags(breakaway_run: Path) -> None:
    text = (breakaway_run / "REPORT.md").read_text()
    half = _row(text, "under accommodation")
    off = breakaway_from_bag(breakaway_run / "bags" / "breakaway" / "off")
    acc = breakaway_from_bag(breakaway_run / "bags" / "breakaway" / "accommodation")
    assert off is not None and acc is not None
    assert half[2].startswith(f"{acc / off:.2f}") and half[3] == "agrees"
    assert 0.35 < acc / off < 0.55  # (1 + G_tau)^-1 = 0.44 at the stable product 1.25
    twenty = _row(text, "natural admittance")
    assert twenty[3] in ("agrees", "differs") and "NAC" in twenty[2]
    assert (breakaway_run / "figures" / "breakaway.png").stat().st_size > 10_000
    # a second call keeps the bags and only judges again
    again: list[str] = []
    reproduce(breakaway_run, only=["breakaway"], progress=again.append)
    assert again == [] and (breakaway_run / "REPORT.md").read_text() == text


@pytest.mark.slow
def test_a_changed_bag_changes_the_report(breakaway_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "copy"
    shutil.copytree(breakaway_run, out)
    bag = out / "bags" / "breakaway" / "accommodation"
    # the same run, but the push it recorded twice as strong
    msgs = list(BagReader(bag))
    info = BagReader(bag).info()
    shutil.rmtree(bag)
    with BagWriter(bag) as w:
        for t in info.topics:
            w.add_topic(
                t.name, t.type, fg_msgs_py.msgdef(t.type), type_hash=fg_msgs_py.type_hash(t.type)
            )
        for topic, _type, ns, data in msgs:
            if topic == "/plant/push":
                m = fg_msgs_py.deserialize(data, "geometry_msgs/msg/WrenchStamped")
                m.wrench.force.x *= 2.0
                m.wrench.force.y *= 2.0
                data = fg_msgs_py.serialize(m)
            w.write(topic, bytes(data), ns)
    text = write_report(out, only=["breakaway"]).read_text()
    half = _row(text, "under accommodation")
    assert half[3] == "differs" and half[2].startswith("0.89"), half


def test_plans_and_bad_requests() -> None:
    quick = plan(Path("r"), quick=True)
    assert [(j.family, j.name) for j in quick][6:10] == [
        ("breakaway", "off"),
        ("breakaway", "accommodation"),
        ("breakaway", "nac"),
        ("alignment", "nac"),
    ]
    # the contact sweep is cheap: the quick plan runs it whole, with fewer readings
    contact = [j for j in quick if j.family == "contact"]
    assert len(contact) == 7 and all(j.kwargs["samples"] == 30 for j in contact)
    full = plan(Path("r"))
    families = {"stability", "breakaway", "ideal", "alignment", "batch", "gain", "table2", "ddc"}
    assert {j.family for j in full} == families | {"stability_map", "contact", "cooperative"}
    assert len(full) == 6 + 48 + 3 + 6 + 2 + 16 + 4 + 9 + 10 + 7 + 2
    assert [j.name for j in quick if j.family == "cooperative"] == ["ddc_on"]
    with pytest.raises(ReproduceError, match="unknown family nope"):
        plan(Path("r"), only=["nope"])
    assert fg_main(["reproduce", "--only", "nope", "--report-only"]) == 2
    assert fg_main(["reproduce", "--jobs", "0"]) == 2


def _swap(a: Path, b: Path) -> None:
    """Exchange two bag directories."""
    tmp = a.with_name(a.name + ".swap")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)


def test_table_one_is_judged_from_the_press_bags(tmp_path: Path) -> None:
    """Table I's six presses, run in two processes: each row's verdict comes from its bag's
    contact forces, and a bag whose contact never opens reads as stable."""
    reproduce(tmp_path, only=["stability"], jobs=2)
    text = (tmp_path / "REPORT.md").read_text()
    for label, response in (
        ("G_v = 125, G_A = 0.02", "unstable"),
        ("G_v = 250, G_A = 0.005", "stable"),
    ):
        row = _row(text, label)
        assert row[1] == response and row[2].startswith(response) and row[3] == "agrees", row
    # swap two bags: the report follows the bags, so both rows now differ
    bags = tmp_path / "bags" / "stability"
    _swap(bags / "gv125_ga0.02", bags / "gv250_ga0.005")
    text = write_report(tmp_path, only=["stability"]).read_text()
    assert _row(text, "G_v = 125, G_A = 0.02")[3] == "differs"
    assert _row(text, "G_v = 250, G_A = 0.005")[3] == "differs"
    assert (tmp_path / "figures" / "stability.png").exists()


def test_the_stability_map_shows_one_product(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Presses over G_v x G_A (a 2 x 4 corner of the map's grid): each G_v's chatter
    boundary is judged from its bags, and a bag swapped across it breaks the product."""
    import fg_nodes.reproduce as rep

    monkeypatch.setattr(rep, "MAP_G_V", (12.5, 50.0))
    monkeypatch.setattr(rep, "MAP_PRODUCTS", (0.5, 1.25, 2.5, 3.5))
    reproduce(tmp_path, only=["stability_map"], jobs=2)
    text = (tmp_path / "REPORT.md").read_text()
    row = _row(text, "the limit is a product")
    assert row[3] == "agrees", row
    assert _row(text, "G_v = 50: the product at the chatter boundary")[3] == "agrees"
    assert (tmp_path / "figures" / "stability_map.png").exists()
    bags = tmp_path / "bags" / "stability_map"
    _swap(bags / "gv50_ga0.025", bags / "gv50_ga0.07")  # products 1.25 and 3.5
    text = write_report(tmp_path, only=["stability_map"]).read_text()
    assert _row(text, "G_v = 50: the product at the chatter boundary")[3] == "differs"
    assert _row(text, "the limit is a product")[3] == "differs"


@pytest.mark.slow
def test_fg_reproduce_quick(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert fg_main(["reproduce", "--quick", "--jobs", "2", "--out", str(tmp_path)]) == 0
    text = (tmp_path / "REPORT.md").read_text()
    assert "claims agree" in capsys.readouterr().out
    assert _row(text, "the additive NAC (B_des = 33) converges")[3] == "agrees"
    assert "not run: alignment/accommodation (not run with --quick)" in text
    assert (tmp_path / "figures" / "alignment.png").exists()


def test_the_ideal_response_is_the_passive_system_under_the_sensed_forces() -> None:
    """RK4 of H q̈ + B q̇ + K (q − q0) = Jᵀ f_e: at rest without a force, and settled at
    q0 + K⁻¹ Jᵀ f_e under a constant one."""
    import numpy as np

    from fg_nodes.impedance import ideal_response
    from fg_nodes.loaders import load_arm
    from fg_nodes.push import TABLE_ONE_POSE

    t = np.arange(0.0, 30.0, 0.005)
    q = np.tile(np.array(TABLE_ONE_POSE), (len(t), 1))
    still = ideal_response(t, q, np.zeros((len(t), 3)), 6.0, 20.0)
    assert np.abs(still - q[:, :2]).max() == 0.0
    f = np.tile([3.0, -2.0, 0.0], (len(t), 1))
    moved = ideal_response(t, q, f, 6.0, 20.0)
    tau = (load_arm().jacobian(q[0]).T @ f[0])[:2]
    np.testing.assert_allclose(moved[-1] - q[0, :2], tau / 6.0, rtol=1e-3)


@pytest.mark.slow
def test_the_batch_runs_on_a_dask_cluster_as_in_the_local_pool(tmp_path: Path) -> None:
    """Two short alignment runs of the batch's kind on a Dask LocalCluster (loopback, two
    worker processes) record what the local process pool records."""
    distributed = pytest.importorskip("distributed")
    from fg_nodes.analysis import compute_metrics, load_run
    from fg_nodes.reproduce import Job, batch_misalignments, run_jobs

    poses = batch_misalignments(2)

    def jobs(root: Path) -> list[Job]:
        return [
            Job(
                "batch",
                f"nac_{k:02d}",
                "alignment",
                root / f"nac_{k:02d}",
                {
                    "controller": "nac",
                    "n": 3,
                    "max_time_s": 2.5,
                    "overrides": {"plant": {"block_pose": pose}},
                },
            )
            for k, pose in enumerate(poses)
        ]

    assert run_jobs(jobs(tmp_path / "pool"), jobs=2) == []
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        lines: list[str] = []
        assert (
            run_jobs(
                jobs(tmp_path / "dask"), scheduler=cluster.scheduler_address, progress=lines.append
            )
            == []
        )
    assert len(lines) == 2
    for k in range(2):
        a = compute_metrics(load_run(tmp_path / "pool" / f"nac_{k:02d}"))
        b = compute_metrics(load_run(tmp_path / "dask" / f"nac_{k:02d}"))
        assert a == b and a.first_contact_s is not None
