# Natural admittance control (thesis section 4, 5.2): the additive law of
# configs/thesis/alignment.yaml, B_des = 33 per joint with the inner velocity gain
# K_v (configs/schema/sequencer.yaml) that rejects friction.
sequencer:
  ros__parameters:
    controller: nac
