# A pool mission on the BlueROV2 Heavy profile (run_graph --vehicle bluerov2_heavy --scenario
# pool_fault; the profile brings its calibrated FDD numbers, fdd_bluerov2_heavy.yaml): the paper's ellipse
# scaled to 6 m x 4 m, 40 s a lap, started from the pose the vehicle has; an unmeasured current
# change (a pool pump, 0.05 m/s) and one abrupt loss of effectiveness of thruster 2. The `faults`
# and `current` blocks are today's scenario schema: a copy with other faults runs as it is.
# Values chosen (pool pace of a BlueROV2; the fault after the current change has settled).
name: pool_fault
description: "Pool ellipse 6 m x 4 m from the start pose; current (0.04, 0.03) m/s in [20, 35] s; w2 = 0.6 at 60 s"
duration_s: 120.0
initial_state:
  x1: [2.0, -1.0, 0.3]         # m, m, rad; anywhere in the pool: the reference starts here. Chosen
  x2: [0.0, 0.0, 0.0]          # m/s, m/s, rad/s; at rest
current:
  nominal: [0.0, 0.0]          # m/s; still water, known to the control law
  changes:
    - {t_start: 20.0, t_end: 35.0, value: [0.04, 0.03]}   # m/s; unmeasured (0.05 m/s), chosen
faults:
  - {thruster: 2, t: 60.0, kind: abrupt, w: 0.6}   # 1, s; chosen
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
