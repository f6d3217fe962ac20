# Real-vehicle driver node `rov_vehicle_driver` (vehicle_driver_node), ROS 2 parameter format.
# It replaces the simulator (docs/ARCHITECTURE.md, topic contract rows 1-3): navigation in ->
# /rov/odom out, /rov/thrusters/cmd in -> normalized thruster commands out, no /clock. Every value
# is CHOSEN, NOT FROM THE PAPER unless a source is named; adapt this file to your vehicle
# (docs/VEHICLE.md). Integer-looking double values carry a decimal point (rclpy rejects an int
# for a double parameter); channel, direction and channel_count are integers.
/**:
  ros__parameters:
    # ---- navigation in, /rov/odom out
    nav_odom_topic: /odometry/filtered   # nav_msgs/Odometry of your EKF (robot_localization's default topic)
    nav_frame_convention: enu    # enu (REP 103/105: z up, yaw CCW, body FLU) |
                                 # ned (x north, z down, heading clockwise from north, body FRD)
    nav_twist_frame: body        # body (nav_msgs/Odometry: twist in child_frame_id) | world (twist in the nav frame)
    max_odom_age_s: 0.5          # s; |wall now - stamp| beyond this -> sample rejected as stale (same as the
                                 # controller's odom_timeout_s, rov_control/config/controller.yaml); chosen
    quaternion_norm_tolerance: 0.01   # -; | |q| - 1 | beyond this -> sample rejected (a broken quaternion); chosen
    odom_reliable: false         # false: sensor-data QoS (best effort, docs/ARCHITECTURE.md topic contract) on
                                 # /rov/odom, which the graph's realtime nodes and its recorder subscribe; true:
                                 # reliable, only for a reliable subscriber of your own (lockstep nodes are one)
    world_origin:                # the mission's `world` frame in the lab's frame (after the ENU conversion)
      x_m: 0.0                   # m; world origin, lab x (example: the pool centre); chosen
      y_m: 0.0                   # m; world origin, lab y; chosen
      yaw_rad: 0.0               # rad; world X axis from the lab x axis, counter-clockwise; chosen
    # ---- /rov/thrusters/cmd in, normalized commands out
    thruster_output_topic: /rov/thrusters/normalized   # std_msgs/Float64MultiArray, one value per channel
    channel_count: 4             # number of vehicle output channels (ESCs); unused channels get 0 (neutral)
    command_timeout_s: 0.25      # s wall; no valid command this long -> neutral on every channel; chosen:
                                 # 50 samples at the controller's 200 Hz, ~1.7 thruster time constants (0.15 s,
                                 # config/vehicle.yaml)
    output_rate_hz: 50.0         # Hz; neutral is re-published at this rate while the watchdog is expired (the
                                 # watchdog is checked at this rate: reaction <= timeout + 1 / rate); chosen
    log_throttle_s: 1.0          # s wall; minimum interval between repeated warnings/errors; chosen
    vehicle_file: ''             # ROS param file with thrusters.u_max; '' = bundled config/vehicle.yaml. Used only
                                 # to warn at start-up when a curve cannot reach +-u_max (the controller's limit)
    # Thrusters 1..4 numbered and signed as in the paper's Fig. 2 (u_i > 0 along the blue arrow).
    #   channel:   0-based output index on the vehicle (ESC number), each used once
    #   direction: +1, or -1 when the thruster's own positive thrust points against Fig. 2's arrow
    #              (reversed propeller or mounting): command = curve(direction * u_i)
    #   deadband_n: N; |direction * u_i| <= deadband_n -> command 0 (no ESC chatter around zero)
    #   curve_force_n / curve_command: the thruster's own force (N) vs normalized command table,
    #              strictly increasing, through (0 N, 0), commands in [-1, 1]; forces beyond the
    #              table are clamped (counted, logged).
    # EXAMPLE CURVE, REPLACE WITH YOUR THRUSTER'S DATASHEET. A plausible curve for the 3.5 kN
    # thrusters of config/vehicle.yaml (u_max = 3500 N): a speed-controlled propeller gives thrust
    # proportional to rpm^2, with rpm proportional to the command, so command = sign(F) sqrt(|F| / 3500 N),
    # sampled at commands 0, +-0.1, ..., +-1.0 (F = 3500 c^2: 35, 140, 315, ... N). Symmetric (a
    # work-class thruster with a symmetric duct/propeller); a real reverse thrust is often 60-90 % of
    # forward: then the controller's u_max must not exceed the smaller extreme (start-up warning).
    # deadband 10 N: 0.3 % of u_max, commands < 0.03 that an ESC does not turn at; chosen.
    thrusters:
      t1:
        channel: 0
        direction: 1
        deadband_n: 10.0
        curve_force_n: [-3500.0, -2835.0, -2240.0, -1715.0, -1260.0, -875.0, -560.0, -315.0, -140.0, -35.0, 0.0,
                        35.0, 140.0, 315.0, 560.0, 875.0, 1260.0, 1715.0, 2240.0, 2835.0, 3500.0]
        curve_command: [-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0,
                        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
      t2:
        channel: 1
        direction: 1
        deadband_n: 10.0
        curve_force_n: [-3500.0, -2835.0, -2240.0, -1715.0, -1260.0, -875.0, -560.0, -315.0, -140.0, -35.0, 0.0,
                        35.0, 140.0, 315.0, 560.0, 875.0, 1260.0, 1715.0, 2240.0, 2835.0, 3500.0]
        curve_command: [-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0,
                        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
      t3:
        channel: 2
        direction: 1
        deadband_n: 10.0
        curve_force_n: [-3500.0, -2835.0, -2240.0, -1715.0, -1260.0, -875.0, -560.0, -315.0, -140.0, -35.0, 0.0,
                        35.0, 140.0, 315.0, 560.0, 875.0, 1260.0, 1715.0, 2240.0, 2835.0, 3500.0]
        curve_command: [-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0,
                        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
      t4:
        channel: 3
        direction: 1
        deadband_n: 10.0
        curve_force_n: [-3500.0, -2835.0, -2240.0, -1715.0, -1260.0, -875.0, -560.0, -315.0, -140.0, -35.0, 0.0,
                        35.0, 140.0, 315.0, 560.0, 875.0, 1260.0, 1715.0, 2240.0, 2835.0, 3500.0]
        curve_command: [-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0,
                        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
