# The paper's scenario (Section 5.1, as paper.yaml) behind a lossy, jittered odometry link
# (rov_sim.sensor_link): the FDD chain must give the paper's decisions on real-looking timing.
name: paper_lossy
description: "20 % random odometry loss, 50 ms loss bursts, 2 ms delivery jitter, 1 % reordered; section 5.1: C1 unmeasured current change in [30, 60] s, C2 w3 = 0.7 at 70 s, C3 w2 = 0.4 at 110 s"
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
# Timing faults of the odometry link (values chosen, not from the paper): 20 % of the samples lost
# at random, bursts of 50 ms (10 samples) twice a minute, a delivery delay uniform in [0, 2] ms,
# and 1 % of the samples held back 12 ms (they arrive after two newer ones and are discarded).
timing:
  odometry:
    dropout_rate: 0.2
    burst_rate_hz: 0.033
    burst_length_s: 0.05
    latency_s: 0.0
    jitter_s: 0.002
    reorder_rate: 0.01
    reorder_delay_s: 0.012
