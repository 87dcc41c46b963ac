# The Appendix A geometry with fixel 1 moved onto the face that fixels 2 and 3
# touch: all three contact normals are parallel (+x), so no fixel resists motion
# along y and rank W = 2 < 3 (thesis section 2.2: "if fixel 1 was instead at the
# top or bottom of the workpiece, then rank(W) = 2"). fg design must refuse it.
name: nondeterministic
description: three parallel normals, rank W = 2
spacing: 0.05
scaling:
  moment: 20.0
  velocity_xy: 0.01
fixels:
  - {position: [0.0, 3.0], normal: [1.0, 0.0]}
  - {position: [0.0, 1.0], normal: [1.0, 0.0]}
  - {position: [0.0, 2.0], normal: [1.0, 0.0]}
nominal_twist: [-0.01, 0.02, 0.0]
