# JR3 board parameters (ros__parameters layout, SI units).
#
# A JR3 six-axis force/torque sensor as read by the JR3 board: raw channels are
# A/D counts in the order (fx, fy, fz, mx, my, mz); +/-16384 counts is full
# scale. wrench = (full_scale / full_scale_counts) * (decoupling_matrix @ (raw - bias)).
# The decoupling matrix is the vendor calibration: close to identity with a few
# per cent of cross-coupling, the force-to-moment terms the largest.
jr3_board:
  ros__parameters:
    # 6x6 row-major, dimensionless (decoupled counts per raw count)
    decoupling_matrix: [
       1.01370,  0.00023, -0.00135, -0.00451,  0.01723,  0.01010,
       0.00618,  0.97312, -0.01328,  0.01125, -0.00759, -0.00250,
       0.01475, -0.01565,  0.98972, -0.01267,  0.02148, -0.00036,
       0.01532, -0.02053, -0.02464,  0.98895,  0.01077, -0.00283,
       0.00133, -0.03280, -0.01875,  0.00965,  1.00784, -0.00630,
      -0.01091, -0.02170,  0.01311, -0.00471, -0.00299,  1.02722]
    # loads at full-scale count: fx, fy, fz (N), mx, my, mz (N*m)
    full_scale: [100.0, 100.0, 200.0, 10.0, 10.0, 10.0]
    full_scale_counts: 16384
    # cascaded low-pass filters, stage k has cutoff filter_cutoff_hz / 4**k
    # (125, 31.25, 7.81, 1.95, 0.49, 0.12 Hz); filter_stage -1 reports unfiltered data
    filter_cutoff_hz: 125.0
    filter_stages: 6
    filter_stage: 0
    # sensing origin relative to the joint-4 flange frame (m), as in adeptone.urdf
    # (flange_to_jr3); sensor axes rotated about z from the flange axes by sensor_yaw (rad)
    sensor_offset: [0.0, 0.0, -0.03]
    sensor_yaw: 0.0
    # number of raw samples averaged by a tare
    tare_samples: 200
