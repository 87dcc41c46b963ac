# An extension of the thesis' NAC, not its reproduction: the earlier NAC experiment
# on the plant's default setup (configs/plant.yaml), kept as an option. Load it
# after the thesis files, e.g. fg launch alignment --ros-args --params-file
# configs/experiments/designed_nac.yaml (docs/alignment.md, docs/fidelity.md).
#
# Natural admittance control (thesis section 4, 5.2): B_des = 33 with a high inner
# velocity gain K_v that rejects friction. Measured on the plant (docs/alignment.md):
# with the thesis' additive command v_cmd = v0 + A f_e the robot's admittance is
# A + B_des^-1, whose diagonal B_des^-1 breaks Peshkin-Schimmels test 2 for
# fixels 2, 3; with the default A (0.002 x the Appendix A design) the fixture
# turns about fixel 1 instead of sliding (the block's 0.06 rad tilt and the
# fixel friction cancel the slide) and the alignment never completes.
# This experiment therefore runs
# * nac_admittance: designed -- v_cmd = v0 + (A - B_des^-1) f_e, the realised
#   admittance is A itself (an extension of the thesis' NAC, not its text);
#   the B_des^-1 f_e term low-passed with 0.1 s so the impacts meet the
#   additive law's compliance (unfiltered, the fixel 2/3 impact exceeds 80 N);
# * A = 0.1 x the Appendix A program's A for
#   alpha = [2.1681, 0.3143, 0.1546, 0.0417, 0.1418, 0.0003, 0.0153, 0.0114, 0.1524]
#   (fg design --velocity-scale 0.05 --alpha ...; tests 1-3 pass), chosen so that
#   on fixel 1 the fixture slides ~10 mm/s along the face while turning
#   < 0.005 rad/s with the face tilted 0.06 rad and mu = 0.05
#   (accommodation.single_contact_motion); three-fixel equilibrium
#   forces (5.2, 15.7, 14.8) N resolved on fixels 1..3;
# * the stability check is the designed law's (docs/stability.md): the product
#   P = J' B_des A J^-T - l I, l = the compensation low-pass at the drive's pinned
#   mode (0.036 for 0.1 s), stays below max_stable_gain (diagonal 0.45, 0.02,
#   0.20; A could grow 3.2x), so allow_unstable_gains stays false. Measured:
#   converged at 8.7 s.
# The host holds the experiment parameters and pushes them to the sequencer, so
# the accommodation matrix is set on both.
sequencer:
  ros__parameters:
    controller: nac
    nac_admittance: designed
    nac_compensation_time_constant: 0.1
    allow_unstable_gains: false
    accommodation_matrix: [0.003715, 0.0025805, 0.0448, 0.0046655, 0.0133005, 0.04656, 0.04591, 0.03323, 0.6118]
host:
  ros__parameters:
    accommodation_matrix: [0.003715, 0.0025805, 0.0448, 0.0046655, 0.0133005, 0.04656, 0.04591, 0.03323, 0.6118]
