# The alignment of configs/sequences/alignment.yaml, then the force strategy runs
# on for 3 s before the pose is held, so the final forces are the strategy's
# equilibrium (-(A W)^-1 n v0 resolved on the fixels, less friction), as in the
# thesis' Table II, rather than the forces at the moment of completion.
# hold:   PD hold at the start pose while the JR3 board tares, s.
# align:  until all resolved fixel forces >= completion_force at rest for
#         completion_hold s, or a failure detector fires.
# settle: the same controller, no completion check, failure detectors armed, s.
# done:   PD hold at the final pose; outcome "converged".
name: alignment_equilibrium
steps:
  - {name: hold, kind: hold, duration: 0.5}
  - {name: align, kind: align}
  - {name: settle, kind: align, duration: 3.0}
  - {name: done, kind: done}
