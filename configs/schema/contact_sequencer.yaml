# Parameter schema of the contact sequencer: insertion of a held object into its site by
# feeling the way (fg_nodes.core.insertion.InsertionStrategy; the mobile robot paper's
# surrogate sensing): down in the direction of least resistance from the estimated
# contact state, a slide over the slot from a corner on the surface, a turn back to the
# site's orientation, until the estimator names the object on the site's floor.
contact_sequencer:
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
    description: the sequencer runs every period_ticks base ticks (the rig reads its command every tick)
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
  site_guess:
    type: double
    default: 0.003
    units: m
    description: the rough x of the site (as a camera saw it before the object hid it)
  object_width:
    type: double
    default: 0.1
    min: 1.0e-4
    units: m
    description: the held object's width
  speed:
    type: double
    default: 0.05
    min: 0.0
    units: m/s
    description: the insertion speed, down
  slide:
    type: double
    default: 0.01
    min: 0.0
    units: m/s
    description: the slide along the surface while a corner sits on it
  turn_gain:
    type: double
    default: 2.0
    min: 0.0
    units: 1/s
    description: the turn back to the site's orientation, per rad of tilt
  preload:
    type: double
    default: 0.2
    min: 0.0
    max: 1.0
    units: '1'
    description: the share of a push into an estimated contact kept, so the contact stays loaded
  settle_steps:
    type: integer
    default: 20
    min: 1
    description: the insertion ends when four fifths of the last settle_steps estimates name state 5
  feel:
    type: bool
    default: true
    description: use the estimated contacts (false - straight down, the strategy without surrogate sensing)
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
