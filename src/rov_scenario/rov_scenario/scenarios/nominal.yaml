# The paper's trajectory with nothing going wrong: no fault, no disturbance, the true current
# equals the nominal one the controller knows.
name: nominal
description: "Ellipse of Fig. 5, no fault, no disturbance, current = nominal (0.2, 0.2) m/s"
duration_s: 150.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]        # m/s, known to the control law (5.1)
noise: true
reference:
  type: ellipse
  center_x: 0.0
  center_y: 0.0
  semi_axis_x: 30.0
  semi_axis_y: 20.0
  period_s: 120.0
  heading: tangent
  ramp_s: 10.0
