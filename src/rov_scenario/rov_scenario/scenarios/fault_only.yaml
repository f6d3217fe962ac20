# C2 alone: a single abrupt loss of effectiveness, no current change.
name: fault_only
description: "Ellipse, C2 only: w3 = 0.7 at 70 s"
duration_s: 150.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
faults:
  - {thruster: 3, t: 70.0, kind: abrupt, w: 0.7}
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
