# The Appendix A accommodation matrix in SI (fg design, thesis scaling c_m = 20 /m,
# c_v = 0.01 m) with the accommodation velocity gain K_v = 126 of section 5.2, at
# the 90-degree elbow pose of Figure 6. The extraction of the thesis lost the
# overall magnitude it gave A (eq. 19-20); unscaled, this set exceeds the
# force-feedback limit by orders of magnitude and fg stability reports the
# largest factor on A that would keep every limit.
sequencer:
  ros__parameters:
    controller: accommodation
    accommodation_matrix: [0.05, 0.028, 0.6, 0.0135, 0.0115, 0.07, 3.0, 1.8, 40.0]
    nominal_twist: [-0.01, 0.02, 0.0]
    nominal_twist_multiple: 1
    g_v: 126.0
    b_des: 33.0
    max_stable_gain: 1.8
    joint_configuration: [0.0, 1.5707963267948966, 0.0]
    allow_unstable_gains: false
