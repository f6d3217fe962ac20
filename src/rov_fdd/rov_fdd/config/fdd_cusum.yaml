# Issue 27's candidate configuration for the paper vehicle, over config/fdd.yaml (run_graph --params,
# campaign --fdd-params). ROS 2 parameter format. fdd.yaml itself stays the `paper` configuration
# ((10) with Table 1, the paper's settle and Delta t), so the paper scenario is unchanged.
/**:
  ros__parameters:
    sequential:
      test: cusum          # chosen: (10) and the CUSUM beside it (rov_fdd/sequential_test.py)
      # N; the noise floor from the calibration's rule (rov_eval.calibration, issue 24) on the paper
      # vehicle at +-15 % plant error: quantile 0.95 of max_i z_i over 26 fault-free runs (median 16.3 N,
      # max 661 N); fdd.yaml's 30 N was measured on the exact model. Calibration run (docs/CAMPAIGN.md).
      floor_n: 160.0
      # N s; the calibration's rule: 2 x the largest fault-free statistic with plant error (45.4 N s), and
      # at least 2 s of the floor: 320. Calibration run (docs/CAMPAIGN.md, issue 27).
      threshold_ns: 320.0
    afd_timing:
      window: sequential   # chosen: stop the injection once two check points agree (fdd.yaml afd_timing)
