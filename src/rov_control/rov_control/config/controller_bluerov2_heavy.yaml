# Controller values of vehicle profile `bluerov2_heavy` over config/controller.yaml (run_graph
# --vehicle bluerov2_heavy passes this file to the controller node; the closed loop reads it the same
# way: rov_control.controller_settings.VEHICLE_CONTROLLER_FILES). ROS 2 parameter format.
/**:
  ros__parameters:
    allocation:
      # N; beta of the minimum-load rule (rov_control.allocation): every working thruster commanded at
      # least 5 N where the null space allows. Why: on a pool mission the loop asks little of some
      # thrusters, and after a loss the minimum-norm allocation moves the demand off the weak one
      # (issue 24's +-15 % campaign: median command of the faulty thruster 12.8 N before the onset,
      # 2.3 N 5-20 s after), so the loss leaves no residual (1 - w) b_i u_i: 98 of 500 faults were
      # never detected. Chosen: 1/8 of the weaker T200 limit 40.2 N; a loss 1 - w then leaves at least
      # 5 (1 - w) N along b_i, over the CUSUM floor (fdd_bluerov2_heavy.yaml) from 1 - w ~ 0.3.
      min_load_n: 5.0
