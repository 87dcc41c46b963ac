# Parameter schema of the mobile plant: the mobile field robot (a planar 3-DOF arm on a
# vehicle with compliant suspension, fg_nodes.core.mobile) standing on ground that
# oscillates about the vehicle's rest point (the mobile robot paper's artificial base
# oscillation). The robot itself (links, vehicle, tires, payload) is the robot file's
# (configs/mobile/robot.yaml), which the mobile servo board reads as its model too.
mobile_plant:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: control period and lock-step base tick (the mobile servo board's)
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: base ticks per plant tick (the plant defines the base tick, 1)
    min: 1
    max: 1
    read_only: true
  timing:
    type: string
    default: lockstep
    choices: [lockstep, wallclock]
    description: "lockstep: step when the torques of the previous tick are in; wallclock: step on a wall timer with the latest torques"
    read_only: true
  real_time_factor:
    type: double
    default: 1.0
    units: '1'
    description: sim seconds per wall second (wallclock timing only)
    min: 1.0e-3
    max: 1000.0
    read_only: true
  robot:
    type: string
    default: ""
    description: the robot file (YAML, a 'robot' mapping of MobileParams); '' = configs/mobile/robot.yaml
    read_only: true
  substeps:
    type: integer
    default: 10
    min: 1
    max: 1000
    description: semi-implicit integration substeps per tick
    read_only: true
  torque_limit:
    type: double_array
    length: 3
    default: [10000.0, 10000.0, 10000.0]
    min: 0.0
    units: N·m
    description: the joints' actuators saturate at +-torque_limit (a saturated tick is reported as WARN); the paper states no limit, and the default is the mobile servo board's clip, which none of the paper's runs reach
    read_only: true
  initial_joint_angles:
    type: double_array
    length: 3
    default: [0.7853981633974483, -1.5707963267948966, 0.7853981633974483]
    units: rad
    description: the arm's joint angles at the start (theta1-theta3), the vehicle at rest under it
    read_only: true
  base_amplitude:
    type: double
    default: 0.03490658503988659
    min: 0.0
    max: 0.5
    units: rad
    description: amplitude of the ground's angle about the vehicle's rest point (the paper's pitch, 2 deg)
    read_only: true
  base_frequency:
    type: double
    default: 1.0
    min: 1.0e-3
    max: 1000.0
    units: Hz
    description: frequency of the base oscillation
    read_only: true
  base_ramp:
    type: double
    default: 1.0
    min: 0.0
    max: 100.0
    units: s
    description: time over which the oscillation's amplitude rises (a half-cosine) from the start
    read_only: true
  sensor_noise:
    type: double_array
    length: 3
    default: [0.0, 0.0, 0.0]
    min: 0.0
    description: white noise (1 sigma) on each of the vehicle sensor's x, y, theta readings and their derivatives (m, rad, per s and s^2)
    read_only: true
  sensor_resolution:
    type: double_array
    length: 3
    default: [1.0e-5, 1.0e-5, 1.0e-5]
    min: 0.0
    description: resolution the vehicle sensor's x, y, theta readings and derivatives are rounded to (0 = none)
    read_only: true
  sensor_seed:
    type: integer
    default: 0
    min: 0
    description: seed of the vehicle sensor's noise
    read_only: true
  publish_clock:
    type: bool
    default: true
    description: publish /clock (the graph's sim time); false for a second plant in the same graph, whose ticks follow the same grid
    read_only: true
  tip_wrench_input:
    type: bool
    default: false
    description: "read the wrench on the tip from mobile/tip_wrench (geometry_msgs/WrenchStamped, robot frame, lag 1: the object it holds) and publish the tip's pose and velocity on mobile/tip_state"
    read_only: true
  max_ticks:
    type: integer
    default: 0
    min: 0
    units: ticks
    description: stop after this tick; 0 = run until shut down
  stall_timeout:
    type: double
    default: 5.0
    min: 0.01
    units: s
    description: wall time without a tick before a stall is reported on /diagnostics
    read_only: true
  peer_nodes:
    type: string_array
    default: [/mobile_servo_board]
    description: node whose torques drive the plant; once it leaves the graph the plant applies zero torque and steps at real time (empty - no watch)
    read_only: true
  start_after:
    type: string_array
    default: []
    description: full names of nodes (a recorder) whose subscriptions to every topic this board publishes (but /rosout and /parameter_events) hold its first tick; a launch that records its run names its recorder (empty - start at once)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    min: 0.01
    max: 10.0
    units: s
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
