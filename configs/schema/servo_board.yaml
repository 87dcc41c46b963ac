# Parameter schema of the servo board (VME board 1): encoder read, velocity
# observer, PD / PID / velocity / direct-torque joint loops, torque limits.
# Joint vectors are ordered (q1, q2, q4).  Defaults hold the arm of the thesis
# alignment experiment (section 5). The velocity-loop gain of VELOCITY mode is
# not a parameter here: every /sequencer/command carries it (the sequencer's
# g_v or k_v), so the gain that acts is the one the sequencer's check accepted.
servo_board:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: base tick of the lock-step graph (the plant's servo_period)
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: the board runs every period_ticks base ticks (the plant reads its torques every tick)
    min: 1
    max: 1
    read_only: true
  timing:
    type: string
    default: lockstep
    choices: [lockstep, wallclock]
    description: lockstep (stamped inputs of tick k) or wallclock (timer, latest inputs)
    read_only: true
  real_time_factor:
    type: double
    default: 1.0
    units: '1'
    description: sim seconds per wall second in wallclock timing
    min: 1.0e-3
    max: 1000.0
    read_only: true
  command_input:
    type: bool
    default: true
    description: read /sequencer/command (lag 1); false runs initial_mode forever without a sequencer
    read_only: true
  initial_mode:
    type: string
    default: hold
    choices: [hold, zero]
    description: >-
      command used before the sequencer's first command (and for ever when command_input is false):
      hold = PD hold of the first encoder reading with pd_kp, pd_kd; zero = zero torque (mode OFF)
  command_timeout_ticks:
    type: integer
    default: 50
    units: ticks
    description: wallclock timing only, a command older than this many ticks gives zero torque
    min: 1
  stall_timeout:
    type: double
    default: 5.0
    units: s
    description: wall time without a tick before a stall is reported on /diagnostics
    min: 0.01
    read_only: true
  encoder_offset:
    type: double_array
    default: [0.0, 0.0, 0.0]
    units: rad
    description: subtracted from the encoder angles to give the joint angles q
    length: 3
    read_only: true
  observer_inertia:
    type: double_array
    default: [10.8, 2.36, 0.0235]
    units: kg·m²
    description: >-
      rigid inertia the velocity observer assumes, motor plus link, per joint: (1 + 1.5) H_ii of the
      AdeptOne model at the 90 degree elbow (the plant's drive inertia ratio 1.5)
    min: 1.0e-6
    length: 3
  observer_bandwidth:
    type: double_array
    default: [150.0, 150.0, 150.0]
    units: rad/s
    description: velocity observer bandwidth per joint (triple pole at exp(-bandwidth T))
    min: 1.0e-3
    max: 5000.0
    length: 3
  pd_kp:
    type: double_array
    default: [4300.0, 950.0, 40.0]
    units: N·m/rad
    description: >-
      PD (and hold) position gain per joint (about 20, 20 and 41 rad/s on observer_inertia; joint 4 is
      stiffer against its static friction)
    min: 0.0
    length: 3
  pd_kd:
    type: double_array
    default: [300.0, 66.0, 1.3]
    units: N·m·s/rad
    description: PD (and hold) velocity gain per joint (damping ratio about 0.7)
    min: 0.0
    length: 3
  pid_kp:
    type: double_array
    default: [4300.0, 950.0, 40.0]
    units: N·m/rad
    description: PID position gain per joint
    min: 0.0
    length: 3
  pid_ki:
    type: double_array
    default: [20000.0, 4000.0, 185.0]
    units: N·m/(rad·s)
    description: PID integral gain per joint
    min: 0.0
    length: 3
  pid_kd:
    type: double_array
    default: [300.0, 66.0, 1.3]
    units: N·m·s/rad
    description: PID velocity gain per joint
    min: 0.0
    length: 3
  pid_integral_limit:
    type: double_array
    default: [50.0, 20.0, 2.0]
    units: N·m
    description: bound on the PID integral torque per joint
    min: 1.0e-6
    length: 3
  torque_limit:
    type: double_array
    default: [150.0, 60.0, 8.0]
    units: N·m
    description: motor torque limit per joint (the board clips every command here)
    min: 1.0e-6
    length: 3
  velocity_limit:
    type: double_array
    default: [6.0, 8.0, 10.0]
    units: rad/s
    description: >-
      safety guard: an observed joint speed above this trips the board (zero torque on every joint,
      latched until ~/reset_safety); the AdeptOne's joint speed limits of configs/adeptone.urdf
    min: 1.0e-6
    length: 3
  joint_lower:
    type: double_array
    default: [-2.64, -2.59, -4.66]
    units: rad
    description: >-
      safety guard: a joint below this and still moving down trips the board (latched zero torque);
      about 3 degrees inside the AdeptOne's joint ranges of configs/adeptone.urdf
    length: 3
  joint_upper:
    type: double_array
    default: [2.64, 2.59, 4.66]
    units: rad
    description: safety guard, as joint_lower for the upper end of each joint's range
    length: 3
  peer_nodes:
    type: string_array
    default: ["/plant", "/sequencer"]
    description: >-
      nodes this board needs (full names): once one leaves the graph the board commands zero torque on every joint and reports it (empty: no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    units: s
    min: 0.01
    max: 10.0
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
