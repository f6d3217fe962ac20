# ArduSub SITL (issue 25): SITL's OWN partial fault, a fault outside the paper's model. SITL applies
# pwm' = (pwm - 1000) * SIM_ENGINE_MUL + 1000 to one output (../shared/ardusub/README.md): with
# MUL = 0.5 the neutral 1500 becomes 1250, a constant reverse thrust (an offset), not the paper's
# multiplicative loss of effectiveness. Thruster 2 (rear right, SITL motor 3) at 60 s. Expected:
# isolated to thruster 2, and w_hat whatever SITL's fault looks like through (3): report it as it
# is, not as w = 0.5. Times from the start of the mission (the driver's first odometry). Chosen.
name: ardusub_engine_mul
description: "ArduSub SITL: ellipse 4 x 3 m, SITL's own SIM_ENGINE_MUL = 0.5 on thruster 2 at 60 s"
duration_s: 100.0
initial_state:
  x1: [0.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
faults:
  - {thruster: 2, t: 60.0, kind: abrupt, w: 0.5, sitl: engine_mul}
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
