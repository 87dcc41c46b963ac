"""Plant speed on this machine: servo ticks and integration substeps per second.

Run: ``python benchmarks/bench_plant.py [--seconds S]``.  Prints one line per case
(free motion and fixels pressed on the block, at 10 and 20 substeps per tick) with
simulated-to-wall-clock ratio; the full experiment needs ~10–20 s at 1 kHz.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from fg_nodes.core.plant import PlantParams
from fg_nodes.loaders import build_plant


def _contact_params(base: PlantParams) -> tuple[PlantParams, np.ndarray]:
    probe = build_plant(base.replace(block_pose=(5.0, 5.0, 0.0)))
    x, y, th = probe.ground_truth().fixture_pose
    r = base.fixel_radius
    c, s = math.cos(th), math.sin(th)
    lx, ly = -r - 1e-6, 0.02
    p = base.replace(block_pose=(x + c * lx - s * ly, y + s * lx + c * ly, th))
    J = probe.arm.jacobian(base.initial_configuration)
    tau = J.T @ np.array([-30.0 * c, -30.0 * s, 0.0])
    return p, tau


def bench(params: PlantParams, tau: np.ndarray, seconds: float) -> tuple[float, float]:
    """Return (servo ticks per wall second, substeps per wall second)."""
    plant = build_plant(params)
    n = round(seconds / params.servo_period)
    t0 = time.perf_counter()
    for _ in range(n):
        plant.step(params.servo_period, tau)
        plant.encoder_counts()
        plant.jr3_raw()
    wall = time.perf_counter() - t0
    return n / wall, n * params.substeps / wall


def main() -> int:
    """Print the benchmark table; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per case")
    args = ap.parse_args()
    base = PlantParams()
    free = base.replace(block_pose=(5.0, 5.0, 0.0))
    contact, tau_c = _contact_params(base)
    print(f"{'case':<22}{'substeps':>9}{'ticks/s':>12}{'substeps/s':>13}{'x real time':>13}")
    for name, p, tau in (
        ("free motion", free, np.array([20.0, 5.0, 0.5])),
        ("2 fixels on the block", contact, tau_c),
    ):
        for sub in (10, 20):
            ticks, subs = bench(p.replace(substeps=sub), tau, args.seconds)
            print(f"{name:<22}{sub:>9}{ticks:>12.0f}{subs:>13.0f}{ticks * p.servo_period:>13.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
