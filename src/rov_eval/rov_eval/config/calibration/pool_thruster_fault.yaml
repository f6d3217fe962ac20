# Calibration mission (scripts/calibrate.py), known fault: pool_nominal with one abrupt
# loss of effectiveness of thruster 2 (w2 = 0.6) at 50 s, after the ramp. Values chosen.
name: pool_thruster_fault
description: "Pool ellipse as pool_nominal; w2 = 0.6 at 50 s, no current"
duration_s: 120.0
initial_state:
  x1: [2.0, -1.0, 0.3]         # m, m, rad; anywhere in the pool: the reference starts here. Chosen
  x2: [0.0, 0.0, 0.0]          # m/s, m/s, rad/s; at rest
current:
  nominal: [0.0, 0.0]          # m/s; still water, known to the control law
faults:
  - {thruster: 2, t: 50.0, kind: abrupt, w: 0.6}   # 1, s; chosen
noise: true
reference:
  type: ellipse
  center_x: 0.0                # m
  center_y: 0.0                # m
  semi_axis_x: 30.0            # m, times scale: 3 m
  semi_axis_y: 20.0            # m, times scale: 2 m
  scale: 0.1                   # 1; a 6 m x 4 m ellipse. Chosen
  period_s: 40.0               # s; one lap. Chosen
  heading: tangent
  ramp_s: 10.0                 # s; smooth start from rest
  from_current_pose: true      # the ellipse moved to start at the first odometry's pose
