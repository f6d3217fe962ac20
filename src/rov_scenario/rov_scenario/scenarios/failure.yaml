# Total failure (beyond the paper, which assumes w_i > 0): thruster 4 delivers nothing from
# 50 s on. The paper's AFD input (11) needs w_hat > 0; this scenario tests the graph's
# reaction to a case outside the paper's assumption. Chosen, not from the paper.
name: failure
description: "Ellipse, total failure of thruster 4 (w4 = 0) at 50 s"
duration_s: 100.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
faults:
  - {thruster: 4, t: 50.0, kind: failure}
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
