# Sequencer gain set reproducing Table I, stable (Table I row 4: G_v G_A = 1.25).
# accommodation_matrix = J diag(g_A, g_A, g_A) Jᵀ at joint_configuration, so that
# G_A = J⁻¹ A J⁻ᵀ = diag(0.01) exactly and G_tau = g_v G_A = 1.25 on every joint.
# max_stable_gain is the fitted limit of the plant (between Table I's 1.25 and 2.5).
# Check with: fg stability configs/geometry/sequencer_table1_stable.yaml
/**:
  ros__parameters:
    controller: accommodation
    accommodation_matrix: [0.0028125, -0.00159375, -0.0075, -0.00159375, 0.00180625, 0.00425, -0.0075, 0.00425, 0.03]
    nominal_twist: [-0.01, 0.02, 0.0]
    nominal_twist_multiple: 1
    g_v: 125.0
    max_stable_gain: 1.8
    joint_configuration: [0.0, 1.57079633, 0.0]
    allow_unstable_gains: false
