# Accommodation control (thesis sections 3, 5.2-5.3): G_v = 126 on joints 1 and 2,
# the same A and v0 as NAC (configs/thesis/alignment.yaml).
sequencer:
  ros__parameters:
    controller: accommodation
