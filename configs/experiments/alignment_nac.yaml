# Natural admittance control (thesis section 4, 5.2): B_des = 33 with a high inner
# velocity gain K_v that rejects friction; same A and v0 as accommodation.
sequencer:
  ros__parameters:
    controller: nac
