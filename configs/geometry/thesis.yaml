# Fixel geometry of the thesis' Appendix A (wrenches2.m), in units of the fixel
# spacing. Unit wrenches (f_x, f_y, m_z = x f_y - y f_x) of the contact force ON
# the robot: w1 = [0, -1, 1], w2 = [1, 0, -1], w3 = [1, 0, -2].
# Fixel 1 sits on the line x = -1 and pushes -y; fixels 2 and 3 sit on y = 1 and
# y = 2 and push +x: two fixels on one face of the block's corner, one on the other.
# Section 2.5's own numbers (eq. 17-20: Figure 5's wrench matrix, the base v0, the
# design vector and the resulting A with its overall magnitude) were lost in the
# text extraction; v0 and alpha below are the ones Appendix A's program states.
name: thesis_appendix_a
description: Appendix A geometry, v0 and design vector alpha (Mathewson, wrenches2.m)
spacing: 0.05          # m, physical length of one geometry unit (fixels ~0.05 m apart)
scaling:
  moment: 20.0         # eq. 21: sensed m_z [N m] x 20 before A (= 1 / spacing)
  velocity_xy: 0.01    # eq. 22: x, y velocities from A scaled down by 100 (thesis choice)
fixels:
  - {position: [-1.0, 0.0], normal: [0.0, -1.0]}
  - {position: [0.0, 1.0], normal: [1.0, 0.0]}
  - {position: [0.0, 2.0], normal: [1.0, 0.0]}
# v0 = [-0.01; 0.02; 0.0] in wrenches2.m (m/s, m/s, rad/s)
nominal_twist: [-0.01, 0.02, 0.0]
# alpha = [1.0, 0, 1.650, 0.0, 1.0, 0, 0.2, 0, 1.0] in wrenches2.m, ordered
# (11, 12, 13, 21, 22, 23, 31, 32, 33) like the columns g_ij of G
alpha: [1.0, 0.0, 1.65, 0.0, 1.0, 0.0, 0.2, 0.0, 1.0]
