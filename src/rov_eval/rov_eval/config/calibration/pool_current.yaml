# Calibration mission (scripts/calibrate.py), disturbance: pool_nominal with an unmeasured current
# change (a pool pump or an outflow) of 0.05 m/s: about 6 N of drag at the mission's 0.45 m/s, 15 % of
# the total thrust of a BlueROV2 at that speed. Values chosen.
name: pool_current
description: "Pool ellipse as pool_nominal; a current change (0.04, 0.03) m/s in [30, 60] s, no fault"
duration_s: 120.0
initial_state:
  x1: [2.0, -1.0, 0.3]         # m, m, rad; anywhere in the pool: the reference starts here. Chosen
  x2: [0.0, 0.0, 0.0]          # m/s, m/s, rad/s; at rest
current:
  nominal: [0.0, 0.0]          # m/s; still water, known to the control law
  changes:
    - {t_start: 30.0, t_end: 60.0, value: [0.04, 0.03]}   # m/s; unmeasured (0.05 m/s), chosen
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
