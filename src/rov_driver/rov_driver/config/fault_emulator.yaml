# Fault-emulation node `rov_fault_emulator` (fault_emulator_node), ROS 2 parameter format (issue 26).
# Sits between the controller's thruster command and a real vehicle's driver and scales each command
# per thruster: a thruster fault on a vehicle whose propellers are intact (testing the diagnosis in a
# pool). Wiring (docs/VEHICLE.md, "Emulating a thruster fault"): the emulator reads the controller's
# /rov/thrusters/cmd and publishes on output_topic; the driver is started with
# `-r /rov/thrusters/cmd:=/rov/thrusters/cmd_faulty`. Every value is CHOSEN, NOT FROM THE PAPER.
# Integer-looking double values carry a decimal point (rclpy rejects an int for a double parameter).
/**:
  ros__parameters:
    input_topic: /rov/thrusters/cmd          # std_msgs/Float64MultiArray, the controller's 4 forces u (N)
    output_topic: /rov/thrusters/cmd_faulty  # the scaled forces e_i * u_i (N), for the driver (remapped)
    # Tunable: `ros2 param set /rov_fault_emulator thruster_efficiency "[1.0, 1.0, 0.6, 1.0]"`.
    # Dimensionless factors e_i in [0, 1] per thruster of Fig. 2, applied from the next command on;
    # [1.0, 1.0, 1.0, 1.0] = commands forwarded unchanged.
    thruster_efficiency: [1.0, 1.0, 1.0, 1.0]
    # s (the node's ROS time: wall on a vehicle); a new thruster_efficiency is reached linearly over
    # this time from the one in force (an incipient fault); 0.0 = abrupt. Tunable.
    thruster_efficiency_ramp_s: 0.0
    log_throttle_s: 1.0   # s wall; minimum interval between repeated warnings (rejected commands)
