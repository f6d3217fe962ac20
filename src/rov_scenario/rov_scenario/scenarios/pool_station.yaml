# Station keeping in a pool: the paper vehicle (Table 1) holds the pose it has when the graph
# starts (reference type station_keeping: x_d = the first odometry's pose, no step at the start)
# while thruster 3 loses effectiveness. Still water: a pool has no current. The fault is Table
# 1's C2 size (w3 = 0.7), at a time after the start transient; values chosen.
name: pool_station
description: "Station keeping at the start pose, no current, w3 = 0.7 at 20 s"
duration_s: 60.0
# s; the fault at 20 s leaves the 4 s detection window, the supervisor's settle_s, the AFD phase
# and the identification (fdd.yaml) inside the 60 s run. Chosen
initial_state:
  x1: [2.0, -1.0, 0.3]         # m, m, rad; anywhere in the pool: the reference starts here. Chosen
  x2: [0.0, 0.0, 0.0]          # m/s, m/s, rad/s; at rest
current:
  nominal: [0.0, 0.0]          # m/s; still water, known to the control law
faults:
  - {thruster: 3, t: 20.0, kind: abrupt, w: 0.7}   # C2 of Table 1 at 20 s
noise: true
reference:
  type: station_keeping
