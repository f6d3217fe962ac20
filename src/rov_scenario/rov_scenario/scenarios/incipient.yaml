# Incipient fault (beyond the paper): thruster 1 loses effectiveness linearly from w = 1 at
# 40 s to w = 0.5 at 60 s. Chosen, not from the paper.
name: incipient
description: "Ellipse, incipient LOE: w1 ramps 1 -> 0.5 over [40, 60] s"
duration_s: 120.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
faults:
  - {thruster: 1, t: 40.0, kind: ramp, t_end: 60.0, w: 0.5}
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
