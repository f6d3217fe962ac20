# Controller node parameters (rov_control), ROS 2 parameter format.
#
# Integer-looking values carry a decimal point: rclpy rejects an integer for a double parameter.
/**:
  ros__parameters:
    mode: lockstep              # lockstep (event-driven on /rov/odom, simulation) | realtime (event-driven, vehicle clock)
    # Hz; the rate the controller expects its odometry at (paper 5.1: 200 Hz; run_graph --odom-rate and launch
    # odom_rate:= set it with the simulator's odom_rate_hz). Both modes are event-driven on /rov/odom (one answer
    # per sample, the thrusters hold it until the next): the rate only sets the realtime gap statistic, a gap
    # over 1.5 periods counts as a missed deadline. Every watchdog is in seconds (odom_timeout_s, odom_max_age_s)
    realtime_rate_hz: 200.0
    # s; odometry this far behind the newest sample is a new time base (restarted vehicle or simulator), not a
    # late sample: chosen, 200 samples at 200 Hz, far beyond any network reordering (a few ms)
    stamp_resync_s: 1.0
    # s; realtime reference time origin; .nan = the first valid odometry's stamp. run_graph passes the run's
    # origin to a restarted controller so the mission's reference continues. Chosen
    reference_origin_s: .nan
    wait_for_supervisor: true   # lockstep: wait for the supervisor's answer to step k-1 once one was seen
    supervisor_timeout_s: 2.0   # s wall; chosen: then log and proceed with the last command
    supervisor_lag_steps: 4   # steps; lockstep: step k applies the supervisor's answer to step k-L; chosen
    odom_timeout_s: 0.5         # s; odometry older than this -> zero thrust (issue 4, safety)
    # s; realtime: odometry older than this when the controller takes it waited behind a stalled
    # publisher or link and is dropped, not acted on (rov_control.freshness); chosen: 10 periods
    # at 200 Hz. Raise it for a navigation source with more latency; the clocks must agree.
    odom_max_age_s: 0.05
    health_period_s: 1.0        # s wall; realtime: period of the 'rov_control: odometry' report; chosen
    path_points: 400            # number of poses in the latched /rov/reference/path (plots, RViz); chosen
    log_throttle_s: 1.0         # s wall; minimum interval between repeated error messages; chosen
    # steps (30 s at 200 Hz); the controller keeps its rows (odometry used, u_c, u_aux, tau_c) of this many
    # steps and sends them to the isolator when an AFD phase holds the reference: the isolator's identification
    # record is identification.preroll_s + supervisor.settle_s + afd.duration_s + 1 s = 29 s (fdd.yaml,
    # rov_fdd.config.build_isolator: 5801 samples) and reaches 11 s before the detection. Chosen: 29 s + 1 s.
    afd_record_samples: 6000
    vehicle_file: ''            # ROS parameter file with vehicle.* and thrusters.*; '' = rov_model's bundled vehicle.yaml
    gains:
      # Two-step backstepping law (backstepping.py); per axis [x, y, psi]. The tracking error obeys
      # e'' + (k1 + k2) e' + (k1 k2 + lambda) e = 0: natural frequency sqrt(0.5 * 1.0 + 0.1) = 0.77 rad/s,
      # damping 1.5 / (2 * 0.77) = 0.97, poles -0.75 +- 0.19j. Chosen, not from the paper:
      #  * well below the thruster lag corner 1 / 0.15 s = 6.7 rad/s (phase lost at 0.77 rad/s: 6.6 deg),
      #  * well below the AFD frequency 2 pi 0.5 Hz = 3.1 rad/s (Table 1), so the feedback does not cancel
      #    the fault-induced ripple that the isolation (15) looks for in the velocities,
      #  * thrust noise from the ~1e-3 m/s velocity noise: M (k1 + k2) 1e-3 = 6000 * 1.5e-3 = 9 N (plus the
      #    drag slope of f), far below the 300 N detection floor c1 (Table 1);
      #  * the unmodelled lag leaves ~ M * dtau/dt * 0.15 s / (k1 k2 + lambda) of error: ~1 cm on the ellipse.
      k1: [0.5, 0.5, 0.5]       # 1/s; virtual-control gain K1 (z1 -> alpha)
      k2: [1.0, 1.0, 1.0]       # 1/s; velocity-error gain K2
      lambda: [0.1, 0.1, 0.1]   # 1/s^2; z1 coupling Lambda in step 2 (1 in the textbook law; Lyapunov weight)
    current_estimate:
      vx: 0.2                   # m/s; nominal current V_cx known to the controller (paper 5.1)
      vy: 0.2                   # m/s; nominal current V_cy known to the controller (paper 5.1)
    reference:
      # Counter-clockwise ellipse of Fig. 5 (the paper gives no numbers; these are the team's paper scenario).
      # Whoever starts the graph (run_graph, graph.launch.py) passes a scenario's reference block and nominal
      # current as these reference.* and current_estimate.* parameters.
      type: ellipse
      center_x: 0.0             # m; chosen
      center_y: 0.0             # m; chosen
      semi_axis_x: 30.0         # m; chosen (semi-axes 30 m and 20 m: a 60 m x 40 m ellipse)
      semi_axis_y: 20.0         # m; chosen
      period_s: 120.0           # s; one lap, chosen
      heading: tangent          # tangent (psi_d along the path velocity) | fixed
      heading_rad: 0.0          # rad; used only with heading: fixed
      ramp_s: 10.0              # s; smooth start from rest (quintic), chosen
      # The other types (rov_control.reference.make_reference) start from the pose of the first odometry the
      # controller takes, so the reference never steps at the start: station_keeping (hold that pose),
      # waypoints (straight rest-to-rest legs), and this ellipse with from_current_pose: true.
      scale: 1.0                # -; ellipse semi-axes times this (a pool-sized ellipse); 1 = the paper scenario's
      from_current_pose: false  # true: the ellipse moved rigidly to start at the first odometry's pose
      # waypoints: x, y, psi, speed (m, m, rad, m/s) per waypoint, flat; psi .nan = along the leg. The
      # placeholder below is no mission: type waypoints needs a scenario's waypoints or waypoints_file
      waypoints: [.nan, .nan, .nan, .nan]
      waypoints_file: ''        # text file, one 'x, y, psi, speed' per line; '' = use waypoints
      # rad/s; peak yaw rate of a waypoint leg's heading change. Chosen: 0.1 rad/s needs ~ I_z' 0.1 / T^2 of
      # yaw moment, a few percent of the paper vehicle's authority
      turn_rate: 0.1
      # type topic: a mission layer publishes geometry_msgs/PoseStamped setpoints (world frame) here; the
      # reference goes from its pose to the latest one, rest to rest, and holds it. Chosen
      topic: /rov/mission/setpoint
      path_topic: /rov/mission/path   # type topic: a nav_msgs/Path here is followed as waypoints (rest at each)
      speed: 0.25               # m/s; type topic: peak speed towards a setpoint; chosen, a pool-scale pace
    hold:
      resume_ramp_s: 10.0       # s; after a freeze the reference re-accelerates from rest over this time (Fig. 8), chosen
    allocation:
      solver: active_set        # active_set (exact, default) | qpsolvers (OSQP reference, ~100x slower)
      thrust_weights: [1.0, 1.0, 1.0, 1.0]   # 1/N; q_i of the thrust-effort cost sum (q_i u_i)^2, equal: chosen
      moment_error_weight: 1.0  # 1/m; k_m in W_v = diag(1, 1, k_m): 1 N m of yaw error costs as 1 N of force; chosen
      w_floor: 1.0e-6           # -; w_hat floor inside the stage-2 cost weights only (keeps them finite); numerics
      max_iterations: 20        # active-set iterations cap (4 variables, 8 bounds: typically 1-4 are needed)
      # N; beta: stage 2 moves the command along the null space of B_alpha (no force) to the nearest point
      # where every working thruster has |u_i| >= beta, so that a loss on any of them leaves a residual
      # (rov_control.allocation, "Minimum load"). 0: off, the paper's minimum-norm allocation (4). Chosen;
      # a vehicle profile sets its own (controller_<profile>.yaml).
      min_load_n: 0.0
    capability:
      # What the vehicle can still do (rov_control.capability, /rov/control/capability): the attainable set of
      # B W_hat u within the thrust limits, computed at start and on every W_hat change.
      # -; a demand counts as attainable when its utilisation gamma (the share of the remaining authority it
      # needs) is <= 1 + this. Chosen: the closed form agrees with linprog to ~1e-12 relative; 1e-6 of the
      # 9.9 kN surge limit is 10 mN, far below any demand the controller resolves
      membership_tolerance: 1.0e-6
      # -; singular values of B W_hat below this times ||B_alpha||_2 count as zero (rank, dimension of the set).
      # Chosen: a thruster counts as lost (rank 2 with another one lost) only when its w_hat is below ~1e-9,
      # i.e. exactly 0 as the identification gives it (rov_fdd); roundoff of B is ~1e-16
      rank_tolerance: 1.0e-9
      # samples of the reference over ramp_s + one period_s at which the mission's demand (the law's
      # zero-error wrench) is evaluated for its peak. Chosen: 130 s / 520 = 0.25 s, 1/480 of a lap; the
      # demand varies over tens of seconds (the ellipse) and the 10 s ramp
      mission_samples: 520
    safe_state:
      # When the mission's wrench can no longer be produced (rov_control.safe_state, issue 26 section 4):
      # hold_or_zero (hold the current pose with what remains, zero thrust where not even that is attainable)
      # | zero (zero thrust) | continue (log and report only). Chosen
      policy: hold_or_zero
      # s of step time; the demand outside the attainable set of B W_hat u (utilisation above
      # 1 + capability.membership_tolerance) for this long, net of the time back inside, ends the mission
      # (rank(B W_hat) < 3 ends it at once). Chosen above the longest stretches of saturation of runs that
      # recover: the paper run 6.0 s from t = 65.5 s (utilisation up to 112 %); the campaign's run 128
      # (tests/test_fdd_campaign_cases.py, w4 = 0.21 in a current change) 14.9 s from 59.8 s (up to 430 %),
      # ended by the AFD hold of the next phase
      unattainable_s: 20.0
