# The thesis' Table II (section 5.6, "Effects of Nominal Velocity on Equilibrium
# Force"): final endpoint forces (f_x, f_y) in N of the automated alignment for
# multiples n of the base nominal velocity, under accommodation control and
# natural admittance control. null: no result in the thesis ("Accommodation
# control could not even follow the small velocity commands for the case when
# n=1"; no accommodation run at n = 6). For n = 6 the accommodation matrix of the
# NAC run was doubled.
table2:
  1: {accommodation: null, nac: [1.7, -3.0]}
  2: {accommodation: [12.0, -18.0], nac: [3.0, -6.5]}
  3: {accommodation: [17.0, -25.0], nac: [4.5, -12.0]}
  4: {accommodation: [28.0, -47.0], nac: [7.0, -17.0]}
  6: {accommodation: null, nac: [7.0, -12.0], note: "accommodation matrix doubled"}
