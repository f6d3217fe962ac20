# The simulation of Section 5 of the paper: counter-clockwise elliptic trajectory (Fig. 5)
# with conditions C1-C3 at the paper's times and values.
name: paper
description: "Section 5.1: C1 unmeasured current change in [30, 60] s, C2 w3 = 0.7 at 70 s, C3 w2 = 0.4 at 110 s"
duration_s: 150.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]        # m/s; V_cx = V_cy = 0.2, known to the control law (5.1)
  changes:
    - {t_start: 30.0, t_end: 60.0, value: [0.3, 0.1]}   # C1: unmeasured change, m/s
faults:
  - {thruster: 3, t: 70.0, kind: abrupt, w: 0.7}        # C2
  - {thruster: 2, t: 110.0, kind: abrupt, w: 0.4}       # C3
noise: true
# Passed untouched to the controller (its keys). Ellipse of Fig. 5; values chosen, not from the paper.
reference:
  type: ellipse
  center_x: 0.0
  center_y: 0.0
  semi_axis_x: 30.0
  semi_axis_y: 20.0
  period_s: 120.0
  heading: tangent
  ramp_s: 10.0
