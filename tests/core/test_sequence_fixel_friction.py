"""Friction-aware fixel forces: the smallest normal force each fixel can carry under f_e."""

from __future__ import annotations

import numpy as np
import pytest

from fg_nodes.core.sequence import (
    SequenceError,
    fixel_force_lower_bounds,
    fixel_tangent_matrix,
    fixel_wrench_matrix,
    resolve_fixel_forces,
)

POSITIONS = [-0.05, 0.0, 0.0, 0.05, 0.0, 0.10]  # the sequencer's defaults, m
NORMALS = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0]


def _matrices(yaw: float = 0.06) -> tuple[np.ndarray, np.ndarray]:
    return fixel_wrench_matrix(POSITIONS, NORMALS, yaw), fixel_tangent_matrix(
        POSITIONS, NORMALS, yaw
    )


def test_without_friction_it_is_the_thesis_resolution() -> None:
    W, T = _matrices()
    f_e = W @ np.array([3.0, 2.0, 1.0])
    np.testing.assert_allclose(fixel_force_lower_bounds(W, T, f_e, 0.0), [3.0, 2.0, 1.0])


def test_friction_at_one_fixel_does_not_make_another_look_loaded() -> None:
    W, T = _matrices()
    f_true = np.array([4.0, 0.0, 2.5])  # fixel 2 does not touch
    g = np.array([0.2, 0.0, 0.12])  # friction within 0.05 of each normal force
    f_e = W @ f_true + T @ g
    frictionless = resolve_fixel_forces(W, f_e)
    assert frictionless[1] > 0.5  # W^-1 f_e reads fixel 2 as loaded past 0.5 N
    lb = fixel_force_lower_bounds(W, T, f_e, 0.05)
    assert lb[1] <= 1e-9  # the true state is one explanation: fixel 2 may carry nothing
    assert np.all(lb <= f_true + 1e-9) and np.all(lb <= frictionless + 1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bounds_match_a_dense_search(seed: int) -> None:
    rng = np.random.default_rng(seed)
    W, T = _matrices(float(rng.uniform(-0.1, 0.1)))
    mu = 0.1
    f_e = W @ rng.uniform(1.0, 6.0, 3)
    lb = fixel_force_lower_bounds(W, T, f_e, mu)
    f0 = resolve_fixel_forces(W, f_e)
    M = np.linalg.solve(W, T)
    span = 2.0 * mu * float(np.max(f0))
    axis = np.linspace(-span, span, 81)
    g = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    f = f0[None, :] - g @ M.T
    ok = np.all(np.abs(g) <= mu * f, axis=1)
    assert ok.sum() > 100
    grid_min = f[ok].min(axis=0)
    step = axis[1] - axis[0]
    assert np.all(lb <= grid_min + 1e-9)  # the program's minimum is no larger
    assert np.all(grid_min - lb <= 2.0 * step * np.abs(M).sum(axis=1))  # and is attained


def test_friction_that_could_explain_everything_is_refused() -> None:
    W, T = _matrices()
    with pytest.raises(SequenceError, match=r"fixel_friction 0\.3 is too large"):
        fixel_force_lower_bounds(W, T, np.zeros(3), 0.3)
    with pytest.raises(SequenceError, match="finite number"):
        fixel_force_lower_bounds(W, T, np.zeros(3), -0.1)
