# Parameter schema of the contact rig: the quasi-static contact model of a held rectangular
# object at a similarly shaped insertion site (fg_nodes.core.contact_state.PegAtSite) put in
# each of the six contact states in turn, its force/torque reading published with the
# sensor's noise, for the contact estimator (the mobile robot paper's Figs. 5-11). It owns
# sim time and paces itself on the estimator's answers.
contact_rig:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: lock-step base tick (one reading per tick)
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: base ticks per rig tick (the rig defines the base tick, 1)
    min: 1
    max: 1
    read_only: true
  timing:
    type: string
    default: lockstep
    choices: [lockstep, wallclock]
    description: "lockstep: the next reading once the estimator answered the last; wallclock: on a wall timer"
    read_only: true
  real_time_factor:
    type: double
    default: 1.0
    units: '1'
    description: sim seconds per wall second (wallclock timing only)
    min: 1.0e-3
    max: 1000.0
    read_only: true
  object_width:
    type: double
    default: 0.1
    min: 1.0e-4
    units: m
    description: the held object's width
    read_only: true
  object_height:
    type: double
    default: 0.3
    min: 1.0e-4
    units: m
    description: the held object's height, from its bottom face to the sensor at its top
    read_only: true
  object_mass:
    type: double
    default: 2.0
    min: 0.0
    units: kg
    description: the held object's mass
    read_only: true
  gravity:
    type: double
    default: 9.81
    min: 0.0
    units: m/s^2
    description: gravity
    read_only: true
  site_width:
    type: double
    default: 0.104
    min: 1.0e-4
    units: m
    description: the insertion site's width (the object's plus the clearance)
    read_only: true
  site_depth:
    type: double
    default: 0.2
    min: 1.0e-4
    units: m
    description: the insertion site's depth
    read_only: true
  site_x:
    type: double
    default: 0.0
    units: m
    description: the middle of the insertion site along x (world)
    read_only: true
  friction:
    type: double
    default: 0.2
    min: 0.0
    units: '1'
    description: the contacts' Coulomb friction coefficient
    read_only: true
  stiffness:
    type: double
    default: 200000.0
    min: 1.0
    units: N/m
    description: each contact's penalty stiffness
    read_only: true
  contact_depth:
    type: double
    default: 0.0005
    min: 1.0e-6
    max: 0.005
    units: m
    description: how deep each contact of the states' poses is pressed
    read_only: true
  noise:
    type: double
    default: 0.01
    min: 0.0
    max: 1.0
    units: '1'
    description: the reading's white noise (1 sigma) as a fraction of the sensor's limits (Fig. 11's abscissa)
    read_only: true
  force_limit:
    type: double
    default: 200.0
    min: 1.0e-3
    units: N
    description: the sensor's force limit (each axis)
    read_only: true
  moment_limit:
    type: double
    default: 20.0
    min: 1.0e-3
    units: N·m
    description: the sensor's moment limit
    read_only: true
  seed:
    type: integer
    default: 0
    min: 0
    description: seed of the reading's noise
    read_only: true
  motion:
    type: string
    default: states
    choices: [states, insert]
    description: "states: the object put in each of states in turn (paced by /contact/state); insert: the object moved by the commanded twist on /contact/command through the compliant wrist, from start"
    read_only: true
  start:
    type: double_array
    length: 3
    default: [0.008, 0.02, 0.03]
    description: "insert: the object's start pose: x, y of its bottom face's middle (m) and its angle (rad)"
    read_only: true
  compliance:
    type: double_array
    length: 2
    min: 0.0
    default: [0.0002, 0.005]
    description: "insert: the wrist's compliance, m/s per N and rad/s per N·m"
    read_only: true
  max_ticks:
    type: integer
    default: 6000
    min: 1
    units: ticks
    description: "insert: stop after this tick"
  samples:
    type: integer
    default: 100
    min: 1
    max: 1000000
    description: readings per state
    read_only: true
  states:
    type: integer_array
    default: [0, 1, 2, 3, 4, 5]
    description: the states the object is put in, in order, samples readings each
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
    default: [/contact_estimator]
    description: the node whose answers pace the rig (insert - the node that commands it); once it leaves the graph the rig steps at real time (empty - no watch)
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
