# Three thrusters lost (w = 0) in a row: thrusters 1, 2 and 3 at 5, 6 and 7 s (issue 26 section 4).
# Beyond the paper (which assumes w_i > 0): thruster 4 alone spans one direction of (X, Y, N).
# The identification fits one or two faults, not three, so W_hat stays that of the healthy
# vehicle; the demand outside its attainable set ends the mission (rov_control.safe_state).
# Times chosen as in two_lost.yaml, one more second for the third; 39 s keeps the run short.
name: three_lost
description: "Ellipse, thrusters 1, 2 and 3 lost (w = 0) at 5, 6 and 7 s: safe state"
duration_s: 39.0
# At rest on the reference start point (center_x + semi_axis_x, center_y), heading along the
# counter-clockwise tangent there (psi = pi/2).
initial_state:
  x1: [30.0, 0.0, 1.5707963267948966]
  x2: [0.0, 0.0, 0.0]
current:
  nominal: [0.2, 0.2]
faults:
  - {thruster: 1, t: 5.0, kind: failure}
  - {thruster: 2, t: 6.0, kind: failure}
  - {thruster: 3, t: 7.0, kind: failure}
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
