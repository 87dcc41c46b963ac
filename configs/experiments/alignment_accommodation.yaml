# Accommodation control (thesis section 3, 5.3): G_v = 126, same A and v0 as NAC.
sequencer:
  ros__parameters:
    controller: accommodation
