# A rectangular peg into a slot (the plant's slot environment, fg_nodes.core.peg) as a
# sequencer program: the second paper's insertion strategy on the AdeptOne.
# hold:   PD hold at the start pose while the JR3 board tares and the loops settle, s.
# insert: v_cmd = v0 + A f_e through the selected controller (nac | accommodation) in
#         VELOCITY mode, v0 the insertion strategy's nominal twist (into the slot in the
#         direction of least resistance from the estimated contact state; insert_feel
#         false: straight down the slot's axis), until the estimates name the peg on the
#         slot's floor (-> done), or a failure detector fires (timeout, force_limit).
# done:   PD hold at the final pose; outcome "converged".
name: insert
steps:
  - {name: hold, kind: hold, duration: 0.5}
  - {name: insert, kind: insert, timeout: 20.0}
  - {name: done, kind: done}
