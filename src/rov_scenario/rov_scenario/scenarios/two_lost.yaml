# Two thrusters lost (w = 0) in a row: thruster 1 at 5 s, thruster 2 at 6 s (issue 26 section 4).
# Beyond the paper (which assumes w_i > 0): what is left, thrusters 3 and 4, spans only a plane of
# (X, Y, N), so the vehicle can neither follow the mission nor hold its pose; the controller's
# safe state (rov_control.safe_state) ends the mission. Times chosen: one fault after the
# detector's 5 s warm-up, the second before the AFD phase it triggers, so that one phase sees
# both; 39 s keeps the run short.
name: two_lost
description: "Ellipse, thrusters 1 and 2 lost (w = 0) at 5 s and 6 s: safe state"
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
