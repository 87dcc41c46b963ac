# Parameter schema of the JR3 board (VME board 2): raw A/D counts -> decoupled,
# tared, filtered wrench in the sensor frame and in base_link.
# Defaults match the plant's JR3 model (configs/plant.yaml): decoupling_matrix =
# inverse of the plant's jr3_coupling C, full_scale = the plant's jr3_full_scale,
# so the decoupled wrench equals the transmitted one to within noise and A/D
# quantization.
jr3_board:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: base tick of the lock-step graph (the plant's servo_period)
    min: 1.0e-6
    max: 1.0
  period_ticks:
    type: integer
    default: 1
    description: the board runs every period_ticks base ticks
    min: 1
    max: 1000
  timing:
    type: string
    default: lockstep
    choices: [lockstep, wallclock]
    description: lockstep (stamped inputs of tick k) or wallclock (timer, latest inputs)
  real_time_factor:
    type: double
    default: 1.0
    description: sim seconds per wall second in wallclock timing
    min: 1.0e-3
    max: 1000.0
  decoupling_matrix:
    type: double_array
    length: 36
    description: vendor decoupling matrix D, 6x6 row-major (decoupled counts per raw count)
    default: [
      0.99959919102, -0.0199940238882, 0.0101918656032, 0.000102003392392, -0.00979368464902, -0.000102003392392,
      0.0148970518671, 0.999902038572, 0.000148890678634, -0.0099989804657, 3.99200188682e-06, 0.0099989804657,
      -0.00999005716737, 0.000195822931104, 0.999498361745, 0.000198910612163, 0.0200868841474, -0.000198910612163,
      -0.000153421575794, -0.00999593240489, 0.000298300792156, 0.99995004182, -0.0149917503957, 4.99581799081e-05,
      0.000296737141505, -0.000205865388917, -0.0199859799295, 0.00999653230434, 0.999447365045, -0.00999653230434,
      -0.00984702139152, 0.0101989606246, -0.000100429749245, -0.000101009838581, 9.7976766509e-05, 1.00010100984]
  full_scale:
    type: double_array
    length: 6
    min: 1.0e-6
    units: N, N, N, N·m, N·m, N·m
    description: load at full_scale_counts decoupled counts per channel (fx, fy, fz, mx, my, mz)
    default: [200.0, 200.0, 400.0, 20.0, 20.0, 20.0]
  full_scale_counts:
    type: integer
    default: 16384
    min: 2
    description: decoupled counts at full-scale load
  adc_limit:
    type: integer
    default: 32767
    min: 1
    description: A/D saturation count; a raw channel at or beyond it is reported as saturated
  filter_cutoff_hz:
    type: double
    default: 125.0
    min: 1.0e-3
    units: Hz
    description: cutoff of filter stage 0; stage k has filter_cutoff_hz / 4**k
  filter_stages:
    type: integer
    default: 6
    min: 1
    max: 12
    description: number of cascaded first-order low-pass stages
  filter_stage:
    type: integer
    default: 0
    min: -1
    max: 11
    description: filter stage whose output is published (-1 = unfiltered)
  tare_samples:
    type: integer
    default: 200
    min: 1
    max: 1000000
    description: raw samples (ticks) averaged by a tare
  tare_on_start:
    type: bool
    default: true
    description: tare over the first tare_samples ticks (arm at rest) before publishing tared wrenches
  peer_nodes:
    type: string_array
    default: ["/plant", "/servo_board"]
    description: >-
      nodes this board needs (full names): a lost one is reported on /diagnostics (empty: no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    units: s
    min: 0.01
    max: 10.0
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
