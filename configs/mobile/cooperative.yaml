# Two mobile robots inserting a truss segment into a slanted stage (the mobile robot paper's
# second test, Figs. 12-16; fg_nodes.core.cooperative.CooperativeSetup). Read by the
# cooperative graph's boards: both mobile plants and servo boards take `robot`, the
# truss_stage board the segment, the stage and the grasps, the coop_sequencer the task and
# the estimator. SI units, angles in rad unless the key says deg; see docs/cooperative.md.
robot:                         # both robots: Table 1's arm, the paper's vehicle
  link_lengths: [0.813, 0.508, 0.508]
  link_masses: [5.0, 3.0, 3.0]
  link_inertias: [0.523, 0.360, 0.360]
  vehicle_mass: 100.0
  vehicle_inertia: 1.0
  tires: [[-0.4, -0.3], [0.4, -0.3]]
  tire_stiffness: [100000.0, 100000.0]
  tire_damping: [500.0, 500.0]
  mount: [0.0, 0.2]
  payload: 0.0                 # the segment is the load
  gravity: 9.81
segment:                       # the paper's 2 kg and 0.21 kg m^2; a uniform bar, 1.12 m long
  mass: 2.0
  inertia: 0.21
  width: 0.05                  # ours (the paper gives none)
stage:
  slant_deg: 6.0               # the paper's slant: the socket's axis 84 deg from horizontal
  mouth_x: 1.143               # the socket's mouth in the world (the master's base at 0)
  mouth_y: -0.017
  width: 0.056                 # the socket, ours: 6 mm wider than the segment
  depth: 0.1
  mu: 0.2
  stiffness: 100000.0          # contact penalty, N/m
  damping: 600.0               # N s/m
  slip_velocity: 0.002         # m/s
grasp:                         # each hand's compliant wrist
  stiffness: 5000.0
  damping: 50.0
  rot_stiffness: 3000.0
  rot_damping: 10.0
task:
  base_distance: 2.5           # the paper's: the slave's base 2.5 m from the master's
  start: [0.015, 0.08]         # the segment's bottom middle at the start, stage frame
  start_beta: 0.0              # upright
  site_guess: 0.0              # where the plan believes the socket is, along the stage
  speed: 0.02                  # down the socket's axis
  slide: 0.01                  # along the stage while a corner sits on it
  slave_share: 0.5             # of the segment's weight: the slave's vertical force set point
  plan_period: 0.01
estimator:
  force_noise: 0.5
  moment_noise: 0.05
