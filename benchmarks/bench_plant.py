"""Plant speed on this machine: servo ticks and integration substeps per second, beside
MuJoCo's ``mj_step`` on a comparable model.

Run: ``python benchmarks/bench_plant.py [--seconds S]``.  Prints one line per case
(free motion and fixels pressed on the block, at 10 and 20 substeps per tick) with
simulated-to-wall-clock ratio; the full experiment needs ~10–20 s at 1 kHz.

The comparison model (MuJoCo, the ``bench`` extra, benchmarks only): the three revolute
joints of the arm with the plant's link masses and joint placements, the fixel plate as
a planar body (x, y, yaw) held to the last link by a soft weld (the JR3), three
cylindrical fixels and the block, the plant's 50 µs substep, semi-implicit Euler. Both
loops are driven from Python, one call per step; the ratio is our substep's time over
``mj_step``'s.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from fg_nodes.cli.bench import record_figure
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


MJCF = """
<mujoco model="planar_scara">
  <option timestep="{dt}" integrator="Euler"/>
  <worldbody>
    <body name="link1" pos="0 0 0.877">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.23 0 0" mass="16" diaginertia="0.2 0.6 0.6"/>
      <body name="link2" pos="0.425 0 0">
        <joint name="j2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.214 0 -0.008" mass="9.8" diaginertia="0.1 0.3 0.3"/>
        <body name="link4" pos="0.375 0 -0.2">
          <joint name="j4" type="hinge" axis="0 0 1"/>
          <inertial pos="0 0 0.0365" mass="1.85" diaginertia="0.01 0.01 0.01"/>
        </body>
      </body>
    </body>
    <body name="plate" pos="0.8 0 0.677">
      <joint name="px" type="slide" axis="1 0 0"/>
      <joint name="py" type="slide" axis="0 1 0"/>
      <joint name="pz" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="0.4" diaginertia="0.0013 0.0013 0.0013"/>
      <geom type="cylinder" pos="0.05 0.03 0" size="0.005 0.01" contype="1" conaffinity="2"/>
      <geom type="cylinder" pos="0.05 -0.03 0" size="0.005 0.01" contype="1" conaffinity="2"/>
      <geom type="cylinder" pos="-0.03 0.05 0" size="0.005 0.01" contype="1" conaffinity="2"/>
    </body>
    <geom type="box" pos="{block_x} 0 0.677" size="0.05 0.1 0.02" contype="2" conaffinity="1"/>
  </worldbody>
  <equality>
    <weld body1="link4" body2="plate" solref="0.002 1"/>
  </equality>
</mujoco>
"""


def mujoco_steps_per_second(contact: bool, dt: float, seconds: float) -> tuple[float, int] | None:
    """``mj_step`` calls per wall second on the comparison model and its contact count,
    or None without MuJoCo. ``contact``: the block overlaps two fixels by 0.5 mm."""
    try:
        import mujoco
    except ImportError:
        return None
    block_x = 0.8 + 0.05 + 0.005 + 0.05 - 0.0005 if contact else 5.0
    model = mujoco.MjModel.from_xml_string(MJCF.format(dt=dt, block_x=block_x))
    data = mujoco.MjData(model)
    if not contact:
        data.qfrc_applied[:3] = [20.0, 5.0, 0.5]
    for _ in range(200):
        mujoco.mj_step(model, data)
    n = max(1, round(seconds / dt))
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(model, data)
    return n / (time.perf_counter() - t0), int(data.ncon)


def main() -> int:
    """Print the benchmark table; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per case")
    args = ap.parse_args()
    base = PlantParams()
    free = base.replace(block_pose=(5.0, 5.0, 0.0))
    contact, tau_c = _contact_params(base)
    print(f"{'case':<22}{'substeps':>9}{'ticks/s':>12}{'substeps/s':>13}{'x real time':>13}")
    ours: dict[str, float] = {}
    for key, name, p, tau in (
        ("free", "free motion", free, np.array([20.0, 5.0, 0.5])),
        ("contact", "2 fixels on the block", contact, tau_c),
    ):
        for sub in (10, 20):
            ticks, subs = bench(p.replace(substeps=sub), tau, args.seconds)
            print(f"{name:<22}{sub:>9}{ticks:>12.0f}{subs:>13.0f}{ticks * p.servo_period:>13.2f}")
            if sub == base.substeps:
                ours[key] = subs
                record_figure(f"plant_{key}_substeps_s", subs, "substeps/s")
    dt = base.servo_period / base.substeps
    for key, name in (("free", "free motion"), ("contact", "fixels on the block")):
        got = mujoco_steps_per_second(key == "contact", dt, args.seconds / 4)
        if got is None:
            print("MuJoCo is not installed (pip install -e '.[bench]'): no comparison")
            break
        rate, ncon = got
        ratio = rate / ours[key]
        record_figure(f"mujoco_{key}_steps_s", rate, "steps/s")
        record_figure(f"plant_vs_mujoco_{key}", ratio, "x")
        print(
            f"MuJoCo mj_step, {name} ({ncon} contacts): {rate:,.0f} steps/s;"
            f" our substep takes {ratio:.2f}x as long"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
