# ArduSub SITL (issue 25; run_graph --vehicle ardusub_sitl --driver ardusub): 10 minutes of the
# ellipse with pushes and no fault; the acceptance wants no fault decision. Each push reaches SITL
# as SIM_SHOVE_X/Y for its duration (rov_driver.sitl_events; SITL has no water current and its
# Submarine applies no SIM_TWIST, so the pushes carry no moment). Forces in the model's terms
# (ardusub_sitl.yaml): SITL gets force / p1. Times from the start of the mission (the driver's
# first odometry, after the EKF origin). Chosen values: seven pushes of 8..15 N for 0.5..1 s from
# eight directions, 80 s apart, the first after a fault-free minute; ardusub_fault's push is 10 N
# for 0.5 s.
name: ardusub_fault_free
description: "ArduSub SITL: ellipse 4 x 3 m for 600 s, seven pushes, no fault"
duration_s: 600.0
# SITL's vehicle floats at the EKF origin; the ellipse starts there (center_x + semi_axis_x = 0).
initial_state:
  x1: [0.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
disturbances:
  - {kind: impulse, t_start: 60.0, duration: 0.5, force: [0.0, -10.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 140.0, duration: 0.5, force: [12.0, 0.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 220.0, duration: 1.0, force: [-8.0, 8.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 300.0, duration: 0.5, force: [0.0, 15.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 380.0, duration: 0.5, force: [-10.0, -10.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 460.0, duration: 1.0, force: [-10.0, 0.0, 0.0], sitl: shove}
  - {kind: impulse, t_start: 540.0, duration: 0.5, force: [8.0, -8.0, 0.0], sitl: shove}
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
