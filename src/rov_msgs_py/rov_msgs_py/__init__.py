"""
Wire contract of the ROV fault-tolerant-control graph.

Message types, topic names, QoS, numpy<->message conversion, and the middleware facade
rov_msgs_py.ros (real rclpy, or the rclpy-compatible runtime rclpy_cyclonedds).
"""
