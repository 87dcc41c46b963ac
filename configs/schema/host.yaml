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
  gui:
    type: bool
    default: false
    description: serve the host's GUI, a local web page (gains with their stability margin, sequence controls, F/T calibration, live plots, board health)
    read_only: true
  gui_address:
    type: string
    default: 127.0.0.1
    description: address the GUI listens on; loopback by default, any other address is logged as a warning (the page has no authentication)
    read_only: true
  gui_port:
    type: integer
    default: 8765
    min: 0
    max: 65535
    description: TCP port of the GUI; 0 takes a free one (the log line says which)
    read_only: true
  gui_boards:
    type: string_array
    default: [/plant, /servo_board, /jr3_board, /sequencer, /recorder, /host]
    description: fully qualified names of the boards whose parameters and presence the GUI shows (each with the schema of its base name)
    read_only: true
  gui_plot_rate:
    type: double
    default: 50.0
    min: 0.1
    max: 1000.0
    units: Hz
    description: samples per simulated second kept for the GUI's live plots (decimated in the host)
  gui_period:
    type: double
    default: 0.1
    min: 0.01
    max: 10.0
    units: s
    description: wall-clock period at which the GUI's requests are served and its plots and graph health are sent
    read_only: true
