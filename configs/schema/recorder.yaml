# Parameters of the recorder (VME board 4): records topics to a rosbag2 MCAP bag.
recorder:
  topics:
    type: string_array
    default: []
    description: topics to record (fully qualified names); empty (the default) records every topic in the graph; empty strings are ignored
  exclude:
    type: string_array
    default: []
    description: topics never recorded, even when listed in topics (empty strings are ignored)
  decimation:
    type: integer
    default: 1
    min: 1
    max: 1000000
    description: keep every n-th message per topic (1 = full rate; 20 gives 50 samples/s at 1 kHz)
  bag_path:
    type: string
    default: ""
    description: bag directory to create; empty gives bags/<UTC time>_<experiment>; never overwritten
    read_only: true
  experiment:
    type: string
    default: alignment
    description: experiment name used in the default bag_path and written to the bag's custom_data
    read_only: true
  storage_compression:
    type: string
    default: none
    choices: [none, zstd]
    description: MCAP chunk compression
    read_only: true
  flush_period:
    type: double
    default: 1.0
    min: 0.001
    max: 3600.0
    units: s
    description: flush the bag (chunk to disk, metadata.yaml rewritten) each time the log time advances this much
    read_only: true
  time_base:
    type: string
    default: stamp
    choices: [stamp, receive]
    description: log time of a message - its own stamp (unstamped ones the sim clock) or, as ros2 bag record, the node clock when it is received
    read_only: true
  reorder_window:
    type: double
    default: 0.5
    min: 0.0
    max: 3600.0
    units: s
    description: log-time window in which messages of different topics are put back into stamp order before writing
  lag_limit:
    type: double
    default: 10.0
    min: 0.0
    max: 3600.0
    units: s
    description: how far (log time) a topic of a regular pace may lag the newest message while the recorder holds the others for it (a recorder that fell behind gets each topic's backlog in turn); a topic further behind is not waited for, and its messages older than what was written are late
  end_grace:
    type: double
    default: 2.0
    min: 0.0
    max: 3600.0
    units: s
    description: wall time a topic may stay silent, once the graph is past end_time, before the recording counts as complete without more of it (a topic with nothing more before the end); a topic still delivering, or with its messages past the end, needs none
  discovery_period:
    type: double
    default: 0.5
    min: 0.01
    max: 3600.0
    units: s
    description: wall-clock period of the graph check for new topics
    read_only: true
  discovery_every:
    type: integer
    default: 200
    min: 1
    max: 100000000
    description: also check the graph for new topics after this many received messages
  end_time:
    type: double
    default: 0.0
    min: 0.0
    units: s
    description: >-
      log time after which messages are not written (the experiment's end, set by fg experiment once
      the last tick is known, so what the nodes say while the graph shuts down stays out of the bag);
      0 = record until shut down
  exit_when_complete:
    type: bool
    default: false
    description: once every topic is recorded through end_time (the through_end report on /diagnostics), close the bag and end the process cleanly (fg launch --processes and ros2 launch then end the run); needs end_time and a time owner that runs past it
    read_only: true
