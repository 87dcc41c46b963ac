# Parameters of the host (the Sun host) of its own. The host also holds the experiment:
# controller, accommodation_matrix, nominal_twist, nominal_twist_multiple, g_v, k_v,
# b_des and k_des, declared with the sequencer's specs from configs/schema/sequencer.yaml
# (one owner: the sequencer) and pushed to it; they are not declared here.
host:
  sequencer_node:
    type: string
    default: /sequencer
    description: fully qualified name of the sequencer board
    read_only: true
  jr3_node:
    type: string
    default: /jr3_board
    description: fully qualified name of the JR3 board
    read_only: true
  push_on_start:
    type: bool
    default: true
    description: push the whole experiment configuration to the sequencer once its parameter services appear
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
