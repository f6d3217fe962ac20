# Controller values of vehicle profile `bluerov2_heavy` over config/controller.yaml (run_graph
# --vehicle bluerov2_heavy passes this file to the controller node; the closed loop reads it the same
# way: rov_control.controller_settings.VEHICLE_CONTROLLER_FILES). ROS 2 parameter format.
/**:
  ros__parameters:
    allocation:
      # N; beta of the minimum-load rule (rov_control.allocation): every working thruster commanded at
      # least 5 N where the null space allows. Why: on a pool mission the loop asks little of some
      # thrusters, and after a loss the minimum-norm allocation moves the demand off the weak one
      # (issue 24's +-15 % campaign, seed 11: median command of the faulty thruster 12.8 N before the
      # onset, 2.3 N 5-20 s after), so the loss leaves little residual (1 - w) b_i u_i. Chosen: 1/8 of
      # the weaker T200 limit 40.2 N. Measured (campaign --vehicle bluerov2_heavy --odom-rate 25
      # --plant-error 0.15 --runs 500 --seed 41, CUSUM, before the scheduled test): faults isolated
      # 311 -> 344 of 459, correct 327 -> 346 of 500, but fault decisions without a fault 1 -> 6; at
      # 5 N a loss stays under thresholds sized for +-15 % model error (run 49: w2 = 0.128, u_2 held
      # at 5 N, the CUSUM at 4.2 of 14 N s), which the scheduled test (fdd_bluerov2_heavy.yaml) covers.
      min_load_n: 5.0
