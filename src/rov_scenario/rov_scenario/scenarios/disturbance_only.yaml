# C1 alone: the unmeasured marine-current change, no thruster fault (AFD must answer "disturbance").
name: disturbance_only
description: "Ellipse, C1 only: current (0.3, 0.1) m/s in [30, 60] s, nominal (0.2, 0.2) m/s"
duration_s: 150.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
  changes:
    - {t_start: 30.0, t_end: 60.0, value: [0.3, 0.1]}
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
