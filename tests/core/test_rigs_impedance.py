"""The impedance rig (section 4.4): NAC realises a desired damping, accommodation sticks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fg_nodes.impedance import (
    CASES,
    ideal_response,
    impedance_once,
    read_impedance_bag,
    relative_rms,
    write_impedance_bag,
)


@pytest.mark.slow
def test_nac_follows_the_ideal_damping_and_accommodation_sticks(tmp_path: Path) -> None:
    k, b = CASES["damping"]
    for kind, bound in (("nac", 0.1), ("accommodation", None)):
        run = impedance_once(kind, "damping", duration=2.5)
        bag = write_impedance_bag(run, tmp_path / kind)
        t, q, f = read_impedance_bag(bag)
        # the bag holds the run: every tick's angles and sensed wrench
        assert len(t) == len(run.t)
        np.testing.assert_allclose(q, run.q, atol=1e-12)
        np.testing.assert_allclose(f, run.sensed, atol=1e-9)
        ideal = ideal_response(t, q, f, k, b)
        assert np.ptp(ideal[:, 1]) > 0.02  # the push moves the passive system
        dev = relative_rms(q, ideal)
        if bound is not None:
            assert dev < bound, dev
        else:  # the same damping on the motors cannot break the joints' friction
            assert np.ptp(q[:, :2], axis=0).max() < 1e-4 and dev > 0.9
