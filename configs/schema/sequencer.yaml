# Parameter schema of the sequencer (VME board 3): step sequences, the force
# strategy v_cmd = n v0 + A f_e through NAC or accommodation, completion and
# failure detection, fixel-force resolution.
#
# Defaults: the thesis' alignment run (section 5.2) on this plant, SI units.
# * accommodation_matrix = 0.002 x the Appendix A design in SI
#   (fg design --velocity-scale 0.05: alpha of wrenches2.m, unit-consistent
#   scaling c_v = spacing = 0.05 m, c_m = 20 /m). The Appendix A design unscaled
#   gives G_A(q4,q4) = 54 at the start pose; the factor 0.002 puts
#   G_A = J^-1 A J^-T at (0.0011, 0.0063, 0.109) on (q1, q2, q4), so the thesis'
#   g_v = 126 can be kept on joints 1 and 2 (products 0.14 and 0.80 < 1.8)
#   and A keeps every Peshkin-Schimmels test (a positive multiple of a valid A
#   is valid).
# * g_v = [126, 126, 6]: the thesis' G_v = 126 on the direct-drive joints 1, 2
#   ("joints 1 and 2 correspond to x and y"); joint 4 (H44 ~ 0.009 kg m^2) gets
#   6 N m s/rad, product 0.65.
# * b_des = [33, 33, 0.33]: the thesis' B_des = 33 N s/m on x and y; on the
#   rotation 33 N s/m x (0.1 m)^2, the lever of the farthest fixel.
#   k_v = [126, 126, 6] the inner velocity gain (the same as g_v).
# Check with fg stability on these parameters.
#
# On the earlier setup (configs/plant.yaml's block and start pose, Cartesian NAC;
# docs/alignment.md) these defaults do not align. The experiments run the thesis'
# laws on the fitted setup of configs/thesis/alignment.yaml, which sets the joint-
# space NAC (B_des = 33 per joint on joints 1, 2), the base twist and joint 4's gains
# on top of these defaults (docs/fidelity.md). The designed NAC of the earlier
# experiment is configs/experiments/designed_nac.yaml.
sequencer:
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
  sequence:
    type: string
    default: alignment
    description: sequence name (configs/sequences/<name>.yaml) or path of a sequence YAML file
  autostart:
    type: bool
    default: true
    description: start the sequence at the first tick (else wait for ~/start)
  controller:
    type: string
    default: nac
    choices: [nac, accommodation]
    description: force-strategy controller of the align step
  accommodation_matrix:
    type: double_array
    length: 9
    units: (m/s)/N, (m/s)/(N·m), (rad/s)/N, (rad/s)/(N·m)
    description: accommodation matrix A (3x3 row-major over x, y, theta_z) of v_cmd = n v0 + A f_e
    default: [0.0005, 0.00028, 0.006, 0.000135, 0.000115, 0.0007, 0.006, 0.0036, 0.08]
  nominal_twist:
    type: double_array
    length: 3
    units: m/s, m/s, rad/s
    description: nominal twist v0 of the fixture origin in base_link
    default: [-0.01, 0.02, 0.0]
  nominal_twist_multiple:
    type: integer
    default: 1
    min: 1
    max: 6
    description: n, the multiple of v0 commanded
  g_v:
    type: double_array
    length: 3
    min: 0.0
    scalar: true
    units: N·m·s/rad
    description: >-
      accommodation velocity gain G_v per joint (q1, q2, q4) of eq. 24, sent with every command as the
      servo board's velocity-loop gain; one double gives every joint the thesis' single G_v
    default: [126.0, 126.0, 6.0]
  b_des:
    type: double_array
    length: 3
    min: 0.0
    scalar: true
    units: N·s/m, N·s/m, N·m·s/rad
    description: >-
      NAC desired damping B_des per task axis (x, y, theta_z); one double b gives the thesis' single
      B_des: (b, b, b l^2) with l the farthest fixel's distance from the fixture origin (0.1 m:
      33 -> 0.33)
    default: [33.0, 33.0, 0.33]
  k_v:
    type: double_array
    length: 3
    min: 0.0
    scalar: true
    units: N·m·s/rad
    description: >-
      NAC inner velocity gain K_v per joint of eq. 66, sent with every command as the servo board's
      velocity-loop gain; one double gives every joint the same
    default: [126.0, 126.0, 6.0]
  k_des:
    type: double_array
    length: 3
    min: 0.0
    units: N/m, N/m, N·m/rad
    description: NAC desired stiffness K_des per task axis (0 = pure damping)
    default: [0.0, 0.0, 0.0]
  nac_space:
    type: string
    default: cartesian
    choices: [cartesian, joint]
    description: NAC impedance law, Cartesian f_imp = B_des (v_cmd - J w) (eq. 60) or joint space (eq. 68, b_des per joint)
  nac_admittance:
    type: string
    default: additive
    choices: [additive, designed]
    description: NAC velocity command v0 + A f_e (additive, the thesis; robot admittance A + B_des^-1) or v0 + (A - B_des^-1) f_e (designed; robot admittance A)
  nac_compensation_time_constant:
    type: double
    default: 0.0
    min: 0.0
    max: 10.0
    units: s
    description: with nac_admittance designed, low-pass time constant of the B_des^-1 f_e compensation (0 = none; an impact then meets the additive law's compliance)
  max_stable_gain:
    type: double
    default: 1.8
    min: 0.0
    description: maximum stable torque-feedback gain product G_v G_A (the plant's fitted limit ~2.0)
  allow_unstable_gains:
    type: bool
    default: false
    description: accept gain sets whose force-feedback product exceeds max_stable_gain
  joint_configuration:
    type: double_array
    length: 3
    units: rad
    description: configuration for the stability check before the first /joint_states (the start pose)
    default: [-0.35, 1.75, -1.4]
  fixel_positions:
    type: double_array
    length: 6
    units: m
    description: fixel positions (x, y) in the fixture frame, fixels 1..3
    default: [-0.05, 0.0, 0.0, 0.05, 0.0, 0.10]
  fixel_normals:
    type: double_array
    length: 6
    description: direction of each fixel's contact force on the robot, fixture frame
    default: [0.0, -1.0, 1.0, 0.0, 1.0, 0.0]
  completion_force:
    type: double
    default: 0.5
    min: 1.0e-6
    units: N
    description: every resolved fixel force must reach this for completion
  fixel_friction:
    type: double
    default: 0.0
    min: 0.0
    units: '1'
    description: >-
      friction coefficient assumed at the fixels for completion: each fixel's force is taken as the
      smallest one that, with friction up to this times it at every fixel, explains the sensed
      wrench (0 = the thesis' frictionless W^-1 f_e, eq. 74; friction at one fixel can then read as
      force at another)
  completion_speed:
    type: double
    default: 0.002
    min: 1.0e-9
    units: m/s
    description: fixture speed below which the arm counts as at rest
  completion_hold:
    type: double
    default: 0.2
    min: 0.0
    units: s
    description: the completion condition must hold this long
  timeout:
    type: double
    default: 15.0
    min: 1.0e-3
    units: s
    description: an align step longer than this fails (timeout)
  insert_peg_size:
    type: double_array
    length: 2
    default: [0.04, 0.08]
    min: 1.0e-4
    units: m
    description: "insert steps: the peg's width and length (the plant's peg_size)"
  insert_peg_pose:
    type: double_array
    length: 3
    default: [0.08, 0.0, 3.141592653589793]
    units: m, m, rad
    description: "insert steps: the middle of the peg's tip face in the fixture frame and its axis from tip to root (the plant's peg_pose)"
  insert_slot_guess:
    type: double_array
    length: 3
    default: [0.5, 0.22, 1.5707963267948966]
    units: m, m, rad
    description: "insert steps: where the robot believes the slot's mouth is (x, y in base_link) and the slot frame's angle (its y axis out of the slot)"
  insert_slot_depth:
    type: double
    default: 0.04
    min: 1.0e-4
    units: m
    description: "insert steps: the slot's depth"
  insert_friction:
    type: double
    default: 0.2
    min: 0.0
    units: '1'
    description: "insert steps: the friction coefficient the contact-state estimator assumes"
  insert_compliance:
    type: double_array
    length: 2
    default: [0.002, 0.02]
    min: 0.0
    units: m/s per N, rad/s per N·m
    description: "insert steps: the diagonal accommodation matrix A of the force strategy (translation, rotation)"
  insert_speed:
    type: double
    default: 0.02
    min: 0.0
    units: m/s
    description: "insert steps: the strategy's speed into the slot"
  insert_slide:
    type: double
    default: 0.03
    min: 0.0
    units: m/s
    description: "insert steps: the strategy's slide along the surface while a corner sits on it"
  insert_every:
    type: integer
    default: 10
    min: 1
    units: ticks
    description: "insert steps: ticks between two contact-state estimates"
  insert_force_noise:
    type: double
    default: 0.1
    min: 1.0e-6
    units: N
    description: "insert steps: the force noise of the JR3's wrench the contact-state estimator assumes"
  insert_moment_noise:
    type: double
    default: 0.01
    min: 1.0e-6
    units: N·m
    description: "insert steps: the moment noise of the JR3's wrench the contact-state estimator assumes"
  insert_feel:
    type: bool
    default: true
    description: "insert steps: move in the direction of least resistance from the estimated contact state (false - straight down the slot's axis, a constant nominal twist)"
  force_limit:
    type: double
    default: 80.0
    min: 1.0e-3
    units: N
    description: >-
      safety guard: a sensed |(f_x, f_y)| above this, in any step or none, trips the sequencer (the
      sequence fails, the arm backs off by back_off_distance and holds, latched until ~/reset_safety)
  back_off_distance:
    type: double
    default: 0.005
    min: 0.0
    max: 0.05
    units: m
    description: >-
      after a force-limit or chatter trip the hold pose is moved this far along the sensed force,
      away from the contact (0: hold where the trip found the arm)
  chatter_window:
    type: double
    default: 0.1
    min: 1.0e-3
    units: s
    description: sliding window of the chatter detector
  chatter_rate:
    type: double
    default: 50.0
    min: 1.0e-3
    units: Hz
    description: sign-reversal rate of the wrench's sample differences counted as chatter
  chatter_amplitude:
    type: double
    default: 0.5
    min: 1.0e-9
    units: N
    description: RMS of the wrench's sample differences above which reversals count as chatter
  chatter_hold:
    type: double
    default: 0.6
    min: 0.0
    units: s
    description: the chatter condition must persist this long (an impact bounce decays within ~0.35 s)
  status_period:
    type: double
    default: 0.01
    min: 0.0
    units: s
    description: /sequencer/status is published on every state change and at this period (0 = every tick)
  peer_nodes:
    type: string_array
    default: ["/plant", "/servo_board", "/jr3_board"]
    description: >-
      nodes this board needs (full names): once one leaves the graph the sequence fails naming it and the board commands zero torque (empty: no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    units: s
    min: 0.01
    max: 10.0
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
