# Simulator node `rov_sim` (sim_node) and its sensor-noise model, ROS 2 parameter format.
# Every value is CHOSEN, NOT FROM THE PAPER unless a source is named. Integer-looking double
# values carry a decimal point (rclpy rejects an int for a double parameter).
/**:
  ros__parameters:
    scenario: paper            # bundled scenario name (rov_scenario/scenarios/*.yaml) or a YAML path
    seed: 0                    # int; seeds the sensor noise (reproducible runs)
    mode: lockstep             # lockstep | realtime (docs/ARCHITECTURE.md: Lockstep protocol, Real time)
    rate_hz: 200.0             # Hz; physics step (plant dt = 1 / rate_hz), the paper's 200 Hz sample rate (5.1)
    # Hz; rate of /rov/odom (and /rov/sim/truth): every (rate_hz / odom_rate_hz)-th physics step, a whole
    # number (10, 25, 50, 100, 200 at 200 Hz; run_graph --odom-rate, launch odom_rate:=). The plant holds
    # the controller's command over the steps between samples; in lockstep it waits for the answer to each
    # sample only. Default: the paper's 200 Hz (5.1); a navigation source (ArduSub/MAVROS) gives 10-50 Hz.
    odom_rate_hz: 200.0
    vehicle_file: ''           # ROS param file with vehicle.* and thrusters.*; '' = bundled config/vehicle.yaml
    substeps: 1                # RK4 steps per sample (1 at 200 Hz: error ~1e-10 m per step, see tests)
    # 1; plant/model error (run_graph --plant-error, launch plant_error:=): the simulated plant's mass,
    # inertia, damping, thruster lag and common gain, thruster angle and arms are the profile's times
    # factors drawn uniformly in [1 - b, 1 + b] from `seed` (rov_sim.plant_error, the closed loop's draw
    # for the same seed); the controller and the FDD keep the profile's. 0.0 = the profile exactly.
    # Chosen (issue 27 asks for up to 0.15).
    plant_error: 0.0
    lockstep_timeout_s: 5.0    # s wall; no new command this long after odom_k -> log, hold the last command, step.
                               # Long enough that a loaded CI machine never hits it: a timeout means a node stalled.
    startup_republish_s: 0.5   # s wall; before the first command, re-publish step 0 this often (docs/ARCHITECTURE.md, Lockstep protocol 1)
    exit_on_complete: true     # stop spinning (and exit the process) at the scenario's duration_s; false: keep stepping
    exit_linger_s: 0.2         # s wall; keep spinning this long after completion so the last messages go out
    lockstep_history_depth: 400   # samples (2 s at 200 Hz) kept by the reliable odom/truth writers in lockstep,
                                  # so a reader outside the lockstep chain (isolator, recorder) that lags loses none
    # s of sim time; both modes: /clock is published on every round(clock_period_s * rate_hz)-th step
    # (0.05 s = every 10th step, 20 Hz) and always on step 0 and the final step.
    # The per-step time is in every header stamp (copied from the odometry), so /clock only keeps the
    # nodes' ROS time current; each /clock costs every node (5 subscribers) a delivery (on rclpy a
    # callback, one in three of the controller's at 200 Hz in real time). 0 = every step. A node's
    # now() lags by at most clock_period_s, small against the staleness timeouts (0.5 s).
    # Chosen, not from the paper (20 Hz: the rate of a typical simulator clock for logs and tools).
    clock_period_s: 0.05
    # Run-time fault injection (issue 26), tunable: `ros2 param set /rov_sim thruster_efficiency
    # "[1.0, 1.0, 0.6, 1.0]"`. Dimensionless factors e_i in [0, 1] per thruster of Fig. 2; the
    # plant's W(t) = scenario W(t) * e(t) (multiplied: a scenario's own faults still act) from the
    # next step on. [1.0, 1.0, 1.0, 1.0] = no run-time fault (the plant does not multiply at all).
    # Chosen, not from the paper (the paper's faults are the scenario's W(t)).
    thruster_efficiency: [1.0, 1.0, 1.0, 1.0]
    # s of sim time; a new thruster_efficiency is reached linearly over this time from the one in
    # force (an incipient fault); 0.0 = abrupt (as the paper's C2, C3). Chosen.
    thruster_efficiency_ramp_s: 0.0
    log_throttle_s: 1.0        # s wall; minimum interval between repeated warnings (rejected commands, timeouts)
    # Sensor noise on the measured state (/rov/odom), zero-mean white Gaussian per 200 Hz sample,
    # times the scenario's noise scale. Reference sensor: InvenSense MPU-9250 (Product Specification
    # PS-MPU-9250A-01 rev 1.1): gyro rate noise spectral density 0.01 deg/s/sqrt(Hz),
    # accelerometer noise spectral density 300 ug/sqrt(Hz). The paper (5.1) only says the noise is
    # "comparable to a low cost MPU-9250 IMU operating at 200Hz" and assumes x1, x2 "directly measured
    # or properly estimated" (2.1); the pose and velocity figures below are those of such an estimator.
    noise:
      # rad/s; gyro: 0.01 deg/s/sqrt(Hz) over the 100 Hz Nyquist band of 200 Hz sampling:
      # 0.01 * sqrt(100) = 0.1 deg/s = 1.745e-3 rad/s (datasheet: 0.1 deg/s rms total at 92 Hz DLPF).
      yaw_rate_sigma_rad_s: 1.745e-3
      # m/s; world velocity estimate of a DVL-aided strapdown filter: accelerometer velocity random walk
      # 300e-6 * 9.81 = 2.94e-3 m/s/sqrt(s) through a complementary filter of time constant 0.25 s:
      # 2.94e-3 * sqrt(0.25 / 2) = 1.04e-3 m/s. Chosen, not from the paper; small enough that the
      # 4 s Goertzel DFT noise floor (~2 sigma / sqrt(800) ~ 7e-5) sits below Table 2's C1 values.
      velocity_sigma_m_s: 1.0e-3
      # m; white part of a USBL/DVL-aided position estimate (USBL fix noise is slow and mostly
      # filtered out; this is a conservative white stand-in). Chosen, not from the paper.
      position_sigma_m: 0.01
      # rad; heading of a gyro/magnetometer complementary filter: 1 deg rms magnetometer heading
      # (AK8963 in the MPU-9250, calibrated) low-passed at a 0.1 Hz crossover: 1 deg * sqrt(0.157 / 100)
      # = 0.04 deg = 6.9e-4 rad, rounded up to 1.0e-3 rad. Chosen, not from the paper.
      heading_sigma_rad: 1.0e-3
