# Calibration of the vehicle-dependent FDD numbers (scripts/calibrate.py, rov_eval.calibration).
# ROS 2 parameter format. Each value states its unit and where it comes from; the rules themselves
# are in the docstrings of rov_eval/calibration.py.
/**:
  ros__parameters:
    seeds: 3                     # 1; closed-loop runs per mission and plant (seeds N .. N+2). Chosen: ~1 min per vehicle
    plant_error: 0.15            # 1; the plant's parameters drawn within +-15 % of the profile's (issue 24, issue 27)
    # 1; the threshold (10) at least this many times the largest fault-free residual (exact plant and
    # plant error). Chosen: 25 % above the largest of the measured runs
    threshold_margin: 1.25
    # 1; the observer's rho at least this many times the largest measured ||xi_eq|| (a check on the thrust
    # bound, which it normally exceeds by far). Chosen
    rho_margin: 1.25
    # 1; gamma_i = this times rho: the paper profile's fdd.yaml has gamma = 1.0 with rho = 6.0 (reaching
    # margin 1/6 of the bound). Chosen, not from the paper
    gamma_ratio: 0.16666666666666666
    # 1; AFD amplitude a of (11) = this fraction of the thrust headroom u_max - max |u_i| at the fault-free
    # mission's peak demand (exact plant): u_c + u_aux stays inside the saturation. Chosen
    afd_headroom_fraction: 0.5
    # 1; identification.min_response_n = this times a: fdd.yaml's 20 N of a = 500 N. Chosen, as fdd.yaml
    min_response_fraction: 0.04
    # 1 (per AFD phase); the false-alarm probability that sets c3 (fdd.yaml's c3 argument: 1e-6)
    false_alarm: 1.0e-6
    # The sequential test's vehicle-dependent numbers (rov_fdd/sequential_test.py; rules in
    # rov_eval/calibration.py, measured on the fault-free runs above, with and without plant error, replayed
    # through the test with (10) off, never on the exact model alone):
    # 1 (runs); fault-free runs with plant error added for the false-alarm budget (seeds after `seeds`).
    # Chosen: a budget from 3 runs is one draw of the model error; ~1 s per pool run
    sequential_seeds: 20
    # 1; nuisance_spread_n (the ridge) = this x the largest thrust of a thruster: fdd.yaml's 300 N of the
    # paper vehicle's 3500 N. Derivation (the paper's value in the vehicle's force units)
    sequential_ridge_fraction: 0.08571428571428572
    # 1; floor_n = this quantile of max_i z_i over the fault-free samples (noise floor of the projection).
    # Chosen
    sequential_floor_quantile: 0.95
    # 1; threshold_ns = this x the largest fault-free statistic. Chosen: fdd.yaml's 300 N s was 1.9 x
    sequential_margin: 2.0
    # s; threshold_ns at least floor_n x this (a statistic of 0 on every fault-free run gives no threshold).
    # Chosen
    sequential_min_alarm_s: 2.0
    # Missions per vehicle profile (a bundled scenario name, or a file in config/calibration/): a
    # fault-free one, a disturbance-only one and a known-fault one, and the times (s) of the forced AFD
    # phases of the noise floor of r (fault-free and disturbance missions; the disturbance mission's
    # first two inject while its disturbance acts) and of the known-fault mission (after the fault).
    # `default` serves any other profile or file: the pool missions. Chosen
    missions:
      paper:
        fault_free: nominal
        disturbance: disturbance_only
        fault: fault_only
        forced_afd_fault_free: [15.0, 40.0, 65.0, 90.0, 115.0]
        forced_afd_disturbance: [32.0, 57.0, 82.0, 107.0]
        forced_afd_fault: [75.0, 100.0, 125.0]
      default:
        fault_free: pool_nominal.yaml
        disturbance: pool_current.yaml
        fault: pool_thruster_fault.yaml
        forced_afd_fault_free: [15.0, 40.0, 65.0, 90.0]
        forced_afd_disturbance: [32.0, 47.0, 72.0, 97.0]
        forced_afd_fault: [55.0, 80.0, 100.0]
