# Parameter schema of the plant node, generated from PlantParams.field_info()
# by fg_nodes.boards.plant.write_plant_schema; do not edit by hand.
plant:
  servo_period: {type: double, default: 0.001, units: s, description: servo tick T; the plant advances
      by T per step(), min: 0.0, read_only: true}
  substeps: {type: integer, default: 20, units: '1', description: integration substeps per servo tick,
    min: 1, read_only: true}
  urdf: {type: string, default: '', units: '', description: robot description path; '' = configs/adeptone.urdf,
    read_only: true}
  joint3_position: {type: double, default: 0.0, units: m, description: locked position of the prismatic
      joint 3, read_only: true}
  initial_configuration:
    type: double_array
    default: [-0.35, 1.75, -1.4]
    units: rad
    description: start joint angles (q1, q2, q4)
    length: 3
    read_only: true
  drive_inertia_ratio: {type: double, default: 1.5, units: '1', description: 'motor-side / link-side inertia
      J_m,i / H_ii(q_ref): sets the passive force-feedback limit; fitted to Table I (see docs/plant.md)',
    min: 0.0, read_only: true}
  drive_reference_configuration:
    type: double_array
    default: [0.0, 1.5707963267948966, 0.0]
    units: rad
    description: q_ref at which H_ii is taken for the ratio
    length: 3
    read_only: true
  drive_stiffness:
    type: double_array
    default: [20000.0, 6000.0, 60.0]
    units: N·m/rad
    description: motor-to-link coupling stiffness per joint
    min: 0.0
    length: 3
    read_only: true
  drive_damping:
    type: double_array
    default: [120.0, 30.0, 0.3]
    units: N·m·s/rad
    description: motor-to-link coupling damping per joint
    min: 0.0
    length: 3
    read_only: true
  torque_limit:
    type: double_array
    default: [150.0, 60.0, 8.0]
    units: N·m
    description: motor torque limit per joint
    min: 0.0
    length: 3
    read_only: true
  torque_bandwidth:
    type: double_array
    default: [0.0, 0.0, 0.0]
    units: Hz
    description: first-order current-loop bandwidth per joint; 0 = ideal
    min: 0.0
    length: 3
    read_only: true
  friction_coulomb:
    type: double_array
    default: [3.0, 2.0, 0.3]
    units: N·m
    description: Coulomb friction per joint
    min: 0.0
    length: 3
    read_only: true
  friction_static:
    type: double_array
    default: [4.5, 3.0, 0.8]
    units: N·m
    description: static (breakaway) friction per joint, >= Coulomb
    min: 0.0
    length: 3
    read_only: true
  friction_viscous:
    type: double_array
    default: [1.0, 0.5, 0.02]
    units: N·m·s/rad
    description: viscous friction per joint
    min: 0.0
    length: 3
    read_only: true
  jr3_stiffness_force: {type: double, default: 2000000.0, units: N/m, description: planar translational
      stiffness of the JR3, min: 0.0, read_only: true}
  jr3_stiffness_torque: {type: double, default: 5000.0, units: N·m/rad, description: torsional (z) stiffness
      of the JR3, min: 0.0, read_only: true}
  jr3_damping_force: {type: double, default: 100.0, units: N·s/m, description: translational structural
      damping of the JR3, min: 0.0, read_only: true}
  jr3_damping_torque: {type: double, default: 0.3, units: N·m·s/rad, description: torsional structural
      damping of the JR3, min: 0.0, read_only: true}
  jr3_full_scale:
    type: double_array
    default: [200.0, 200.0, 400.0, 20.0, 20.0, 20.0]
    units: N, N, N, N·m, N·m, N·m
    description: load giving 16384 decoupled counts on (fx, fy, fz, mx, my, mz)
    min: 0.0
    length: 6
    read_only: true
  jr3_coupling:
    type: double_array
    default: [1.0, 0.02, -0.01, 0.0, 0.01, 0.0, -0.015, 1.0, 0.0, 0.01, 0.0, -0.01, 0.01, 0.0, 1.0, 0.0,
      -0.02, 0.0, 0.0, 0.01, 0.0, 1.0, 0.015, 0.0, 0.0, 0.0, 0.02, -0.01, 1.0, 0.01, 0.01, -0.01, 0.0,
      0.0, 0.0, 1.0]
    units: '1'
    description: '6x6 row-major coupling matrix: raw = C · decoupled counts (the board inverts it)'
    length: 36
    read_only: true
  jr3_offset:
    type: double_array
    default: [120.0, -85.0, 300.0, 40.0, -60.0, 15.0]
    units: counts
    description: raw channel offsets
    length: 6
    read_only: true
  jr3_noise:
    type: double_array
    default: [1.5, 1.5, 2.0, 1.0, 1.0, 1.0]
    units: counts
    description: raw channel white-noise standard deviation
    min: 0.0
    length: 6
    read_only: true
  jr3_adc_limit: {type: integer, default: 32767, units: counts, description: raw A/D saturation (±), read_only: true}
  noise_seed: {type: integer, default: 12345, units: '', description: seed of the sensor noise generator,
    read_only: true}
  gravity: {type: double, default: 9.81, units: m/s², description: 'gravity along -z (loads the JR3 fz,
      mx, my only)', min: 0.0, read_only: true}
  encoder_counts_per_rev:
    type: double_array
    default: [1048576.0, 1048576.0, 262144.0]
    units: counts/rev
    description: motor encoder resolution per joint
    min: 0.0
    length: 3
    read_only: true
  fixel_positions:
    type: double_array
    default: [-0.05, 0.0, 0.0, 0.05, 0.0, 0.1]
    units: m
    description: fixel centres (x1, y1, x2, y2, x3, y3) in the fixture frame
    length: 6
    read_only: true
  fixel_radius: {type: double, default: 0.005, units: m, description: radius of the fixel sheaths, min: 0.0,
    read_only: true}
  contact_stiffness: {type: double, default: 1500000.0, units: N/m, description: penalty stiffness of
      one fixel contact, min: 0.0, read_only: true}
  contact_damping: {type: double, default: 50.0, units: N·s/m, description: penalty damping of one fixel
      contact, min: 0.0, read_only: true}
  contact_relaxation: {type: double, default: 0.0, units: '1', description: 'part of a fixel contact''s
      stiffness that relaxes under a held load (a viscoelastic plastic sheath, standard linear solid;
      0: elastic)', min: 0.0, read_only: true}
  contact_relaxation_time: {type: double, default: 1.0, units: s, description: relaxation time of the
      viscoelastic part of a fixel contact, min: 0.0, read_only: true}
  contact_friction: {type: double, default: 0.05, units: '1', description: Coulomb coefficient of a fixel
      (rolling sheath), min: 0.0, read_only: true}
  contact_friction_velocity: {type: double, default: 0.002, units: m/s, description: slip speed at which
      fixel friction reaches μ·f_n (regularisation), min: 0.0, read_only: true}
  block_pose:
    type: double_array
    default: [0.40597, 0.25381, 0.06]
    units: m, m, rad
    description: block corner frame (x, y, θ) in base_link
    length: 3
    read_only: true
  block_size:
    type: double_array
    default: [0.15, 0.1]
    units: m
    description: 'block extent (Lx, Ly): occupies [-Lx, 0] x [0, Ly] in its frame'
    min: 0.0
    length: 2
    read_only: true
  environment: {type: string, default: fixels, units: '', description: 'what the fixture meets: fixels
      (the thesis'' three fixels against the block) or slot (a chamfer-free rectangular peg on the fixture,
      inserted into a slot)', read_only: true}
  peg_size:
    type: double_array
    default: [0.04, 0.08]
    units: m
    description: 'slot environment: the peg''s width and length'
    min: 0.0
    length: 2
    read_only: true
  peg_pose:
    type: double_array
    default: [0.08, 0.0, 3.141592653589793]
    units: m, m, rad
    description: 'slot environment: the middle of the peg''s tip face (x, y) in the fixture frame and
      the direction from its tip to its root (rad from the fixture''s x axis)'
    length: 3
    read_only: true
  slot_pose:
    type: double_array
    default: [0.4, 0.2, 0.0]
    units: m, m, rad
    description: 'slot environment: the middle of the slot''s mouth (x, y) in base_link and the angle
      of the slot frame, whose y axis points out of the slot'
    length: 3
    read_only: true
  slot_size:
    type: double_array
    default: [0.042, 0.04]
    units: m
    description: 'slot environment: the slot''s width and depth'
    min: 0.0
    length: 2
    read_only: true
  push_start: {type: double, default: -1.0, units: s, description: start time of the endpoint push; <
      0 disables it, read_only: false}
  push_rate: {type: double, default: 2.0, units: N/s, description: ramp rate of the push force, min: 0.0,
    read_only: false}
  push_peak: {type: double, default: 0.0, units: N, description: peak push force (ramp saturates there),
    min: 0.0, read_only: false}
  push_hold: {type: double, default: -1.0, units: s, description: 'time the push is held at its peak,
      then released; < 0 = held forever', read_only: false}
  push_direction:
    type: double_array
    default: [1.0, 0.0]
    units: '1'
    description: push direction (x, y) in base_link
    length: 2
    read_only: false
  push_point:
    type: double_array
    default: [0.0, 0.0]
    units: m
    description: point of application (x, y) in the fixture frame
    length: 2
    read_only: false
  tick_period: {type: double, default: 0.001, units: s, description: lock-step base tick; must equal servo_period,
    min: 1.0e-06, read_only: true}
  period_ticks: {type: integer, default: 1, units: '1', description: 'base ticks per plant tick (the plant
      defines the base tick: 1)', min: 1, max: 1, read_only: true}
  timing:
    type: string
    default: lockstep
    units: ''
    description: 'lockstep: step when the torques of the previous tick are in; wallclock: step on a wall
      timer with the latest torques'
    choices: [lockstep, wallclock]
    read_only: true
  real_time_factor: {type: double, default: 1.0, units: '1', description: sim seconds per wall second
      (wallclock timing only), min: 0.001, max: 1000.0, read_only: true}
  max_ticks: {type: integer, default: 0, units: ticks, description: stop after this tick; 0 = run until
      shut down, min: 0}
  stall_timeout: {type: double, default: 5.0, units: s, description: wall time without a tick before a
      stall is reported on /diagnostics, min: 0.01, read_only: true}
  peer_nodes:
    type: string_array
    default: [/servo_board]
    units: ''
    description: 'node whose motor torques drive the plant; once it leaves the graph the plant applies
      zero torque and keeps integrating at real time (empty: no watch)'
    read_only: true
  start_after:
    type: string_array
    default: []
    units: ''
    description: 'full names of nodes (a recorder) whose subscriptions to every topic the plant publishes
      (but /rosout and /parameter_events) hold its first tick; a launch that records its run names its
      recorder (empty: start at once)'
    read_only: true
  peer_poll_period: {type: double, default: 0.25, units: s, description: wall-time period of the graph
      poll that detects a lost peer node, min: 0.01, max: 10.0, read_only: true}
