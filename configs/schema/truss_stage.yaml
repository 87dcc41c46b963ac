# Parameter schema of the truss stage: the truss segment two mobile robots hold through
# compliant grasps, and the slanted stage it is inserted into (fg_nodes.core.cooperative:
# the segment's planar dynamics with the stage's penalty contacts, the grasps' wrenches on
# both tips and the wrists' force/torque sensors). The segment, the stage and the grasps
# are the task file's.
truss_stage:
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
  substeps:
    type: integer
    default: 10
    min: 1
    max: 1000
    description: integration substeps of the segment per tick
    read_only: true
  sensor_noise:
    type: double_array
    length: 3
    default: [0.0, 0.0, 0.0]
    min: 0.0
    units: N, N, N·m
    description: white noise (1 sigma) on each wrist sensor's F_x, F_y, M_z
    read_only: true
  sensor_seed:
    type: integer
    default: 0
    min: 0
    description: seed of the wrist sensors' noise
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
