# Parameter schema of the fault relay: one topic passed on from `input` to `output`, with
# the link faults of fg_nodes.core.faults (drops and delays inside a window of message
# times). The consumer of the topic is remapped to read `output` (docs/faults.md).
fault_relay:
  message_type:
    type: string
    default: std_msgs/msg/Float64MultiArray
    description: the topic's type, as ROS 2 names it (any type fg_msgs_py provides); messages are passed on as their CDR bytes, unchanged
    read_only: true
  input:
    type: string
    default: /sequencer/command
    description: the topic the producer publishes
    read_only: true
  output:
    type: string
    default: /sequencer/command/faulty
    description: the topic the consumer reads (remap its input to it)
    read_only: true
  drop:
    type: double
    default: 0.0
    min: 0.0
    max: 1.0
    description: probability that a message inside the window is dropped (seeded by seed)
    read_only: true
  delay:
    type: double
    default: 0.0
    min: 0.0
    max: 3600.0
    units: s
    description: wall time a message inside the window waits before it is passed on
    read_only: true
  fault_start:
    type: double
    default: 0.0
    min: 0.0
    units: s
    description: the window's first message time (the message's stamp, else the node's clock)
    read_only: true
  fault_end:
    type: double
    default: -1.0
    units: s
    description: the window's end, after fault_start (negative - the window never ends)
    read_only: true
  seed:
    type: integer
    default: 0
    min: 0
    description: seed of the drops' generator (one draw per message inside the window)
    read_only: true
