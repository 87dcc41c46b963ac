# The thesis' force-guided alignment (section 5.2) as a sequencer program.
# hold:  PD hold at the start pose while the JR3 board tares (tare_samples ticks)
#        and the servo loops settle, s.
# align: v_cmd = n v0 + A f_e through the selected controller (nac | accommodation)
#        in VELOCITY mode, until all resolved fixel forces are >= completion_force
#        at rest for completion_hold s (-> done), or a failure detector fires
#        (timeout, force_limit, chatter).
# done:  PD hold at the final pose; outcome "converged".
name: alignment
steps:
  - {name: hold, kind: hold, duration: 0.5}
  - {name: align, kind: align}
  - {name: done, kind: done}
