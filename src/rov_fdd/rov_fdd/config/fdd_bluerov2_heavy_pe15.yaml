# FDD numbers of vehicle profile `bluerov2_heavy` calibrated at the issue's +-15 % plant/model error and
# 25 Hz odometry (run_graph --params or campaign --fdd-params this file: it overlays config/fdd.yaml and
# fdd_bluerov2_heavy.yaml, the profile's own, calibrated at +-5 %). ROS 2 parameter format. Each
# value: unit; the measured value; the margin; the rule (rov_eval/calibration.py).
# Source: calibration run: scripts/calibrate.py --vehicle bluerov2_heavy --seed 0 --plant-error 0.15 --odom-rate 25, 2026-12-25
# Plant/model error of the calibration runs: +-15 %; odometry 25 Hz; seeds 0..2; missions fault_free pool_nominal, disturbance pool_current, fault pool_thruster_fault.
# What these numbers cost: (10)'s line is 12.6 N at the median ||tau_c|| of 33.4 N, over the whole
# force of a thruster on the pool mission (|u_i| 8-17 N); the CUSUM's floor 1.4 N and threshold 14 N s
# come from one fault-free run whose model error (thruster angle -14 %, yaw inertia +12 %, lag +14 %)
# leaves 1-2 N along the signatures after the nuisance fit. The campaign at this calibration:
# docs/CAMPAIGN.md (issue 24).
/**:
  ros__parameters:
    fdd:
      # m/s; the site (calibration missions); measured: missions nominal current; margin: -
      current_estimate: [0.0, 0.0]
    observer:
      # m/s^2 (rad/s^2); thrust bound ||M^-1 B_alpha|| 4 u_max = 131.4; measured: max ||xi_eq|| 1.93; margin: x72.6
      rho: 140.0
      # m/s^2 (rad/s^2); 0.167 rho (paper profile 1.0 / 6.0); measured: -; margin: -
      gamma: [24.0, 24.0, 24.0]
    detection:
      # N; lowest line over 1.25 x residual at ||tau_c|| = 33.4 N; measured: max fault-free ||Xi xi_eq|| 13.1 N; margin: threshold >= x1.25 residual; detection disturbance exact x1.37, disturbance plant error x3.01, fault exact x0.31, fault plant error x0.25
      c1: 0.94
      # N/N; slope of that line; measured: ||tau_c|| median 33.4, max 64.1 N; margin: (with c1)
      c2: 0.35
    afd:
      # N; 0.5 x headroom; measured: peak |u_i| 19.5 N of u_max 40.2 N; |u_c + u_aux| <= 17.6 N in AFD; margin: headroom left x2.28
      amplitude_n: 10.0
    isolation:
      # m/s (rad/s); P_FA 1e-06 per phase; measured: 48 windows: max r 0.00121, Rayleigh s_max 0.000374; margin: x1.74 noise max; known fault r/c3 min x157.01
      c3: 0.0021
    identification:
      # N; 0.04 a (fdd.yaml: 20 N of 500 N); measured: -; margin: -
      min_response_n: 0.4
      # s; the profile (the plant's drawn within +-15 %); measured: profile thrusters.time_constant; margin: -
      thruster_time_constant_s: 0.1
    supervisor:
      # N; c1 (fdd.yaml: c1 of Table 1); measured: -; margin: -
      rearm_rise_n: 0.94
    sequential:
      # N (N m); 0.08571 x the largest thrust (fdd.yaml: 300 N of 3500 N); measured: largest thrust of a thruster 51.5 N; margin: -
      nuisance_spread_n: 4.5
      # N; quantile 0.95 of max_i z_i, fault-free; measured: 26 fault-free runs: max_i z_i median 0.256, max 11.2 N; margin: 95.5 % of samples under it
      floor_n: 1.4
      # N s; 2 x largest fault-free statistic, at least floor_n x 2 s; measured: largest fault-free statistic 6.98 N s (per run max 1.33, 4.6, 6.98); margin: x2.00 fault-free; disturbance exact peak x1.20-x1.21; disturbance plant error peak x1.45-x1.50; fault exact delay inf, inf, inf s; fault plant error delay inf, inf, inf s
      threshold_ns: 14.0
