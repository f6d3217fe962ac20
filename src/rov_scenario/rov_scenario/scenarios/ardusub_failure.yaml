# ArduSub SITL (issue 25; run_graph --vehicle ardusub_sitl --driver ardusub): thruster 4 (front
# right, SITL motor 1) switched off by SITL itself at 50 s: SIM_ENGINE_FAIL = 0 (the 0-based output
# index in ArduSub 4.5) then SIM_ENGINE_MUL = 0, a clean "thruster off" (pwm' = (pwm - 1000) * 0
# + 1000, outside SITL's 1000..2000 band: no thrust; ../shared/ardusub/README.md). Beyond the
# paper, which assumes w > 0. Times from the start of the mission (the driver's first odometry).
# Chosen values.
name: ardusub_failure
description: "ArduSub SITL: ellipse 4 x 3 m, thruster 4 off at 50 s (SIM_ENGINE_FAIL + MUL = 0)"
duration_s: 100.0
initial_state:
  x1: [0.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
faults:
  - {thruster: 4, t: 50.0, kind: failure, sitl: engine_fail}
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
