# Simulated AdeptOne plant (fg_nodes.core.plant.PlantParams).  SI units throughout;
# joint triples are (joint 1, joint 2, joint 4), link-side.  See docs/plant.md.
plant:
  ros__parameters:
    # --- time ---------------------------------------------------------------
    servo_period: 0.001            # s, servo tick T (1 kHz)
    substeps: 20                   # integration substeps per tick (20 kHz)
    # --- robot --------------------------------------------------------------
    urdf: ""                       # '' = configs/adeptone.urdf
    joint3_position: 0.0           # m, locked quill
    initial_configuration: [-0.35, 1.75, -1.4]   # rad; fixture frame parallel to base_link
    # --- drives (two-inertia model) -------------------------------------------
    # FIT (the one free constant): J_m,i = drive_inertia_ratio * H_ii(q_ref).
    # Table I (thesis sec. 3.2): products Gv*GA = 2.5 chatter for (125, 0.02),
    # (500, 0.005), (12.5, 0.2); 1.25 is stable for (125, 0.01), (250, 0.005),
    # (12.5, 0.1).  Simulated on this plant (joint 1 under tau = Gv(GA tau_e - w),
    # joints 2, 4 servo-held, the plate pressed on a block face through the joint 4
    # axis), the chatter threshold is ~1.33 * ratio: ratio 1.0 -> 1.25..1.6,
    # 1.5 -> 1.75..2.0 (Gv 12.5), 2.0..2.25 (Gv 125, 250), 1.75..2.25 (Gv 500),
    # 2.2 -> 2.75..3.0.  ratio = 1.5 puts the limit at ~2.0, between the stable and
    # chattering rows for every split, as the thesis reports ("approximately 2.0").
    drive_inertia_ratio: 1.5
    drive_reference_configuration: [0.0, 1.5707963267948966, 0.0]   # rad, q_ref (90 deg elbow)
    drive_stiffness: [2.0e4, 6.0e3, 60.0]      # N m/rad, motor-to-link coupling
    drive_damping: [120.0, 30.0, 0.3]          # N m s/rad
    torque_limit: [150.0, 60.0, 8.0]           # N m
    torque_bandwidth: [0.0, 0.0, 0.0]          # Hz, current loop; 0 = ideal
    # --- friction on the motor side (joint 4 the sticky one) -------------------
    friction_coulomb: [3.0, 2.0, 0.3]          # N m
    friction_static: [4.5, 3.0, 0.8]           # N m, breakaway (>= Coulomb)
    friction_viscous: [1.0, 0.5, 0.02]         # N m s/rad
    # --- JR3 body and channels ------------------------------------------------
    jr3_stiffness_force: 2.0e6                 # N/m (softened from a real JR3, see docs)
    jr3_stiffness_torque: 5.0e3                # N m/rad
    jr3_damping_force: 100.0                   # N s/m
    jr3_damping_torque: 0.3                    # N m s/rad
    jr3_full_scale: [200.0, 200.0, 400.0, 20.0, 20.0, 20.0]   # N, N·m at 16384 counts
    jr3_coupling: [1.0, 0.02, -0.01, 0.0, 0.01, 0.0,
                   -0.015, 1.0, 0.0, 0.01, 0.0, -0.01,
                   0.01, 0.0, 1.0, 0.0, -0.02, 0.0,
                   0.0, 0.01, 0.0, 1.0, 0.015, 0.0,
                   0.0, 0.0, 0.02, -0.01, 1.0, 0.01,
                   0.01, -0.01, 0.0, 0.0, 0.0, 1.0]   # raw = C * decoupled counts
    jr3_offset: [120.0, -85.0, 300.0, 40.0, -60.0, 15.0]   # counts
    jr3_noise: [1.5, 1.5, 2.0, 1.0, 1.0, 1.0]              # counts (1 sigma)
    jr3_adc_limit: 32767                       # counts, A/D saturation
    noise_seed: 12345
    gravity: 9.81                              # m/s^2
    # --- encoders -------------------------------------------------------------
    encoder_counts_per_rev: [1048576.0, 1048576.0, 262144.0]
    # --- fixture and contact --------------------------------------------------
    # fixels (fixture frame, m): Appendix A geometry x 0.05 m spacing:
    # fixel 1 (-1, 0) pushed -y, fixels 2, 3 (0, 1), (0, 2) pushed +x.
    fixel_positions: [-0.05, 0.0, 0.0, 0.05, 0.0, 0.10]
    fixel_radius: 0.005                        # m
    contact_stiffness: 1.5e6                   # N/m per fixel
    contact_damping: 50.0                      # N s/m per fixel
    contact_relaxation: 0.0                    # elastic sheaths (viscoelastic: part that relaxes)
    contact_relaxation_time: 1.0               # s
    contact_friction: 0.05                     # rolling plastic sheath on iron
    contact_friction_velocity: 0.002           # m/s
    # block corner (x, y, theta) in base_link; block = [-Lx, 0] x [0, Ly] in its frame.
    # Section 5.2 misalignment: rotated 0.06 rad from the start orientation; moving
    # along v0 = (-0.01, 0.02) m/s, fixel 1 first touches the -y face after ~1.2 s,
    # 3.9 cm from its converged position.
    block_pose: [0.40597, 0.25381, 0.06]
    block_size: [0.15, 0.10]                   # m
    # --- the other environment: a rectangular peg on the fixture, a slot (docs/contact.md) ---
    environment: fixels                        # fixels | slot
    peg_size: [0.04, 0.08]                     # m, width and length
    peg_pose: [0.08, 0.0, 3.141592653589793]   # tip face's middle (m) in the fixture frame, axis tip->root (rad)
    slot_pose: [0.4, 0.2, 0.0]                 # mouth's middle (m) in base_link, frame angle (rad; y out of the slot)
    slot_size: [0.042, 0.04]                   # m, width and depth
    # --- endpoint push (hand push of sections 3.4, 4.4); push_start < 0 = off ---
    push_start: -1.0                           # s
    push_rate: 2.0                             # N/s
    push_peak: 0.0                             # N
    push_hold: .inf                            # s at peak, then released
    push_direction: [1.0, 0.0]                 # base_link
    push_point: [0.0, 0.0]                     # m, fixture frame
