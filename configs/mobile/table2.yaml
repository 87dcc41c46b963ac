# The mobile field robot paper's Table 2 ("Frequency response of the manipulator
# end-effector with and without DDC"): end-effector amplitude (x, y) in mm per base
# oscillation frequency (Hz), without and with dynamic disturbance compensation. null: "down
# to simulated sensor resolution".
table2:
  0.06: {without_ddc: [5.0, 5.0], with_ddc: null}
  0.1: {without_ddc: [6.0, 6.0], with_ddc: null}
  0.5: {without_ddc: [15.0, 13.0], with_ddc: [0.5, 0.5]}
  1.0: {without_ddc: [52.0, 41.0], with_ddc: [2.0, 1.5]}
  100.0: {without_ddc: [2.0, 2.0], with_ddc: [0.6, 0.5]}
