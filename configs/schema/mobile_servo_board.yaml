# Parameter schema of the mobile servo board: the mobile field robot's joint servo, a PID
# through the arm's model with gravity compensation and, switchable while running, dynamic
# disturbance compensation (DDC: the vehicle's measured motion fed forward through the
# augmented model, the mobile robot paper's eq. 9-16). Its model of the robot is the robot
# file's (configs/mobile/robot.yaml), the file the mobile plant simulates.
mobile_servo_board:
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
  robot:
    type: string
    default: ""
    description: the robot file the controller's model is built from (YAML, a 'robot' mapping of MobileParams); '' = configs/mobile/robot.yaml
    read_only: true
  ddc:
    type: bool
    default: true
    description: dynamic disturbance compensation on (the vehicle's measured motion in the model) or off (the vehicle taken at rest in its static attitude)
  kp:
    type: double_array
    length: 3
    default: [80.0, 110.0, 150.0]
    min: 0.0
    units: 1/s^2
    description: PID proportional gains per joint (the paper's Table 1), as joint accelerations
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
  set_point:
    type: double_array
    length: 3
    default: [0.7853981633974483, -1.5707963267948966, 0.7853981633974483]
    units: rad
    description: the joint angles held when no command is read (command_input false) and before the first command
  command_input:
    type: bool
    default: false
    description: read the set point from /mobile/command (JointSetPoint, lag 1) instead of holding set_point
    read_only: true
  wrench_input:
    type: bool
    default: false
    description: "read the wrist's force/torque sensor on mobile/ft_sensor (geometry_msgs/WrenchStamped, robot frame, lag 0) and carry its wrench in the torques (the J^T F of eq. 9)"
    read_only: true
  force_axes:
    type: double_array
    length: 3
    default: [0.0, 0.0, 0.0]
    min: 0.0
    max: 1.0
    description: "the task directions (x, y, phi of the robot's frame) held under force control, 1 each, 0 under position control (hybrid control; needs wrench_input)"
  force_setpoint:
    type: double_array
    length: 3
    default: [0.0, 0.0, 0.0]
    units: N, N, N·m
    description: the force the hand is to apply to what it holds along the force-controlled directions (robot frame)
  force_kp:
    type: double_array
    length: 3
    default: [1.0, 1.4, 1.4]
    min: 0.0
    units: '1'
    description: proportional force gains per joint on the force error in joint space (Table 1)
  force_ki:
    type: double_array
    length: 3
    default: [0.5, 0.5, 0.5]
    min: 0.0
    units: 1/s
    description: integral force gains per joint (Table 1)
  torque_limit:
    type: double_array
    length: 3
    default: [10000.0, 10000.0, 10000.0]
    min: 0.0
    units: N·m
    description: joint torques are clipped to +-torque_limit (a clipped tick is reported as WARN); the paper states no limit, and the default clips none of its Table 2 runs (DDC asks for up to 4.9 kN·m at 100 Hz)
  stall_timeout:
    type: double
    default: 5.0
    min: 0.01
    units: s
    description: wall time without a tick before a stall is reported on /diagnostics
    read_only: true
  peer_nodes:
    type: string_array
    default: [/mobile_plant]
    description: nodes the board depends on; once one leaves the graph the board commands zero torque for good (empty - no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    min: 0.01
    max: 10.0
    units: s
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
