# Parameters of the host (the Sun host): the experiment configuration, pushed to the boards.
# The experiment parameters mirror the sequencer's names; when configs/schema/sequencer.yaml
# declares one of them, the host takes the sequencer's type, default and range for it.
host:
  controller:
    type: string
    default: nac
    choices: [nac, accommodation]
    description: force strategy run by the sequencer; selects g_v or k_v as the servo board's velocity_gain
  accommodation_matrix:
    type: double_array
    default: [0.0028125, -0.00159375, -0.0075, -0.00159375, 0.00180625, 0.00425, -0.0075, 0.00425, 0.03]
    length: 9
    units: (m/s)/N, (m/s)/(N·m), (rad/s)/N, (rad/s)/(N·m)
    description: accommodation matrix A (3x3 row-major over x, y, theta_z)
  nominal_twist:
    type: double_array
    default: [-0.01, 0.02, 0.0]
    length: 3
    units: m/s, m/s, rad/s
    description: nominal twist v0 (x, y, theta_z)
  nominal_twist_multiple:
    type: integer
    default: 1
    min: 1
    max: 6
    description: multiple n of the nominal twist actually commanded (n v0)
  g_v:
    type: double_array
    default: [126.0, 126.0, 0.5]
    length: 3
    min: 0.0
    max: 1.0e+4
    units: N·m·s/rad
    description: accommodation velocity gain G_v per joint (q1, q2, q4)
  k_v:
    type: double_array
    default: [126.0, 126.0, 0.5]
    length: 3
    min: 0.0
    max: 1.0e+4
    units: N·m·s/rad
    description: NAC inner velocity gain K_v per joint (q1, q2, q4)
  b_des:
    type: double_array
    default: [33.0, 33.0, 33.0]
    length: 3
    min: 0.0
    max: 1.0e+5
    units: N·s/m, N·s/m, N·m·s/rad
    description: NAC desired damping B_des (x, y, theta_z)
  k_des:
    type: double_array
    default: [0.0, 0.0, 0.0]
    length: 3
    min: 0.0
    max: 1.0e+6
    units: N/m, N/m, N·m/rad
    description: NAC desired stiffness K_des (x, y, theta_z)
  sequencer_node:
    type: string
    default: /sequencer
    description: fully qualified name of the sequencer board
    read_only: true
  servo_node:
    type: string
    default: /servo_board
    description: fully qualified name of the servo board
    read_only: true
  jr3_node:
    type: string
    default: /jr3_board
    description: fully qualified name of the JR3 board
    read_only: true
  push_on_start:
    type: bool
    default: true
    description: push the whole configuration to each board once its parameter services appear
    read_only: true
  reply_timeout:
    type: double
    default: 5.0
    min: 0.01
    max: 3600.0
    units: s
    description: wall time after which an unanswered parameter set or forwarded service call is reported as failed
  poll_period:
    type: double
    default: 0.1
    min: 0.001
    max: 60.0
    units: s
    description: wall-clock period of the check for boards appearing and replies timing out
    read_only: true
