# ArduSub SITL (issue 25; run_graph --vehicle ardusub_sitl --driver ardusub): a push, then a loss of
# effectiveness of thruster 3 (rear left, SITL motor 4) to w = 0.5. How each event reaches SITL
# (`sitl:`, rov_driver.sitl_events, ../shared/ardusub/README.md): the push by SIM_SHOVE_X/Y +
# (SITL has no water current; its Submarine applies no SIM_TWIST, so the moment is not applied); the partial loss by the fault emulator
# between the controller and the driver (SITL's partial SIM_ENGINE_MUL also shifts the neutral PWM).
# Times from the start of the mission (the driver's first odometry, after the EKF origin). Forces
# in the model's terms (ardusub_sitl.yaml): SITL gets force / p1 and moment / p6. Chosen values.
name: ardusub_fault
description: "ArduSub SITL: ellipse 4 x 3 m, a push at 40 s, thruster 3 w = 0.5 at 70 s (emulated)"
duration_s: 110.0
# SITL's vehicle floats at the EKF origin; the ellipse starts there (center_x + semi_axis_x = 0).
initial_state:
  x1: [0.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
faults:
  - {thruster: 3, t: 70.0, kind: abrupt, w: 0.5, sitl: emulate}
disturbances:
  - {kind: impulse, t_start: 40.0, duration: 0.5, force: [0.0, -10.0, 0.3], sitl: shove}
noise: false   # the measurements are SITL's
reference:
  type: ellipse
  center_x: -4.0
  center_y: 0.0
  semi_axis_x: 4.0
  semi_axis_y: 3.0
  period_s: 60.0
  heading: tangent
  ramp_s: 10.0
