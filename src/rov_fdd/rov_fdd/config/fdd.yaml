# Fault detection and diagnosis (rov_fdd): detector_node, isolator_node, supervisor_node.
# ROS 2 parameter format. Equation, table and section numbers refer to the paper (Baldini et al.).
# Each value states its unit and where it comes from: "Table 1", a paper section, a derivation
# (written out here or in src/rov_fdd/README.md), or "chosen, not from the paper".
# Integer-looking doubles carry a decimal point (rclpy rejects an int for a double parameter).
/**:
  ros__parameters:
    # --- node settings (detector_node, isolator_node, supervisor_node) ---
    mode: lockstep               # lockstep (simulation: reliable deep input queues) | realtime (vehicle driver: sensor-data QoS odometry)
    vehicle_file: ''             # ROS parameter file with vehicle.* and thrusters.*; '' = the bundled rov_model vehicle.yaml
    stale_timeout_s: 0.5         # s; detector: input older than this (node clock) is stale; supervisor: this much wall time without a residual is ERROR until the next one. Chosen: 100 samples at 200 Hz
    log_throttle_s: 2.0          # s wall; between repeated error messages. Chosen
    status_period_s: 1.0         # s (residual time); period of /rov/fdd/status besides transitions. Chosen
    isolation_timeout_wall_s: 10.0   # s wall; supervisor gives up on a missing isolation result. Chosen
    # s wall; a starting supervisor waits this long for the controller's W_hat in force (/rov/control/w_hat,
    # transient local) before starting from supervisor.w_hat_initial, so W_hat survives its restart. Chosen:
    # discovery on one host takes 0.1-0.5 s; the residual samples of the wait are answered afterwards
    w_hat_restore_wall_s: 2.0
    # s; a stamp this far behind the newest is a new time base (restarted vehicle or simulator): the
    # stream is resynchronised, not rejected until it catches up (detector, supervisor). Chosen: 200 samples at 200 Hz
    stamp_resync_s: 1.0
    # samples of history on the inputs: the isolator is not in the lockstep chain and may fall
    # behind by up to this many samples (10 s at 200 Hz) without losing one; the detector and the
    # supervisor are in the chain (at most a step behind) and use 50, which in real time is 0.25 s at
    # 200 Hz (half of stale_timeout_s) of delay on a busy host without a lost sample. Chosen, not
    # from the paper.
    queue_depth_isolator: 2000
    queue_depth: 50
    fdd:
      # Hz; processing rate of the SMO and the LPF (9) and of the identification's grid (paper 5.1: 200 Hz).
      # Not the odometry's rate: samples arrive at the source's own rate (sim.yaml odom_rate_hz, a vehicle's
      # navigation: 10-200 Hz) and the detector bridges the grid steps between them (detector.py "Real
      # timing"); the window rules below are in seconds, on the stamps that arrive (rov_fdd/sampling.py).
      rate_hz: 200.0
      # m/s; the nominal marine current (V_cx, V_cy) available to the control law and the observer (paper 5.1)
      current_estimate: [0.2, 0.2]
    observer:
      # 1/s; K = diag(k1, k3, k5) of the sliding surface s = e2 + K e1 (6)-(7). Chosen, not from the paper:
      # on s = 0 the position error decays as exp(-k t) (1 s time constant) while the 0.01 m position
      # noise enters s only as k * 0.01 m/s; h k = 0.005 << 2 keeps the discrete surface stable.
      k: [1.0, 1.0, 1.0]
      # m/s^2 (rad/s^2); rho >= ||M^-1 (tau - tau_c)|| (section 3). Derivation for our thrusters
      # (README "rho"): tau - tau_c = B(psi) (W u_bar - W_hat u_c) + d with |u_i| <= u_max = 3500 N, so
      # ||M^-1 B_alpha||_2 = 2 l_alpha / p6 = 4.24e-4 and ||W u_bar - W_hat u_c||_2 <= 4 u_max give 5.94;
      # a current error of 0.2 m/s adds ~0.1. Rounded up: 6.0.
      rho: 6.0
      # m/s^2 (rad/s^2); gamma_1, gamma_3, gamma_5 > 0 of Gamma = diag(rho + gamma_i) (7). Chosen, not from
      # the paper: the reaching margin, ||s|| decreases by at least h gamma per sample while not sliding.
      gamma: [1.0, 1.0, 1.0]
    lowpass:
      # The LPF (9): minimum-order Butterworth (paper 5.1); scipy.signal.buttord gives order 8, fc = 0.661 Hz
      passband_hz: 0.5               # Hz; passband edge (paper 5.1)
      passband_attenuation_db: 0.05  # dB; maximum attenuation in the passband (paper 5.1)
      stopband_hz: 5.0               # Hz; stopband edge (paper 5.1)
      stopband_attenuation_db: 140.0 # dB; minimum attenuation in the stopband (paper 5.1)
    detection:
      # Xi = diag(xi_gain) M of (10); 1 = Xi = M as in Table 1, so ||Xi xi_eq|| ~ ||tau - tau_c|| in N
      xi_gain: [1.0, 1.0, 1.0]
      # N; c1 of (10), Table 1 (300). Kept: our vehicle was sized so that Table 1 applies (vehicle.yaml,
      # kN-class thrusters, 6000 kg with added mass); see README "Detection threshold" for the check
      # against the fault-free residual.
      c1: 300.0
      # 1 (N per N); c2 of (10), Table 1 (1/15): the threshold grows with ||tau_c|| by 6.7 %
      c2: 0.06666666666666667
      # s; detection is off for this long after start-up or a restart after bad input, while the
      # observer and the LPF (8th order, ~3 s settling) settle; counted from the stamp of the first
      # valid sample (not from t = 0: a vehicle's wall clock starts at ~1.7e9 s). The detector and the
      # supervisor both apply it. Chosen, not from the paper.
      warmup_s: 5.0
      # s; a gap between samples up to this is bridged on the 200 Hz grid (detector.py: straight line
      # between the samples; identification.py: interpolated record), a longer one restarts the
      # observer and invalidates the identification. Derivation: a straight line over a gap g misses a
      # sinusoid at f by at most (2 pi f g)^2 / 8 of its amplitude: 1.2 % at f = 0.5 Hz (the injection)
      # and 2.2 % at the LPF's 0.66 Hz corner for g = 0.1 s (20 samples at 200 Hz). Chosen, not from the paper.
      max_gap_s: 0.1
      # 1 (periods of the source); a slower source's gaps are bridged up to this many of its own periods
      # T when that is longer than max_gap_s: the limit is max(max_gap_s, max_gap_periods T), T the
      # median of the source's last 15 intervals (sampling.SourcePeriod; the record's median interval
      # in the identification). Derivation: one lost sample is a gap of 2 periods, plus half a period of
      # jitter. Measured on ArduSub SITL (issue 25) at 10 Hz odometry (10.3 Hz, T = 0.097 s): with the
      # limit at max_gap_s 0.1 s MAVLink's jitter restarted the detector 52 times in 110 s; 2.5 T =
      # 0.24 s. At 200 Hz 2.5 T = 12.5 ms and max_gap_s rules (the paper unchanged). Chosen, not from the paper.
      max_gap_periods: 2.5
      # s; an odometry sample the real-time controller did not answer (dropped as late, rov_control
      # freshness) is paired with the last tau_c before it, which the thrusters kept, if that tau_c is
      # at most this much older (node_common.StampSync); an older one leaves a gap. Derivation: the
      # controller's watchdog zeroes the thrust after odom_timeout_s = 0.5 s (controller.yaml) without a
      # sample acted on, and publishes that zero; until then the last command holds.
      hold_s: 0.5
    afd:
      amplitude_n: 500.0             # N; a of (11), Table 1
      frequency_hz: 0.5              # Hz; f of (11), Table 1
      duration_s: 10.0               # s; injection time Delta t (paper 5.1 and Fig. 4)
    isolation:
      window_s: 4.0                  # s; the last 4 s of the injection, 800 samples, 0.25 Hz resolution (paper 5.1)
      r_scale: [1.0, 1.0, 1.0]       # R = I3 of (15), Table 1
      # m/s (rad/s), amplitude of the velocity sinusoid at f; c3 of (15). Not Table 1's 1/1000 (the paper's
      # normalization of r is not given): chosen from the measured noise floor of r, by
      # `scripts/closed_loop.py --noise-floor 10`: 90 forced AFD phases without a fault (nominal and
      # disturbance_only, C1 active in 20 of them, seeds 0-9) give Rayleigh scales s = (1.22, 1.22, 1.00)e-4
      # and a largest r of 3.5e-4. A false alarm needs one of 3 components over c3:
      # P_FA <= 3 exp(-c3^2 / (2 s_max^2)); P_FA = 1e-6 per phase gives c3 = s_max sqrt(2 ln(3e6)) = 6.66e-4,
      # rounded up to 7.0e-4 (README "c3 and the false-alarm argument").
      c3: 7.0e-4
      # When a window of stamped velocity samples supports the decision (15) (rov_fdd/sampling.py:
      # WindowRule); otherwise the result is invalid with the reason and the supervisor repeats the
      # injection. r is fitted by least squares on the samples' stamps (goertzel.fit_sinusoid).
      # 1; fraction of the window's window_s the samples must account for at the source's own period T:
      # samples * T >= min_coverage * window_s, T the median interval of the recorded stamps (sampling.py;
      # 800 samples in 4 s at 200 Hz, 100 at 25 Hz). Derivation, at the rate c3 was measured at: with
      # q * 800 samples the Rayleigh scale s of r (c3 above) grows by 1 / sqrt(q), so
      # P_FA(q) = 3 exp(-q c3^2 / (2 s_max^2)) = 3 exp(-16.5 q); P_FA <= 1e-3 per phase for a degraded
      # window needs q >= ln(3000) / 16.5 = 0.49, rounded up to 0.5. Chosen bound, not from the paper.
      min_coverage: 0.5
      # 1 (periods of f); the longest interval of the window without a sample, in periods 1/f (0.5 =
      # 1 s at 0.5 Hz). Derivation (least squares of mean, cos, sin on 2 periods at 200 Hz): one gap of
      # 0.5 period inflates the noise of r by at most 1.21 (1.15 of it from the samples lost), one of
      # 1 period by 1.41 and one of 1.25 periods by 2.1, where the mean and the sinusoid stop being
      # separable. Every half period sampled; chosen, not from the paper.
      max_gap_periods: 0.5
      # 1 (samples); at least this many samples in the window whatever the odometry rate: 8 per period of f
      # over the window's 2 periods (the fit has 3 unknowns per channel). Chosen, not from the paper.
      min_samples: 16
    identification:
      # s; first-order thruster lag assumed by the identification regressor and by the detector's
      # observer input (detector.py "Thruster lag": tau_c through the lag, as the thrusters deliver it):
      # the value of vehicle.yaml thrusters.time_constant (the plant's thruster model). 0.0 = ideal thrusters.
      thruster_time_constant_s: 0.15
      # s; injection start skipped by the identification DFT (the LPF's response to the start of the sinusoid
      # and to the pre-fault past decays first). Chosen, not from the paper; leaves 8 s = 4 periods.
      skip_s: 2.0
      # s; samples kept before the phase so the regressor's filter starts settled. Chosen, not from the paper.
      preroll_s: 10.0
      # 1; an estimated health at or below this is reported as a total failure, w_hat_i = 0 (the allocation
      # then runs on the other three thrusters and AFD stops: README "Total failure"). Chosen, not from the
      # paper: 5 % of nominal thrust, well above the spread of the estimate of a dead thruster (README).
      w_min: 0.05
      # 1 (health); the identified health(s), fitted on each half of the DFT window alone (2 periods each),
      # may differ by at most this; otherwise the response changed during the injection (a fault began, or a
      # disturbance began or ended, inside it) and the phase is repeated (supervisor.afd_tries). Chosen from
      # the measured spread on stationary windows (README "Fault identification", stationarity check).
      max_drift: 0.05
      # 1; a two-thruster hypothesis is physical when both healths lie in [-pair_margin, 1 + pair_margin]
      # (the noise of the estimate of a healthy or a dead thruster). Chosen, not from the paper.
      pair_margin: 0.05
      # 1; fraction of the fault response at f the best single-thruster hypothesis must explain. Chosen,
      # not from the paper: below it the paper's assumption (no disturbance, one new fault) is violated.
      min_fit: 0.8
      # 1; a single-thruster fit this good is taken as it is; below it the two-thruster hypotheses are
      # tried too, and the best physical pair is taken when it explains this much (a fault too small to be
      # detected on its own, w ~ 0.89, is otherwise absorbed into the estimate of the next one: 0.08 off).
      # Chosen from the measured fits: 0.993-1.0 for one new fault on the plant model and in the closed loop,
      # 0.82-0.97 with an earlier undetected fault present (README "Fault identification").
      consistent_fit: 0.98
      # N; smallest force amplitude at f worth identifying (noise floor of the identification DFT is a few N).
      # Chosen, not from the paper.
      min_response_n: 20.0
    supervisor:
      w_hat_initial: [1.0, 1.0, 1.0, 1.0]  # 1; diag(W_hat) at start: healthy vehicle (paper 2.3)
      # s; hold after detection before injecting: the frozen reference lets the vehicle stop (section 4).
      # Chosen, not from the paper.
      settle_s: 8.0
      # s; hold after a new W_hat before resuming, while the allocation takes it in. Chosen, not from the paper.
      identify_hold_s: 1.0
      # s; (10) must hold this long before a detection (rejects single-sample spikes). Chosen, not from the paper.
      persistence_s: 0.1
      # s; the residual must stay under the threshold this long to re-arm detection. Chosen, not from the paper.
      rearm_s: 1.0
      # s; the under-threshold re-arm rule (rearm_s) is considered only this long after the reference is
      # released: the controller's resume ramp (controller.yaml hold.resume_ramp_s = 10 s), during which the
      # vehicle is slower than on the mission and a current error (acting through the drag) gives a smaller
      # residual. Chosen, not from the paper.
      rearm_delay_s: 10.0
      # N; detection also re-arms, from the release on, when e = ||Xi xi_eq|| - threshold changes over the
      # last rearm_rise_window_s W by this much more than its rise over the W before (a step: a new fault,
      # also on top of a persistent disturbance growing back with speed; supervisor.py docstring). Chosen:
      # c1 of Table 1. Measured on campaign --seed 1 runs after releases: at most 158 N without a fault
      # (30 releases of current and force disturbance runs), over 300 N for 39 of 50 faults.
      rearm_rise_n: 300.0
      # s; W of that rule. A fault's residual takes about 1.5 s through the LPF (8th order) to reach c1 from
      # nothing, most of it within 1 s; over 2 s windows the same runs gave up to 335 N without a fault.
      # Chosen, not from the paper.
      rearm_rise_window_s: 1.0
      # s; detection re-arms at the latest this long after the reference is released, whatever the residual
      # does: a slow change (an incipient fault that began during the phase) that neither the rise nor the
      # under-threshold rule sees. A persistent disturbance then costs one more AFD phase (decided
      # disturbance). Chosen, not from the paper: rearm_delay_s (10 s) + 10 s for the under-threshold rule.
      rearm_max_s: 20.0
      # s; a scheduled test (not in the paper): an AFD phase starts by itself once detection has been
      # armed this long with no phase, so that a loss the loop hides from the passive tests (a thruster it
      # hardly asks to push, whose residual (1 - w) b_i u_i stays under thresholds sized for model error)
      # is seen by the injection (11), whose DFT rejects what is constant. 0: off (the paper). Chosen.
      scheduled_s: 0.0
      # s (simulation time); give up on an isolation result this late after the injection ended. Chosen.
      decision_timeout_s: 1.0
      # 1 (injections); an AFD phase whose isolation result is invalid (isolation.min_coverage,
      # max_gap_periods, min_samples; or no result in time) is repeated at once, up to this many
      # injections in all; after the last its decision is "invalid". 3 = two repeats, 20 s more hold at
      # most. Chosen, not from the paper.
      afd_tries: 3
    sequential:
      # The detector: paper = (10) alone with Table 1's c1, c2 (the paper's configuration); cusum = (10)
      # and the CUSUM matched to each thruster's fault signature beside it (rov_fdd/sequential_test.py,
      # issue 27), which also starts a phase after an injection and from every release on. paper stays the
      # default: on 29 campaign scenarios (docs/CAMPAIGN.md, issue 27) cusum isolated 10/10 losses of
      # 0.8 < w <= 0.9 against 6/10 and made no fault decision without a fault, but started 21 phases on
      # no-fault runs against 16 (currents); a >= 1000-run campaign decides. The supervisor runs it, in the
      # node graph and the closed loop alike (rov_fdd/sequential_step.py); with cusum the detector node
      # pairs the controller's allocation into each residual sample for its thrust u.
      test: paper
      # 1; kappa: half the smallest loss the CUSUM is built for (a loss theta > kappa + floor_n / ||g_i||
      # makes C_i grow). Chosen, not from the paper: 0.03, so a loss of 0.1 (w = 0.9) grows at
      # 0.07 ||g_i|| - floor_n, with ||g_i|| = |u_i| ~ 1-3 kN on the paper's ellipse.
      kappa: 0.03
      # N; floor_n: noise floor of the projection z_i. Chosen: the fault-free residual ||Xi xi_eq|| is
      # 30-70 N on the paper's ellipse (closed loop, campaign seed 7, fault_free runs).
      floor_n: 30.0
      # N s; alarm when max_i C_i exceeds this. Calibration run (false-alarm budget), campaign --seed 7, 3 runs
      # per category of (10)'s closed loop replayed through the test (scripts/sequential_calibration.py runs
      # the same in the loop), largest max_i C_i where an alarm counts (not in a settle or an injection):
      # fault_free 0.0, model_error_fault_free 160.7 (0, 52.2), current 67.6, model_error_current 1175.9
      # (148.8, 232.3), disturbance 3145 (33.9, 625), model_error_disturbance 248.4 N s. Budget: no alarm on
      # the fault-free runs with or without model error: 300 N s, 1.9 x their largest 160.7. Currents and
      # forces can exceed it (a force along b_i is a loss's signature): the AFD decides those, as after (10).
      threshold_ns: 300.0
      # s; time constant of the nuisance fit r_a ~ D_a n_a + c_a per body axis (model error). Chosen,
      # not from the paper: 60 s, a fault is a change within seconds (10 s: it absorbs a fault within
      # the seconds the CUSUM needs; the offline check on seed 7 runs gave 20-30 s too short).
      nuisance_s: 60.0
      # 1; bound on each D_a of that fit: a common thruster gain error and a damping error of up to 15 %
      # each (campaign model_error.bound) scale tau_c by at most 0.3; without a bound an axis whose
      # tau_c hardly varies (yaw on the ellipse) fits D_a ~ -1 to its bias. Derivation: 2 x 0.15.
      nuisance_max: 0.3
      # N (N m); ridge of that fit: D_a = cov(r_a, n_a) / (var(n_a) + this^2). An axis whose tau_c varies
      # by less than this (yaw on the ellipse: tens of N m) learns no D_a, its bias c_a takes the residual;
      # without it the yaw fit took D = -0.3 within 2 s of a fault (the controller's answer to the fault
      # correlates n with r). Chosen: 300 N, c1 of Table 1.
      nuisance_spread_n: 300.0
      # 1; no C_i grows while a command is beyond this fraction of its limit: the plant with a common
      # gain error of up to +15 % (campaign model_error.bound) saturates at 1 / 1.15 = 0.87 of the
      # model's command. Derivation, rounded down: 0.85.
      saturation_fraction: 0.85
    # A shorter AFD phase than the paper's (issue 27; rov_fdd/afd_timing.py). `paper` for both keeps the
    # paper's fixed settle_s and Delta t exactly; config/fdd_short_afd.yaml selects the shorter ones.
    afd_timing:
      # paper | sequential; sequential: the injection is judged every period 1/f from skip_s + 1/f on
      # (3, 5, 7, 9 s, then Delta t = 10 s) and stops when two successive check points agree. Chosen.
      window: paper
      # 1; the health estimates of two successive check points (the same thruster) agree within this: a
      # third of issue 27's |w_hat - w| p95 target of 0.03. Chosen.
      agree_tol: 0.01
      # 1; two successive 'disturbance' check points stop the injection when each has ||R r||_inf at most
      # this share of c3, or a force response at f beyond W_hat at most this share of
      # identification.min_response_n. Chosen: half, a margin for the shorter window's larger noise.
      quiet_ratio: 0.5
      # s; the check points' DFT windows start this long after t0 (identification.skip_s, 2 s, at Delta t):
      # check points 3, 5, 7, 9 s, the earliest stop at 5 s. Chosen: with the steady settle the fault began
      # about 3 s (detection delay and settle) before t0, and the LPF (9) holds the pre-fault past for
      # about 2 s; 1 s is half the paper's skip.
      skip_s: 1.0
      # paper | steady; steady: the injection starts after min_settle_s once the vehicle is steady (below).
      settle: paper
      # s; shortest hold before the injection. Chosen: the frozen reference's hard braking takes about 1 s
      # from 1.5 m/s (closed loop, paper scenario, speed 0.15-0.23 m/s 1 s after each of its detections),
      # but with plant/model error an injection from 1 s on made false fault decisions on healthy thrusters
      # (probe, campaign seed 99: 3 of 10 phases of 6 runs, w_hat 0.96-0.98) and from 3 s on none.
      min_settle_s: 3.0
      # s; the vehicle must have been steady this long. Chosen: 100 samples at 200 Hz.
      steady_hold_s: 0.5
      # m/s; planar speed at most this is steady. Chosen: over the 0.28 m/s of the return to the held
      # position after the braking (same runs), which the identification's regressor models.
      steady_speed_mps: 0.3
      # rad/s; yaw rate at most this is steady. Chosen: over the 0.05 rad/s of the same runs.
      steady_yaw_rate: 0.1
