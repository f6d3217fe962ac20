# Vehicle profile `ardusub_sitl` (run_graph --vehicle ardusub_sitl): the horizontal plane (surge,
# sway, yaw) of ArduPilot's ArduSub SITL vehicle (`--model vectored_6dof`) in the model (1)-(3), in
# the schema of vehicle.yaml. ROS 2 parameter format.
#
# Sources (ArduPilot, GPLv3, read only; never shipped here):
#   [H]  libraries/SITL/SIM_Submarine.h, `frame_property` (line numbers of the version read through
#        the project's code library, the one with SIM_BUOYANCY and shoves as in 4.5; check them
#        against tag ArduSub-4.5.0): :59 water_density 1023.6 kg/m^3, :65 weight 10.5 kg, :66 thrust
#        51.48 N, :67 thruster_mount_radius 0.25 m, :68 equivalent_sphere_radius 0.2 m, :70-72 sphere
#        volume and mass (density 500 kg/m^3: 16.76 kg), :75 moment_of_inertia 2 m r^2 / 5, :78
#        linear_drag_coefficient (1.4, 1.8, 2.0), :80 angular_drag_coefficient 1.05, :86
#        equivalent_sphere_area pi/4 (3 V / 4)^(2/3) = 0.06739 m^2.
#   [C]  libraries/SITL/SIM_Submarine.cpp: `vectored_6dof_thrusters` (the frame's factors, the same
#        as AP_Motors6DOF.cpp's SUB_FRAME_VECTORED_6DOF), `calculate_forces` (thrust = 51.48 N
#        u|u|, u = (PWM - 1500)/400, 0 in 1475..1525; linear += factors * thrust / weight; yaw
#        acceleration += factor * thrust * mount_radius / moment_of_inertia; no added mass, no
#        thruster dynamics), `calculate_drag_force` (per body axis: rho v|v| A Cd / 2, divided by
#        weight), `calculate_angular_drag_torque` (per body axis: r|r| Cd A 1000/2 * sphere radius,
#        divided by moment_of_inertia).
#   [R]  ../shared/ardusub/README.md: the frame table (motors 1..4 horizontal at 45 deg, factors
#        per motor, measured signs), the thrust model, "no thruster dynamics", no water current
#        (SIM_WIND moved nothing underwater), ArduSub 4.5.0 SITL.
#
# How SITL maps to (1)-(3) (the model is an approximation of SITL's, not SITL itself):
# * Thrust. A horizontal motor's force is thrust * (fwd, lat) with factors +-1 on BOTH axes [C]:
#   sqrt(2) * thrust at 45 deg, and a yaw moment 0.25 m * thrust. The model's u_i is SITL's
#   `thrust` (the driver's thrust curve, config/ardusub_driver.yaml: 51.48 N at PWM 1900), so B's
#   cos(alpha) = 1/sqrt(2) gives u_i / sqrt(2) per axis: the translational equations (1) are SITL's
#   divided by sqrt(2) (p1 = weight / sqrt(2), p2, p3 = drag / sqrt(2)), exactly equivalent. The
#   yaw equation is SITL's unscaled (l_alpha = mount radius 0.25 m, p6 = moment_of_inertia).
# * Drag. SITL's is quadratic per BODY axis (X u|u|, Y v|v|, N r|r|); the model's (1) is quadratic
#   in the world-frame relative velocity with (p2|cos psi| + p3|sin psi|) and |V_r|: the same for a
#   motion along a body axis with the body axes along the world axes (psi = 0, pi/2, ...), and an
#   approximation otherwise (the coefficient interpolates X and Y; |V_r| replaces the per-axis
#   |u|, |v|); SITL's drag acts on the velocity through the water, which with no current is the
#   velocity over ground. The model's drag is scaled by k = 0.4846 so that it never exceeds SITL's
#   along the motion: k = min over heading psi and body direction theta of SITL's drag . V/|V|
#   (p2' cos^2 theta |cos theta| + p3' sin^2 theta |sin theta|, p2', p3' SITL's scaled) over the
#   model's (p2' |cos psi| + p3' |sin psi|), both at |V| = 1 (derivation). Why: with p2', p3'
#   themselves the controller's drag compensation, up to 2x SITL's at an oblique heading, pushed
#   the vehicle on: measured on SITL (ardusub_fault, 2026-12-25) at psi 125 deg, 1.96 m/s the
#   model's drag was 213 N against SITL's 105 N (scaled), the wrench ran away with the motion
#   (9 s: 0.3 m ahead, 17 N along it; 11 s: saturated at 51.5 N per thruster, 1.5 m/s away from
#   the frozen reference) while the same scenario on the model tracked within 0.21 m.
# * No tether and no current [R]: p4 = p5 = p8 = p9 = 0. Roll and pitch (buoyancy torque, motors
#   5..8) are ArduSub's (ALT_HOLD); SITL's depth, roll and pitch are outside the model.
/**:
  ros__parameters:
    vehicle:
      p1: 7.4246          # kg; weight 10.5 kg [H:65] / sqrt(2) (see "Thrust" above); SITL has no added mass [C]
      p2: 16.546          # N s^2/m^2; k x surge 48.285 [H:59,78,86] / sqrt(2) = k x 34.143, k = 0.4846 ("Drag" above: never above SITL's)
      p3: 21.274          # N s^2/m^2; k x sway 62.081 [H:59,78,86] / sqrt(2) = k x 43.898, k = 0.4846 ("Drag" above)
      p4: 0.0             # N/m; no tether in SITL [R]
      p5: 0.0             # N s^2/m^2; no current in SITL [R]
      p6: 0.26808         # kg m^2; yaw moment_of_inertia 2 * 16.755 kg * (0.2 m)^2 / 5 [H:70-75]; no added inertia [C]
      p7: 7.0757          # N m s^2; yaw: Cd 1.05 * A 0.06739 m^2 * 1000 / 2 * r 0.2 m [H:80,86], [C] calculate_angular_drag_torque
      p8: 0.0             # N m s^2/m^2; no current in SITL [R]
      p9: 0.0             # N m; no constant yaw moment in SITL's horizontal plane [C]
      alpha: 0.7853981633974483   # rad; the horizontal motors' factors +-1 forward and lateral: 45 deg [R], [C]
      l_x: 0.17678        # m; 0.25 m / sqrt(2): a thruster on the mount radius 0.25 m [H:67] at 45 deg, so l_alpha = (l_x + l_y)/sqrt(2) = 0.25 m [C]
      l_y: 0.17678        # m; as l_x
    thrusters:
      u_max: 51.48        # N; SITL's `thrust` at |u| = 1 (PWM 1100 / 1900) [H:66], [C]; the same both ways
      time_constant: 0.0  # s; SITL has no thruster dynamics [R], [C]
    # Fig. 2's thrusters 1..4 on the vectored_6dof frame (the driver's map, config/ardusub_driver.yaml
    # thrusters.t1..t4): SITL motor (1..8 = SERVOn), the sign that turns u_i > 0 into that motor's
    # positive output, and that motor's factors for a positive output in body FRD [R] frame table, [C].
    sitl_frame:
      motor: [2, 3, 4, 1]                  # -; t1 front left = motor 2, t2 rear right = 3, t3 rear left = 4, t4 front right = 1 [R]
      direction: [-1, 1, 1, -1]            # -; the front motors push back along Fig. 2's arrows [R]
      forward: [-1.0, 1.0, 1.0, -1.0]      # -; forward factor of motors 2, 3, 4, 1 [R], [C]
      lateral: [-1.0, 1.0, -1.0, 1.0]      # -; lateral (right) factor of motors 2, 3, 4, 1 [R], [C]
      yaw: [-1.0, -1.0, 1.0, 1.0]          # -; yaw (clockwise from above) factor of motors 2, 3, 4, 1 [R], [C]
      weight_kg: 10.5                      # kg; SITL's translational mass [H:65]
      mount_radius_m: 0.25                 # m; SITL's yaw lever [H:67]
      moment_of_inertia_kg_m2: 0.26808     # kg m^2; [H:75]
