"""``fg stability``: parameter files, the robot model, output and exit codes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from fg_nodes.cli import stability as stability_cli
from fg_nodes.core.stability import stability_report
from fg_nodes.loaders import load_arm
from fg_nodes.paths import config_path


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = stability_cli.main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def _write(tmp_path: Path, node_key: str, params: dict[str, object]) -> Path:
    p = tmp_path / "params.yaml"
    p.write_text(yaml.safe_dump({node_key: {"ros__parameters": params}}))
    return p


def test_table_I_example_files(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = _run(capsys, str(config_path("geometry/sequencer_table1_stable.yaml")))
    assert rc == 0 and "every limit holds" in out
    assert "G_tau[q1,q1]" in out and "EXCEEDED" not in out
    rc, out, _ = _run(capsys, str(config_path("geometry/sequencer_table1_chatter.yaml")))
    assert rc == 1 and "this gain set will chatter" in out
    # Appendix A's A unscaled passes the design tests (as fg design says) and exceeds the
    # force-feedback limits by far: the report says by how much A must shrink
    rc, out, _ = _run(capsys, str(config_path("geometry/sequencer_appendix_a.yaml")))
    assert rc == 1 and "largest factor on A" in out
    assert "verdict: the sequencer refuses this set" in out and "force-feedback" in out


def test_node_layout_jacobian_override_and_nac(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    J = np.diag([0.5, 0.4, 1.0])
    g_a = 0.01
    A = J @ np.diag([g_a] * 3) @ J.T
    base = {
        "controller": "nac",
        "accommodation_matrix": A.reshape(-1).tolist(),
        "b_des": 33.0,
        "g_v": 126.0,
        "max_stable_gain": 1.8,
    }
    p = _write(tmp_path, "/robot_a/sequencer", base)
    jac = [str(x) for x in J.reshape(-1)]
    rc, out, _ = _run(capsys, str(p), "--jacobian", *jac)
    # NAC: G_τ = (Jᵀ b_des J) G_A, so the q1 entry is 33 · 0.25 · 0.01
    assert rc == 0, out
    assert "0.0825" in out
    rc, out, _ = _run(capsys, str(p), "--jacobian", *jac, "--nac-space", "joint")
    assert rc == 0 and "0.33" in out  # eq. 68: G_τ = b_des G_A = 33 · 0.01
    base["controller"] = "accommodation"
    p = _write(tmp_path, "sequencer", base)
    rc, out, _ = _run(capsys, str(p), "--jacobian", *jac)
    assert rc == 0  # 126 · 0.01 = 1.26 < 1.8
    rc, out, _ = _run(capsys, str(p), "--jacobian", *jac, "--max-stable-gain", "1.2")
    assert rc == 1 and "will chatter" in out
    rc, _, err = _run(capsys, str(p), "--node", "servo_board", "--jacobian", *jac)
    assert rc == 2 and "no '/**' or 'servo_board' entry" in err


def test_wildcard_then_node_override(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    J = np.eye(3)
    A = (0.01 * np.eye(3)).reshape(-1).tolist()
    p = tmp_path / "p.yaml"
    p.write_text(
        yaml.safe_dump(
            {
                "sequencer": {"ros__parameters": {"g_v": 250.0}},
                "/**": {
                    "ros__parameters": {
                        "controller": "accommodation",
                        "accommodation_matrix": A,
                        "g_v": 100.0,
                        "max_stable_gain": 2.0,
                    }
                },
            }
        )
    )
    jac = [str(x) for x in J.reshape(-1)]
    rc, _, _ = _run(capsys, str(p), "--jacobian", *jac)
    assert rc == 1  # the node's g_v = 250 wins: 2.5 > 2.0
    rc, _, _ = _run(capsys, str(p), "--node", "other", "--jacobian", *jac)
    assert rc == 0  # only /** applies: 1.0 < 2.0


def test_model_jacobian_used_by_default(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    pytest.importorskip("fg_nodes.core.kinematics")
    q = [0.3, 1.2, -0.4]
    J = load_arm().jacobian(q)
    A = J @ np.diag([0.01, 0.01, 0.01]) @ J.T
    p = _write(
        tmp_path,
        "/**",
        {
            "controller": "accommodation",
            "accommodation_matrix": A.reshape(-1).tolist(),
            "g_v": 125.0,
            "max_stable_gain": 1.8,
            "joint_configuration": q,
        },
    )
    rc, out, _ = _run(capsys, str(p))
    assert rc == 0 and "ArmModel" in out
    # G_A is diag(0.01) only at that q: elsewhere the same A couples the joints
    p2 = _write(
        tmp_path,
        "/**",
        {
            "controller": "accommodation",
            "accommodation_matrix": A.reshape(-1).tolist(),
            "g_v": 125.0,
            "max_stable_gain": 1.8,
            "joint_configuration": [0.3, 0.4, -0.4],
        },
    )
    rc2, out2, _ = _run(capsys, str(p2))
    J2 = load_arm().jacobian([0.3, 0.4, -0.4])
    rep = stability_report(A, J2, 1.8, g_v=125.0)
    assert abs(rep.G_tau[0, 1]) > 1e-3  # coupled away from the design pose
    assert rc2 == (0 if rep.passed else 1)
    assert f"{rep.G_tau[0, 0]:.6g}" in out2


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"controller": "pid"}, "controller"),
        (
            {"controller": "accommodation", "accommodation_matrix": [1.0] * 8, "g_v": 1.0},
            "9 values",
        ),
        (
            {"controller": "nac", "accommodation_matrix": [0.0] * 9, "max_stable_gain": 1.0},
            "test 3",
        ),
        ({"controller": "accommodation", "max_stable_gain": 2}, "expected double"),
        ({"controller": "accommodation", "g_v": [1.0, -1.0, 1.0]}, "g_v[1]"),
        (
            {
                "controller": "accommodation",
                "accommodation_matrix": [0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.01],
                "g_v": 1.0,
                "max_stable_gain": 1.0,
                "nominal_twist": [0.0, 0.0, 0.0],
                "nominal_twist_multiple": "two",
            },
            "nominal_twist_multiple",
        ),
    ],
)
def test_bad_parameters(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, params: dict[str, object], match: str
) -> None:
    p = _write(tmp_path, "/**", params)
    eye = ["1", "0", "0", "0", "1", "0", "0", "0", "1"]
    rc, out, err = _run(capsys, str(p), "--jacobian", *eye)
    assert rc == 2 and match in err
    assert "verdict: the sequencer refuses this set" in out


def test_missing_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rc, _, err = _run(capsys, str(tmp_path / "absent.yaml"))
    assert rc == 2 and "cannot read parameters file" in err


def test_designed_nac_law_from_the_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The NAC experiment's gain set: the designed law passes, the additive check does not."""
    params = {
        "controller": "nac",
        "nac_admittance": "designed",
        "nac_compensation_time_constant": 0.1,
        "accommodation_matrix": [
            0.003715,
            0.0025805,
            0.0448,
            0.0046655,
            0.0133005,
            0.04656,
            0.04591,
            0.03323,
            0.6118,
        ],
        "b_des": [33.0, 33.0, 0.33],
        "max_stable_gain": 1.8,
        "joint_configuration": [-0.35, 1.75, -1.4],
        "tick_period": 0.001,
        "period_ticks": 1,
    }
    p = _write(tmp_path, "sequencer", params)
    rc, out, _ = _run(capsys, str(p))
    assert rc == 0, out
    assert "P (designed NAC" in out and "fast admittance" in out
    rc, out, _ = _run(capsys, str(p), "--nac-admittance", "additive")
    assert rc == 1 and "principal gain K_min" in out
    # unfiltered, the product is G_add − I: every diagonal entry drops by exactly 1
    rc, out, _ = _run(capsys, str(p), "--compensation-time-constant", "0")
    assert rc == 0 and "-0.516" in out  # G_add[q1,q1] = 0.484 − 1
    rc, _, err = _run(capsys, str(p), "--compensation-time-constant", "-1")
    assert rc == 2 and "compensation_time_constant" in err


def test_single_b_des_is_expanded_as_the_sequencer_does(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    A = [0.000365575, 0.000285107, 0.00395115, 0.000199093, 0.000960759]
    A += [0.00221418, 0.0039341, 0.00209175, 0.045015]
    base = {
        "controller": "nac",
        "accommodation_matrix": A,
        "joint_configuration": [0.3, 1.5, 0.0],
        "max_stable_gain": 1.8,
    }
    outs = []
    for b in (40.0, [40.0, 40.0, 0.4], [40.0, 40.0, 40.0]):
        rc, out, err = _run(capsys, str(_write(tmp_path, "sequencer", {**base, "b_des": b})))
        assert rc in (0, 1), err
        outs.append((rc, out))
    # one number is (b, b, b l^2) with l = 0.1 m, not an isotropic b
    assert outs[0] == outs[1]
    assert outs[0] != outs[2]
