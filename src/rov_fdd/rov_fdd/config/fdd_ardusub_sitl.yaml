# FDD numbers of vehicle profile `ardusub_sitl` (run_graph --vehicle ardusub_sitl brings them: they
# overlay config/fdd.yaml, before --params). ROS 2 parameter format. Each value: unit; the rule
# (rov_eval/calibration.py, config/calibration.yaml: threshold_margin 1.25, afd_headroom_fraction
# 0.5, false_alarm 1e-6); measured; margin.
# Source: calibration runs on ArduSub SITL 4.7.0-dev (vectored_6dof, speedup 1, odometry 50 Hz),
# 2026-12-25, procedure in docs/VEHICLE.md ("FDD numbers measured on SITL"):
#   ff    ardusub_fault_free (600 s, 7 pushes) with the model's numbers (calibrate --vehicle
#         ardusub_sitl: c1 0.47, c2 0.22, c3 7.1e-4): 15 AFD phases, all without a fault;
#   off1  ardusub_fault with (10) off (c1 1e5): fault-free 0-40 s, push at 40 s, w3 = 0.5 at 70 s;
#   off2  its copy with w1 = 0.35 at 80 s, (10) off;
#   x4    ardusub_fault at --sitl-speedup 4 with the model's numbers (2 phases without a fault).
# Fault-free samples: ff outside its AFD phases (+10 s) and its pushes (+10 s), off1/off2 before
# their faults outside the push; 19530 samples after the 5 s warm-up.
# Known limit, measured: SITL's fault-free residual is a model mismatch of about 0.45 ||tau_c||
# (2.6 N at ||tau_c|| 5.3 N on the 4 x 3 m ellipse), larger than what the partial losses add: w3 =
# 0.5 peaks at 0.52 of this threshold, w1 = 0.35 at 0.94, so (10) misses both on this mission.
# The CUSUM (sequential below, beside (10)) sees w1 = 0.35 on SITL; w3 = 0.5 neither test sees.
/**:
  ros__parameters:
    fdd:
      # m/s; the site: SITL has no water current (README: SIM_WIND moves nothing underwater); measured: -; margin: -
      current_estimate: [0.0, 0.0]
    observer:
      # m/s^2 (rad/s^2); thrust bound ||M^-1 B_alpha|| 4 u_max = 384.1 (calibrate --vehicle ardusub_sitl); measured on SITL: max ||xi_eq|| 1.37 (ff); margin: x284
      rho: 390.0
      # m/s^2 (rad/s^2); 0.167 rho (paper profile 1.0 / 6.0); measured: -; margin: -
      gamma: [65.0, 65.0, 65.0]
    detection:
      # N; lowest line over 1.25 x the fault-free residual at the median ||tau_c|| 4.06 N (threshold_line); measured on SITL: max fault-free ||Xi xi_eq|| 2.60 N at ||tau_c|| 5.28 N (off2, 21.3 s); margin: threshold >= x1.28 fault-free residual; pushes (8-15 N, 0.5-1 s) peak at x1.85-3.85 of it (detected); w3 = 0.5 x0.52, w1 = 0.35 x0.94 (missed)
      c1: 1.9
      # N/N; slope of that line; measured on SITL: ||tau_c|| median 4.06, max 5.96 N in the fault-free samples; margin: (with c1)
      c2: 0.27
    afd:
      # N; 0.5 x headroom (u_max 51.48 N, SIM_Submarine); measured on SITL: peak |u_c,i| 4.23 N outside AFD (ff; 5.06 N off2), |u_c + u_aux| <= 24.1 N in AFD (ff); margin: headroom left x2.14
      amplitude_n: 23.0
    isolation:
      # m/s (rad/s); Rayleigh fit of r over the AFD phases without a fault, P_FA 1e-6 per phase (rayleigh_c3); measured on SITL: 17 phases (ff 15, x4 2), scales (1.67, 1.09, 1.34)e-3, max r 8.3e-3 (a push inside the injection); the w3 = 0.5 phase (x4) r max 1.21; margin: x1.10 no-fault max, known fault r/c3 x132
      c3: 0.0092
    identification:
      # N; 0.04 a (fdd.yaml: 20 N of 500 N); measured: -; margin: -
      min_response_n: 0.92
      # s; SITL's thrusters have no dynamics (README, SIM_Submarine.cpp); measured: -; margin: -
      thruster_time_constant_s: 0.0
    supervisor:
      # N; c1 (fdd.yaml: c1 of Table 1); measured: -; margin: -
      rearm_rise_n: 1.9
    sequential:
      # cusum: the CUSUM beside (10) (fdd.yaml sequential.test). Calibration run on ArduSub SITL 4.7.0-dev
      # (speedup 1, 50 Hz; runs cs_ff 600 s, cs_fault, cs_t1 with sequential.test cusum, threshold 1e9,
      # the recorded residual replayed through the test for each floor): it sees w1 = 0.35 (x2.60 of
      # the threshold, 6.7 s after onset), which (10) misses (x0.94); w3 = 0.5 it misses too (x0.07)
      test: cusum
      # N (N m); 0.08571 x the largest thrust (fdd.yaml: 300 N of 3500 N; calibration.yaml
      # sequential_ridge_fraction); measured: largest thrust of a thruster 51.48 N (SIM_Submarine); margin: -
      nuisance_spread_n: 4.5
      # N; quantile 0.95 of max_i z_i, fault-free (calibration.yaml sequential_floor_quantile). Calibration
      # run on ArduSub SITL 4.7.0-dev: measured 19301 fault-free samples (cs_ff 5-460 s, cs_fault and
      # cs_t1 before their faults, pushes and AFD phases +10 s left out): max_i z_i median 0.285, q95 0.915,
      # max 1.155 N; margin: 95 % of samples under it
      floor_n: 0.92
      # N s; 2 x largest fault-free statistic, at least floor_n x 2 s (calibration.yaml sequential_margin,
      # sequential_min_alarm_s). Calibration run on ArduSub SITL 4.7.0-dev: measured largest fault-free
      # statistic 0.340 N s (cs_ff 0.194, cs_fault 0.016, cs_t1 0.340), so floor_n x 2 s = 1.84 decides;
      # margin: x5.6 fault-free; pushes (8-15 N) peak at x1.06-x3.53 (as (10), the AFD decides them);
      # w1 = 0.35 x2.60 (detected 6.7 s after onset), w3 = 0.5 x0.07 (missed)
      threshold_ns: 1.9
