"""Force-guided alignment with the designed A: a quasi-static contact simulation.

The fixture (the thesis' three fixels, geometry units) is driven by the
accommodation law v = v0 + A f_e with perfect velocity tracking — the slow,
inertia-free regime the Appendix A design assumes — against a fixed block
corner modelled by penalty contacts: fixel 1 against the bottom face y = 0,
fixels 2 and 3 against the right face x = 0 (block in x < 0, y > 0). Whether
the fixels end up all in contact at rest comes out of the integration.
"""

from __future__ import annotations

import numpy as np

from fg_nodes.core.accommodation import design, design_geometry, propose_alpha
from fg_nodes.loaders import load_geometry

GEO = load_geometry()
P = np.array([f.position for f in GEO.fixels])  # body-frame fixel positions
V0 = np.array([-0.2, 0.4, 0.0])  # Appendix A v0 in geometry units per second
STIFFNESS = 50.0  # penalty stiffness, force per unit penetration


def _starts(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.column_stack([rng.uniform(0.1, 0.5, n), rng.uniform(-0.6, -0.1, n)])
    th = rng.uniform(-0.2, 0.2, n)
    return t, th


def simulate(
    A: np.ndarray, t: np.ndarray, th: np.ndarray, T: float = 15.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate a batch of initial poses.

    Returns the final (origin t, angle θ, penetrations, twist, contact wrench
    matrices W_world (batch×3×3) of the fixels at the final pose)."""
    lam = max(abs(np.linalg.eigvals(A)))
    dt = min(2e-3, 0.5 / (STIFFNESS * lam))
    t = t.copy()
    th = th.copy()
    v = np.zeros((len(th), 3))
    depth = np.zeros((len(th), 3))
    Wf = np.zeros((len(th), 3, 3))
    for _ in range(int(T / dt)):
        c, s = np.cos(th), np.sin(th)
        cx = c[:, None] * P[None, :, 0] - s[:, None] * P[None, :, 1] + t[:, :1]
        cy = s[:, None] * P[None, :, 0] + c[:, None] * P[None, :, 1] + t[:, 1:]
        depth = np.column_stack([cy[:, 0], -cx[:, 1], -cx[:, 2]])
        mag = STIFFNESS * np.maximum(depth, 0.0)
        # fixel 1 pushes the robot along −y, fixels 2 and 3 along +x
        fx = mag[:, 1] + mag[:, 2]
        fy = -mag[:, 0]
        mz = cx[:, 0] * (-mag[:, 0]) - cy[:, 1] * mag[:, 1] - cy[:, 2] * mag[:, 2]
        f = np.column_stack([fx, fy, mz])
        v = V0 + f @ A.T
        t = t + dt * np.column_stack([v[:, 0] - v[:, 2] * t[:, 1], v[:, 1] + v[:, 2] * t[:, 0]])
        th = th + dt * v[:, 2]
        Wf = np.zeros((len(th), 3, 3))
        Wf[:, :, 0] = np.column_stack([np.zeros_like(th), -np.ones_like(th), -cx[:, 0]])
        Wf[:, :, 1] = np.column_stack([np.ones_like(th), np.zeros_like(th), -cy[:, 1]])
        Wf[:, :, 2] = np.column_stack([np.ones_like(th), np.zeros_like(th), -cy[:, 2]])
    return t, th, depth, v, Wf


def at_rest(v: np.ndarray) -> np.ndarray:
    """Per start: the fixture has stopped (|v| < 10⁻³ |v0|)."""
    return np.asarray(np.linalg.norm(v, axis=1) < 1e-3 * np.linalg.norm(V0))


def converged(A: np.ndarray, seed: int = 0, n: int = 4) -> np.ndarray:
    """Per start: all three fixels in contact and the fixture at rest."""
    t, th = _starts(n, seed)
    _, _, depth, v, _ = simulate(A, t, th)
    return np.all(depth > 0, axis=1) & at_rest(v)


def test_appendix_a_design_aligns_from_every_start() -> None:
    rep = design_geometry(GEO)
    assert rep.unit.passed
    t, th = _starts(6, 0)
    tf, thf, depth, v, Wf = simulate(rep.A, t, th)
    assert np.all(depth > 0) and at_rest(v).all()
    # every start ends in the same pose: the fixture is aligned to the corner
    assert np.ptp(tf, axis=0).max() < 1e-6 and np.ptp(thf) < 1e-6
    assert abs(thf[0]) < 0.01
    # the resting fixel forces c solve the equilibrium v0 + A W c = 0 (W at the final
    # pose), all positive: the fixel-force resolution of eq. 73–74
    c = -np.linalg.solve(Wf[0], np.linalg.solve(rep.A, V0))
    np.testing.assert_allclose(STIFFNESS * depth[0], c, rtol=1e-4)
    assert np.all(c > 0)


def test_designs_passing_the_tests_align() -> None:
    rng = np.random.default_rng(4)
    alphas = [propose_alpha(GEO, objective=o) for o in ("passivity", "eig", "friction")]
    while len(alphas) < 4:
        a = rng.uniform(0.2, 1.0, 9)
        if design(GEO.W, [-0.01, 0.02, 0.0], a, spacing=GEO.spacing).unit.passed:
            alphas.append(a)
    for a in alphas:
        rep = design(GEO.W, [-0.01, 0.02, 0.0], a, spacing=GEO.spacing)
        assert rep.unit.passed
        assert converged(rep.A, seed=1).all(), a


def test_violating_test_2_can_jam_the_alignment() -> None:
    """With α_23 < 0 a force at fixel 3 pulls the robot off fixel 2 (w_2ᵀ A w_3 > 0):
    the fixture comes to rest on fixels 1 and 3 with fixel 2 off the block."""
    a = np.array([1.0, 0.0, 1.65, 0.0, 1.0, -1.0, 0.2, 0.0, 1.0])
    rep = design(GEO.W, [-0.01, 0.02, 0.0], a, spacing=GEO.spacing)
    assert rep.unit.t2.failing() == [(2, 3)] and rep.unit.t3.passed
    t, th = _starts(4, 2)
    _, _, depth, v, _ = simulate(rep.A, t, th)
    assert at_rest(v).all()
    assert np.all(depth[:, 0] > 0) and np.all(depth[:, 2] > 0)
    assert np.all(depth[:, 1] < 0)
