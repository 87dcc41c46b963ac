"""The thesis configuration (configs/thesis/): what the experiments load, and the fit it holds.

The fit's own derivation (docs/fidelity.md, "The fit"), checked quasi-statically: at the
converged pose the additive NAC with B_des per joint realises A + J B_des⁻¹ Jᵀ, whose
frictionless three-fixel equilibrium −(A + J B_des⁻¹ Jᵀ)⁻¹ v0 must load every fixel and
give Table II's NAC n = 1 row (1.7, −3.0) N.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fg_nodes.core.sequence import fixel_wrench_matrix
from fg_nodes.graphs import alignment
from fg_nodes.loaders import load_arm, load_thesis_plant_params
from fg_nodes.params.sequencer import ALIGNMENT_MULTIPLE, SequencerParams
from fg_nodes.paths import config_path
from fg_nodes.runtime.parameters import load_params_file


def _section(node: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name in ("thesis/alignment.yaml", "thesis/alignment_nac.yaml"):
        out.update(load_params_file(config_path(name)).get(node, {}))
    return out


def _converged_q(block_pose: list[float], r: float, q0: list[float]) -> np.ndarray:
    """Joint angles with the fixture aligned on the block's corner (fixels touching)."""
    arm = load_arm()
    x, y, yaw = block_pose
    c, s = np.cos(yaw), np.sin(yaw)
    # the fixture origin sits r inside the corner along both faces (fixel radius r)
    target = np.array([x + c * r - s * (-r), y + s * r + c * (-r), yaw])
    q = np.array(q0, dtype=np.float64)
    for _ in range(50):
        q = q + np.linalg.solve(arm.jacobian(q), target - arm.fixture_pose(q))
    assert np.allclose(arm.fixture_pose(q), target, atol=1e-10)
    return q


@pytest.mark.parametrize("controller", ["nac", "accommodation"])
def test_the_alignment_graph_reads_the_thesis_files(controller: str) -> None:
    graph = alignment({"controller": controller})
    for spec in graph.nodes:
        files = [Path(p) for p in spec.parameters if isinstance(p, (str, Path))]
        assert files == [
            config_path("thesis/alignment.yaml"),
            config_path(f"thesis/alignment_{controller}.yaml"),
        ]
    seq = next(s for s in graph.nodes if s.executable == "sequencer")
    assert seq.parameters[-1]["nominal_twist_multiple"] == ALIGNMENT_MULTIPLE


def test_the_thesis_set_is_the_thesis_law_and_the_sequencer_accepts_it() -> None:
    values = _section("sequencer")
    for controller in ("nac", "accommodation"):
        p = SequencerParams.from_values({**values, "controller": controller})
        assert p.nac_admittance == "additive" and p.nac_space == "joint"
        assert p.b_des[:2] == (33.0, 33.0) and p.g_v[:2] == (126.0, 126.0)
        check = p.strategy_check(
            load_arm().jacobian(p.joint_configuration), allow_unstable_gains=False
        )
        assert check.stable, check.g_tau_diag
    # the host pushes the same experiment values
    host = load_params_file(config_path("thesis/alignment.yaml"))["host"]
    for name, value in host.items():
        assert values[name] == value, name


def test_the_fitted_setup_gives_table_ii_nac_row_n1_quasi_statically() -> None:
    plant = load_thesis_plant_params()
    seq = SequencerParams.from_values(_section("sequencer"))
    q = _converged_q(list(plant.block_pose), plant.fixel_radius, list(plant.initial_configuration))
    J = load_arm().jacobian(q)
    A = np.asarray(seq.accommodation_matrix, dtype=np.float64).reshape(3, 3)
    compliance = A + J @ np.diag(1.0 / np.asarray(seq.b_des)) @ J.T
    f_e = -np.linalg.solve(compliance, np.asarray(seq.nominal_twist))
    W = fixel_wrench_matrix(seq.fixel_positions, seq.fixel_normals, plant.block_pose[2])
    fixels = np.linalg.solve(W, f_e)
    assert np.all(fixels > 0.5), fixels  # all three carry load: an equilibrium exists
    assert f_e[1] == pytest.approx(-3.0, rel=0.1)  # Table II NAC n = 1: (1.7, -3.0) N
    assert 1.0 < f_e[0] < 2.5
