# The mobile field robot (fg_nodes.core.mobile.MobileParams): the planar arm of the mobile
# robot paper's Table 1 on a vehicle with compliant suspension. Read by the mobile_plant
# board as the physics it simulates and by the mobile_servo_board as its controller's model
# (their `robot` parameter: '' = this file). SI units; see docs/mobile.md.
robot:
  link_lengths: [0.813, 0.508, 0.508]      # m (Table 1)
  link_masses: [5.0, 3.0, 3.0]             # kg (Table 1)
  link_inertias: [0.523, 0.360, 0.360]     # kg m^2 about each link's centroid (Table 1)
  # the paper's vehicle mass is unreadable; 100 kg, the heaviest reading: 10 kg would put a
  # vehicle lighter than the arm and its payload (19 kg) under them (docs/mobile.md)
  vehicle_mass: 100.0                      # kg
  vehicle_inertia: 1.0                     # kg m^2 (the paper)
  # two tires 0.8 m apart, 0.3 m below the centre of gravity, sharing the paper's
  # 200 kN/m and 1.0 kN/(m/s) in each direction (eq. 1)
  tires: [[-0.4, -0.3], [0.4, -0.3]]       # m, (dx, dy) from the centre of gravity
  tire_stiffness: [100000.0, 100000.0]     # N/m per tire (k_x, k_y)
  tire_damping: [500.0, 500.0]             # N s/m per tire (c_x, c_y)
  mount: [0.0, 0.2]                        # m, the arm's first joint from the centre of gravity
  payload: 8.0                             # kg at the tip (the paper's end-point payload)
  gravity: 9.81                            # m/s^2
