# Vehicle parameters of the ROV model (1)-(3), ROS 2 parameter format.
#
# The paper (Baldini et al., "Actuator fault tolerant control via active fault diagnosis
# for a remotely operated vehicle") does NOT publish p1..p9, alpha, l_x, l_y or the thruster
# data. Every value below is CHOSEN, NOT FROM THE PAPER: a plausible work-class ROV
# (4000 kg, 3.0 m x 2.0 m x 1.9 m, four vectored horizontal thrusters of 3.5 kN) sized so
# that the paper's Table 1 is meaningful (a = 500 N injection, c1 = 300 N detection floor,
# thruster forces of order kN while tracking). The derivation of each value is in
# src/rov_model/README.md. Sea water density rho = 1025 kg/m^3.
#
# Integer-looking values are written with a decimal point: rclpy rejects an integer for a
# double parameter.
/**:
  ros__parameters:
    vehicle:
      p1: 6000.0        # kg; mass 4000 kg + surge/sway added mass 2000 kg (0.5 m)
      p2: 1950.0        # N s^2/m^2; 0.5 rho Cd A_x, Cd = 1.0, A_x = 2.0 x 1.9 m^2 (surge drag)
      p3: 2920.0        # N s^2/m^2; 0.5 rho Cd A_y, Cd = 1.0, A_y = 3.0 x 1.9 m^2 (sway drag)
      p4: 2.0           # N/m; tether restoring stiffness towards the launch point (catenary estimate)
      p5: 300.0         # N s^2/m^2; current drag on the exposed umbilical, 0.5 rho Cd d L, Cd = 1.2, d = 0.025 m, L = 20 m
      p6: 6000.0        # kg m^2; yaw inertia m (L^2+W^2)/12 = 4333 plus 40 % added inertia
      p7: 2500.0        # N m s^2; yaw quadratic drag 0.5 rho Cd h L^4/32 (both halves), h = 1.9 m, L = 3.0 m, Cd = 1.0
      p8: 300.0         # N m s^2/m^2; current weathervane moment, 0.5 rho Cd A_y e, e = 0.1 m centre-of-pressure offset
      p9: 10.0          # N m; constant yaw moment bias (tether torque, asymmetry)
      alpha: 0.7853981633974483   # rad; thruster orientation, 45 deg (Fig. 2)
      l_x: 1.1          # m; longitudinal thruster offset from the centre of mass
      l_y: 0.7          # m; lateral thruster offset from the centre of mass
    thrusters:
      u_max: 3500.0     # N; saturation of each horizontal thruster (|u_i| <= u_max)
      time_constant: 0.15   # s; first-order thruster lag (paper 5.1: "first order stable systems"), chosen
