# JR3 board parameters (ros__parameters layout, SI units).
#
# A JR3 six-axis force/torque sensor as read by the JR3 board: raw channels are
# A/D counts in the order (fx, fy, fz, mx, my, mz); +/-16384 counts is full
# scale. wrench = (full_scale / full_scale_counts) * (decoupling_matrix @ (raw - bias)).
# The decoupling matrix is the vendor calibration: close to identity with a few
# per cent of cross-coupling. It is the inverse of the simulated sensor's coupling
# matrix (configs/plant.yaml jr3_coupling) and the full scale is the plant's, so the
# board reads the plant's wrench to within noise and A/D quantization.
jr3_board:
  ros__parameters:
    # 6x6 row-major, dimensionless (decoupled counts per raw count)
    decoupling_matrix: [
       0.99959919102, -0.0199940238882, 0.0101918656032, 0.000102003392392, -0.00979368464902, -0.000102003392392,
       0.0148970518671, 0.999902038572, 0.000148890678634, -0.0099989804657, 3.99200188682e-06, 0.0099989804657,
      -0.00999005716737, 0.000195822931104, 0.999498361745, 0.000198910612163, 0.0200868841474, -0.000198910612163,
      -0.000153421575794, -0.00999593240489, 0.000298300792156, 0.99995004182, -0.0149917503957, 4.99581799081e-05,
       0.000296737141505, -0.000205865388917, -0.0199859799295, 0.00999653230434, 0.999447365045, -0.00999653230434,
      -0.00984702139152, 0.0101989606246, -0.000100429749245, -0.000101009838581, 9.7976766509e-05, 1.00010100984]
    # loads at full-scale count: fx, fy, fz (N), mx, my, mz (N*m)
    full_scale: [200.0, 200.0, 400.0, 20.0, 20.0, 20.0]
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
