# Parameter schema of the mobile sequencer: plans the mobile arm's motion (a hold, or a
# reach from start_angles to target_angles), sends its set points with the servo law to
# the mobile servo board, and guards the vehicle against tipping over: its ZMP guard
# (fg_nodes.core.mobile.ZmpGuard) paces the motion so that the predicted zero-moment
# point stays inside the footprint less zmp_margin, slowing and, where no pace is safe,
# stopping it (the mobile robot paper's eq. 21).
mobile_sequencer:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: control period and lock-step base tick (the mobile plant's)
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: the sequencer runs every period_ticks base ticks (the servo reads its command every tick)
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
  robot:
    type: string
    default: ""
    description: the robot file the guard's model is built from (YAML, a 'robot' mapping of MobileParams); '' = configs/mobile/robot.yaml
    read_only: true
  kp:
    type: double_array
    length: 3
    default: [80.0, 110.0, 150.0]
    min: 0.0
    units: 1/s^2
    description: the servo law's PID proportional gains, sent with every set point (the paper's Table 1)
    read_only: true
  kd:
    type: double_array
    length: 3
    default: [7.0, 6.0, 9.0]
    min: 0.0
    units: 1/s
    description: the servo law's PID derivative gains, sent with every set point
    read_only: true
  ki:
    type: double_array
    length: 3
    default: [1.0, 1.0, 1.0]
    min: 0.0
    units: 1/s^3
    description: the servo law's PID integral gains, sent with every set point
    read_only: true
  ddc:
    type: bool
    default: true
    description: the servo law's dynamic disturbance compensation, sent with every set point
    read_only: true
  motion:
    type: string
    default: hold
    choices: [hold, reach]
    description: "hold: keep start_angles; reach: move from start_angles to target_angles (a smoothstep over motion_duration from motion_start)"
    read_only: true
  start_angles:
    type: double_array
    length: 3
    default: [0.7853981633974483, -1.5707963267948966, 0.7853981633974483]
    units: rad
    description: the joint angles the motion starts from (the mobile plant's initial_joint_angles)
    read_only: true
  target_angles:
    type: double_array
    length: 3
    default: [0.7853981633974483, -1.5707963267948966, 0.7853981633974483]
    units: rad
    description: the joint angles a reach ends at
    read_only: true
  motion_start:
    type: double
    default: 0.5
    min: 0.0
    units: s
    description: plan time at which the reach starts
    read_only: true
  motion_duration:
    type: double
    default: 2.0
    min: 1.0e-3
    units: s
    description: plan time the reach takes at full pace
    read_only: true
  guard:
    type: bool
    default: true
    description: the tip-over guard paces the motion (false - the plan runs at full pace whatever the ZMP)
    read_only: true
  zmp_margin:
    type: double
    default: 0.05
    min: 0.0
    units: m
    description: the band the predicted ZMP must stay in - the footprint less this on either side
    read_only: true
  guard_ramp_time:
    type: double
    default: 0.2
    min: 1.0e-3
    units: s
    description: time the guard takes to bring the pace from stop to full
    read_only: true
  guard_replan:
    type: double
    default: 0.02
    min: 1.0e-3
    units: s
    description: how often the guard chooses the pace
    read_only: true
  guard_horizon:
    type: double
    default: 0.3
    min: 1.0e-3
    units: s
    description: how far ahead the guard predicts the ZMP after a stop
    read_only: true
  status_period_ticks:
    type: integer
    default: 10
    min: 1
    description: ticks between /mobile/sequencer_status messages
    read_only: true
  stall_timeout:
    type: double
    default: 5.0
    min: 0.01
    units: s
    description: wall time without a tick before a stall is reported on /diagnostics
    read_only: true
  peer_nodes:
    type: string_array
    default: [/mobile_plant, /mobile_servo_board]
    description: nodes the sequencer depends on; a lost one is reported on /diagnostics (empty - no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    min: 0.01
    max: 10.0
    units: s
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
