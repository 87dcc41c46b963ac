# The thesis' force-guided alignment (section 5) with the thesis' own laws, on the
# plant fitted to the fit set of docs/fidelity.md. Common to both controllers; read
# by fg_nodes.graphs.alignment (fg experiment / fg launch / alignment.launch.py)
# before alignment_<controller>.yaml. Board defaults (configs/schema/<board>.yaml,
# configs/plant.yaml) hold what the thesis states; this file holds the setup the
# thesis does not state, each value with the observation it was fitted on.
/**:
  ros__parameters:
    use_sim_time: true

plant:
  ros__parameters:
    # F4 (section 5.2: first contact about 1.2 s after the start, fixel 1 about 4 cm
    # from its converged position, v0 too far in +y) and the place of the block in
    # the workspace, which the thesis does not give: the block's corner sits where
    # the arm converges at q = (-2.0, 1.75, 0.31) rad (elbow 100 deg, fixture below
    # and right of the base). There the equilibrium of the additive NAC with
    # B_des = 33 per joint loads all three fixels and the Table II row F5 follows
    # (docs/fidelity.md, "The fit"). The start pose puts fixel 1 3.9 cm along the
    # block's -y face from its converged position, 1.2 s of 3 v0 away from it;
    # the block is turned 0.06 rad from the start orientation.
    block_pose: [0.18119, -0.47454, 0.06]
    initial_configuration: [-1.87425, 1.59435, 0.27990]
    # F2 (section 5.4: under accommodation joints 1 and 2 do not move at K_v < 50
    # and follow the command reliably only above K_v ~ 100) at the section 5.2
    # approach, q_dot = J^-1 3 v0 = (-0.031, 0.088, -0.057) rad/s at the start pose:
    # breakaway ~ 72 |q_dot| on joints 1 and 2 (50 x 0.031 = 1.5 < 2.2 < 3.1 N m;
    # 50 x 0.088 = 4.4 < 6.3 < 8.8 N m), Coulomb 0.6 x breakaway. Joint 4 keeps
    # configs/plant.yaml's (not fitted).
    friction_static: [2.2, 6.3, 0.8]
    friction_coulomb: [1.3, 3.8, 0.3]

sequencer:
  ros__parameters:
    # the thesis' NAC: v_cmd = v0 + A f_e (eq. 59) and the desired damping per joint
    # (eq. 68: "for joints 1 and 2, B_des = 33", the joint-space counterpart of
    # accommodation's K_v = 126); joint 4's B_des (not in the thesis) fitted with the
    # block's place so that the fixture slides on fixel 1 without turning past the
    # block (docs/fidelity.md)
    nac_admittance: additive
    nac_space: joint
    b_des: [33.0, 33.0, 3.0]
    # F5 (Table II, NAC n = 1: (1.7, -3.0) N) sets both the size and the direction of
    # the base nominal twist: the additive law's frictionless three-fixel equilibrium
    # -(A + J B_des^-1 J^T)^-1 v0 at the converged pose is (1.71, -3.00) N for this
    # v0, Appendix A's (-0.01, 0.02, 0) turned 0.2 rad towards +y and scaled to
    # 0.0084 m/s (Appendix A's own direction gives f_x/f_y = -0.65 against -0.57);
    # it passes test 1 (W^T v0 < 0) and points "too far in +y" (section 5.2)
    nominal_twist: [-0.0022, 0.00814, 0.0]
    # accommodation: the thesis' G_v = 126 on joints 1, 2; joint 4 (not in the
    # thesis) 25 N m s/rad, G_v G_A = 1.5 on its diagonal, below the limit 1.8
    g_v: [126.0, 126.0, 25.0]
    joint_configuration: [-1.87425, 1.59435, 0.27990]

host:
  ros__parameters:
    # the experiment parameters the host pushes to the sequencer: the same values
    b_des: [33.0, 33.0, 3.0]
    nominal_twist: [-0.0022, 0.00814, 0.0]
    g_v: [126.0, 126.0, 25.0]
