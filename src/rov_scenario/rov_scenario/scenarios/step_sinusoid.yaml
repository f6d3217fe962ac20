# Additive forces (beyond the paper): a 400 N step along +X (world) in [30, 50] s and a slow
# 0.05 Hz sinusoid of 300 N along Y with 100 N m in yaw over [60, 100] s (e.g. tether tugging).
# Chosen, not from the paper.
name: step_sinusoid
description: "Ellipse, step force in [30, 50] s and slow sinusoidal force in [60, 100] s"
duration_s: 110.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
disturbances:
  - {kind: step, t_start: 30.0, t_end: 50.0, force: [400.0, 0.0, 0.0]}
  - {kind: sinusoid, t_start: 60.0, t_end: 100.0, force: [0.0, 300.0, 100.0], frequency_hz: 0.05}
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
