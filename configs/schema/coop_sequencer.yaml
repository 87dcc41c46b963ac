# Parameter schema of the cooperative sequencer: the master's plan for inserting the
# truss segment (fg_nodes.core.cooperative.CooperativePlan): every plan period it names
# the contact state from both wrists' wrenches, moves the segment's desired pose in the
# direction of least resistance (the insertion strategy and the accommodation law) and
# sends each robot the joint set point of its grip, with the servo law (Table 1's gains,
# DDC on or off). The task, its start and its strategy are the task file's.
coop_sequencer:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: base tick of the lock-step graph (the mobile plants')
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: "base ticks per tick of this board (1: every tick)"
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
  task:
    type: string
    default: ""
    description: the task file (YAML, configs/mobile/cooperative.yaml's sections); '' = configs/mobile/cooperative.yaml
    read_only: true
  robots:
    type: string_array
    default: [/robot_a, /robot_b]
    description: the namespaces of the master and the slave robot (their mobile_plant and mobile_servo_board)
    read_only: true
  ddc:
    type: bool
    default: true
    description: the servo law both robots are commanded with - dynamic disturbance compensation on or off
  kp:
    type: double_array
    length: 3
    default: [80.0, 110.0, 150.0]
    min: 0.0
    units: 1/s^2
    description: PID proportional gains per joint (Table 1), commanded to both servo boards
  kd:
    type: double_array
    length: 3
    default: [7.0, 6.0, 9.0]
    min: 0.0
    units: 1/s
    description: PID derivative gains per joint (Table 1)
  ki:
    type: double_array
    length: 3
    default: [1.0, 1.0, 1.0]
    min: 0.0
    units: 1/s^3
    description: PID integral gains per joint (Table 1)
  feel:
    type: bool
    default: true
    description: use the estimated contacts (false - straight down the socket's axis, the strategy without surrogate sensing)
  status_every:
    type: integer
    default: 10
    min: 1
    description: plan periods between /truss/insertion_status reports (and one when the insertion ends)
  stall_timeout:
    type: double
    default: 5.0
    min: 0.01
    units: s
    description: wall time without a tick before a stall is reported on /diagnostics
    read_only: true
  peer_nodes:
    type: string_array
    default: []
    description: nodes the board depends on; a lost one is reported on /diagnostics (empty - no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    min: 0.01
    max: 10.0
    units: s
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
