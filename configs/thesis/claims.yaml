# The thesis' results that `fg reproduce` compares its runs against, each with where the
# thesis states it. `agree_within` is the absolute difference, `agree_factor` the ratio
# (either way) within which a measured value agrees with an "about" of the thesis; a
# `value: true` claim agrees when the runs show it. `explained_in` names the page that
# says why the emulation differs where it does; `fit` marks an observation the plant was
# fitted on (docs/fidelity.md), which the report counts apart from the predictions.
# Table II's numbers are in table2.yaml (its NAC n = 1 row is the fit observation F5).
stability:
  title: Torque-feedback stability limit (Table I)
  source: section 3.2, Table I
  claims:
    table_one:
      text: the sensor pressed against a stiff face, joint 1 under accommodation's force feedback
      # [G_v (N m s/rad), G_A (rad/(N m s)), response]: a product G_v G_A of 2.5 chatters
      # for every split, 1.25 holds
      value:
        - [125.0, 0.020, unstable]
        - [500.0, 0.005, unstable]
        - [12.5, 0.200, unstable]
        - [125.0, 0.010, stable]
        - [250.0, 0.005, stable]
        - [12.5, 0.100, stable]
      fit: F1
stability_map:
  title: The stability limit over a G_v x G_A grid
  source: section 3.2, Table I (a product of the two gains, between 1.25 and 2.5)
  claims:
    boundary:
      text: for each G_v, the product G_v G_A at which the press starts to chatter
      # Table I: products of 1.25 hold for every split, 2.5 chatter for every split
      value: [1.25, 2.5]
      explained_in: docs/fidelity.md (F1)
    product:
      text: the limit is a product, one boundary for every G_v
      # the largest ratio between two G_v's boundary midpoints still read as one product
      value: 1.25
      explained_in: docs/fidelity.md (F1)
breakaway:
  title: Friction breakaway under a slowly rising push
  source: sections 3.4 and 4.2, Fig. 7-9
  claims:
    accommodation_over_open_loop:
      text: under accommodation (G_v G_A at Table I's stable maximum, G_v 15 % of its maximum) the arm breaks away at about half the open-loop force
      value: 0.5
      agree_within: 0.15
      fit: F3
    nac_factor:
      text: natural admittance control (same G_A, B_des equal to that G_v) moves at about 1/20 of accommodation's breakaway force
      value: 20.0
      agree_factor: 2.0
      explained_in: docs/fidelity.md (P6)
ideal:
  title: NAC against the ideal response of a desired stiffness and damping
  source: section 4.4, Fig. 10-15
  claims:
    # deviations: the RMS of (recorded - ideal) joint angles over the RMS of the ideal's
    # motion, joints 1 and 2; the ideal integrated from the sensed endpoint forces
    nac_follows:
      text: under NAC the joints follow the ideal passive response closely (Fig. 10, 12, 14)
      value: 0.0
      agree_within: 0.25
    accommodation_deviates:
      text: under accommodation the response deviates substantially, dominated by friction (Fig. 11, 13, 15)
      value: 1.0
      agree_within: 0.5
    frequency_ratio:
      text: with stiffness only, the ideal's resonant frequency is about 15 % above the robot's, mainly on joint 2 (Fig. 14)
      value: 1.15
      agree_within: 0.07
alignment:
  title: Force-guided alignment from the section 5.2 misalignment
  source: section 5.2, Fig. 16-19
  claims:
    first_contact_s:
      text: first contact about 1.2 s after the align step starts
      value: 1.2
      agree_within: 0.3
      fit: F4
    nac_converges:
      text: the additive NAC (B_des = 33) converges
      value: true
    nac_after_contact_s:
      text: NAC converges about 2 s after first contact
      value: 2.0
      agree_within: 1.0
    accommodation_converges:
      text: accommodation (K_v = 126, the same A and v0) converges
      value: true
      explained_in: docs/fidelity.md (P2)
    force_ratio:
      text: accommodation's final forces are about three times NAC's
      value: 3.0
      agree_factor: 1.5
      explained_in: docs/fidelity.md (P2, P3)
batch:
  title: Alignment from seeded random misalignments
  source: sections 5.2-5.3
  claims:
    nac_more_reliable:
      text: NAC converges at least as often as accommodation ("the natural admittance control response could be replicated fairly easily"; accommodation "sometimes no convergence at all")
      value: true
    nac_converges_mostly:
      text: NAC converges in most runs (the fraction converged)
      value: 1.0
      agree_within: 0.25
gain:
  title: Raising NAC's desired damping on the block
  source: section 5.4, Fig. 26-29
  claims:
    b_des:
      text: under NAC on the block B_des = 33 and 50 are stable, 75 chatters slightly, 100 clearly
      value: {33: stable, 50: stable, 75: chatter, 100: chatter}
      explained_in: docs/fidelity.md (P4)
table2:
  title: Nominal velocity against equilibrium force (Table II)
  source: section 5.6, Table II
  claims:
    final_force:
      text: the final endpoint force of each converged run, per controller and n (table2.yaml)
      agree_factor: 1.5
      explained_in: docs/fidelity.md (P3)
ddc:
  # the mobile field robot paper, not the thesis (its Table 2 is configs/mobile/table2.yaml)
  title: A mobile arm holding its pose under base oscillation, with and without DDC
  source: the mobile field robot paper's Table 2 and Fig. 13 (docs/mobile.md)
  claims:
    amplitude:
      text: the end effector's x, y amplitude in the vehicle frame per base frequency, DDC off and on
      agree_factor: 2.0
      explained_in: docs/mobile.md
    reduction:
      text: DDC takes the amplitude down by an order of magnitude at 0.5 and 1 Hz
      value: 10.0
      explained_in: docs/mobile.md
contact:
  # the mobile field robot paper, not the thesis
  title: Contact states of a held object at its insertion site, named from force/torque readings
  source: the mobile field robot paper's Figs. 5-11 (docs/contact.md)
  claims:
    identified:
      text: each of the six contact states is named from one force/torque reading
      value: true
      noise: 0.005    # judged at this noise (fraction of the sensor's limits) or the lowest above 0
      share: 0.9      # every state named right in at least this share of its readings
      explained_in: docs/contact.md
    error_grows:
      text: the RMS error of a single contact's located point grows with the reading's noise (Fig. 11)
      value: true
      explained_in: docs/contact.md
cooperative:
  # the mobile field robot paper, not the thesis
  title: Two mobile robots inserting a truss segment into a slanted stage, master/slave
  source: the mobile field robot paper's Figs. 12-16 (docs/cooperative.md)
  claims:
    inserted:
      text: the segment is inserted into the stage slanted by 6 degrees, with DDC
      value: true
      explained_in: docs/cooperative.md
    angle:
      text: the segment's axis when inserted, from the horizontal (the insertion angle), deg
      value: 84.0
      agree_within: 1.0
      explained_in: docs/cooperative.md
    master_force:
      text: the master's steady vertical force on the segment on the way down, N
      value: 10.0
      agree_within: 1.0    # the load shared within 1 N of half the 20 N segment
      explained_in: docs/cooperative.md
    slave_force:
      text: the slave's steady vertical force on the segment on the way down, N
      value: 10.0
      agree_within: 1.0
      explained_in: docs/cooperative.md
    ddc_helps:
      text: without DDC the base motion the interaction forces cause is not compensated, so the tips stray farther from their set points
      value: true
      explained_in: docs/cooperative.md
