# Open-water test case: no current, no noise, at rest at the origin; unit tests drive the
# plant with hand-chosen thrust here. No `reference`: not meant for the closed loop.
name: hover_still
description: "At rest at the origin, no current, no noise, no events"
duration_s: 60.0
initial_state:
  x1: [0.0, 0.0, 0.0]
  x2: [0.0, 0.0, 0.0]
noise: false
