# Hitting an obstacle: a short rectangular force pulse, no fault (beyond the paper).
# 2000 N for 0.5 s is a 1000 N s impulse: about 0.17 m/s velocity change of the 6000 kg
# (with added mass) vehicle, a bump the detector should see and AFD should call a disturbance.
# Chosen, not from the paper.
name: impulse
description: "Ellipse, obstacle hit: 2000 N along -Y (world) plus 300 N m for 0.5 s at 40 s"
duration_s: 80.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
disturbances:
  - {kind: impulse, t_start: 40.0, duration: 0.5, force: [0.0, -2000.0, 300.0]}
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
