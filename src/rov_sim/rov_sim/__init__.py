"""
ROV plant simulator.

surge/sway/yaw model (1)-(3), thruster dynamics and saturation, marine current and disturbances,
IMU-grade sensor noise; simulator node.
"""
