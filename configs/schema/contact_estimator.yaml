# Parameter schema of the contact estimator: the contact state (0-5) of a held rectangular
# object at a similarly shaped insertion site, from the force/torque reading and the
# object's pose (fg_nodes.core.contact_state.estimate; the mobile robot paper's Figs. 5-11).
contact_estimator:
  tick_period:
    type: double
    default: 0.001
    units: s
    description: base tick of the lock-step graph
    min: 1.0e-6
    max: 1.0
    read_only: true
  period_ticks:
    type: integer
    default: 1
    description: the estimator runs every period_ticks base ticks
    min: 1
    max: 1000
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
  object_width:
    type: double
    default: 0.1
    min: 1.0e-4
    units: m
    description: the held object's width
  object_height:
    type: double
    default: 0.3
    min: 1.0e-4
    units: m
    description: the held object's height, from its bottom face to the sensor at its top
  object_mass:
    type: double
    default: 2.0
    min: 0.0
    units: kg
    description: the held object's mass (its weight is taken out of the reading)
  gravity:
    type: double
    default: 9.81
    min: 0.0
    units: m/s^2
    description: gravity
  site_depth:
    type: double
    default: 0.2
    min: 1.0e-4
    units: m
    description: the insertion site's depth below its surface
  surface_y:
    type: double
    default: 0.0
    units: m
    description: the height of the site's surface (world y)
  friction_angle:
    type: double
    default: 0.19739555984988075
    min: 0.0
    max: 1.5
    units: rad
    description: the contacts' friction angle (atan of the friction coefficient; default atan 0.2)
  force_noise:
    type: double
    default: 0.5
    min: 1.0e-6
    units: N
    description: the force reading's noise (1 sigma), below which a force counts as none
  moment_noise:
    type: double
    default: 0.05
    min: 1.0e-6
    units: N·m
    description: the moment reading's noise (1 sigma)
  length_scale:
    type: double
    default: 0.005
    min: 1.0e-6
    units: m
    description: how far a contact may lie from where its state puts it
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
    description: nodes the estimator depends on; a lost one is reported on /diagnostics (empty - no watch)
    read_only: true
  peer_poll_period:
    type: double
    default: 0.25
    min: 0.01
    max: 10.0
    units: s
    description: wall-time period of the graph poll that detects a lost peer node
    read_only: true
