# Monte Carlo diagnosis campaign (rov_eval.campaign): the scenario distribution and the scoring.
# ROS 2 parameter format (read with ros_param_file). Each value states its unit; every bound of
# the distribution is chosen, not from the paper (the paper runs one scenario, Section 5.1), unless said.
# A range [lo, hi] is drawn uniformly; an integer-looking double carries a decimal point.
/**:
  ros__parameters:
    campaign:
      # bundled rov_sim scenario giving initial state, nominal current, reference (the ellipse of Fig. 5)
      # and duration; every generated scenario and its fault-free twin share them
      base_scenario: paper
      # the default mix, drawn round-robin (scenario i is category i mod len): equal shares. sensor_timing
      # (odometry dropout / jitter, rov_sim.sensor_link's timing.odometry block) is in it since issue 15,
      # the four model_error_* categories since issue 27; each addition went last, so scenarios 0..10 of
      # every cycle of 16 are the categories of the first mix (compare older runs with --categories).
      categories: [fault_free, single, incipient, failure, two_faults, three_faults, current, disturbance,
                   fault_in_disturbance, fault_in_afd, fault_in_rearm, sensor_timing,
                   model_error_fault_free, model_error_single, model_error_current, model_error_disturbance]
      # 1; the sensor noise seed of a run is drawn from 0 .. noise_seeds - 1, so the fault-free twins (the
      # tracking RMSE reference, one per noise seed) are shared: a campaign runs N + noise_seeds
      # scenarios, not 2 N. Chosen, not from the paper: 100 noise realizations against 1000 scenarios.
      noise_seeds: 100
      decimals: 3                    # drawn values are rounded to this many decimals (readable YAML, stable hashes)
    model_error:
      # 1; the model_error_* categories (issue 27): each perturbed plant parameter (mass, inertia,
      # damping, thruster lag and common gain, thruster angle and arms; rov_sim.plant_error) is the
      # model's times a factor drawn uniformly in [1 - bound, 1 + bound] per scenario. Issue 27's +-15 %
      bound: 0.15
    fault:
      t_s: [1.0, 110.0]              # s; onset of a single fault: from inside the 5 s detection warm-up to 40 s before the end
      # 1; health after an abrupt loss of effectiveness (0.1: severe, may saturate). Upper bound 0.9, a
      # loss of 10 % (issue 27). The threshold (10) with Table 1's c1 = 300 N alone does not see losses
      # under 20 % at this mission's thrust (closed-loop sweep, 4 thrusters x onsets 20, 45, 80 s:
      # isolated 12/12 at w = 0.75, 10/12 at 0.8, 7/12 at 0.85, 0/12 at 0.9): the bound up to issue 27 was
      # 0.8 for that reason; the CUSUM beside (10) is what sees the rest. Chosen, not from the paper.
      w: [0.1, 0.9]
    incipient:
      t_s: [1.0, 90.0]               # s; start of the ramp
      ramp_s: [5.0, 30.0]            # s; ramp length (w goes linearly from 1 to its final value)
      w: [0.2, 0.9]                  # 1; final health (upper bound: fault.w)
    failure:
      t_s: [1.0, 110.0]              # s; onset of w = 0
    sequential:
      first_t_s: [5.0, 30.0]         # s; onset of the first of two or three faults
      gap_s: [25.0, 40.0]            # s; between onsets: more than one AFD cycle (detection + 8 s settle + 10 s injection + re-arm)
      # 1; health of each (distinct) thruster: three faults at 0.1 leave no controllable vehicle. Upper
      # bound 0.9 as for fault.w (up to issue 27 0.8: campaign seed 1 run 4, w4 = 0.895 at 52.4 s, was
      # never detected by (10) alone)
      w: [0.3, 0.9]
    current:
      t_s: [1.0, 120.0]              # s; start of the unmeasured change (C1 of the paper: 30 s)
      duration_s: [2.0, 60.0]        # s; how long it lasts (C1: 30 s); short ones end inside an AFD phase
      delta_m_s: [0.05, 0.3]         # m/s; size of the change of the current vector (C1: |(0.1, -0.1)| = 0.14)
      # direction of the change: uniform in [0, 2 pi) rad
    disturbance:
      t_s: [1.0, 120.0]              # s; start of the force
      kinds: [impulse, step, sinusoid]   # drawn with equal probability
      impulse_force_n: [500.0, 3000.0]   # N; horizontal force of an impact, random direction (bundled impulse: 2000 N)
      impulse_s: [0.1, 1.0]              # s; impact duration (bundled impulse: 0.5 s)
      step_force_n: [100.0, 800.0]       # N; constant force (bundled step_sinusoid: 400 N)
      step_s: [5.0, 60.0]                # s; its duration
      sinusoid_force_n: [100.0, 600.0]   # N; amplitude (bundled step_sinusoid: 300 N)
      sinusoid_hz: [0.02, 0.2]           # Hz; kept below the AFD frequency 0.5 Hz, whose rejection is not claimed
      sinusoid_s: [10.0, 60.0]           # s; its duration
      moment_nm: [-300.0, 300.0]         # N m; yaw moment added to each force (bundled impulse: 300 N m)
    overlap:
      # fault_in_disturbance, fault_in_afd, fault_in_rearm: a trigger (a current change or a step force,
      # equal probability) starts at t_s; the fault comes at t_s + an offset
      t_s: [10.0, 60.0]              # s; start of the trigger
      duration_s: [30.0, 60.0]       # s; trigger length (long enough for a whole AFD phase)
      delta_m_s: [0.1, 0.3]          # m/s; current trigger: large enough to be detected
      step_force_n: [400.0, 800.0]   # N; step trigger: large enough to be detected
      w: [0.2, 0.9]                  # 1; health after the (abrupt) fault (upper bound: fault.w)
      # s after the trigger start. during: anywhere while it acts, [2, 28] s; afd: detection (~1 s) + settle
      # (8 s) puts the injection at ~[9, 19] s; rearm: after the disturbance decision (~19-20 s), before
      # re-arming (release + rearm_delay_s 10 s). Aimed, not guaranteed: the scoring does not rely on it.
      during_offset_s: [2.0, 28.0]
      afd_offset_s: [10.0, 18.0]
      rearm_offset_s: [21.0, 29.0]
    sensor_timing:
      # odometry link faults, scenario block timing.odometry (rov_sim.sensor_link), no other event
      dropout_rate: [0.0, 0.2]       # 1; probability that a sample is lost
      burst_rate_hz: [0.01, 0.1]     # Hz; loss bursts start at this Poisson rate
      burst_length_s: [0.05, 1.0]    # s; a burst loses every sample this long (0.05 s = the detector's max_gap_s)
      jitter_s: [0.0005, 0.004]      # s; extra delay uniform in [0, jitter_s] per sample (period 0.005 s)
    scoring:
      # 1; |w_hat_i - w_i| at the end of the run, every thruster, for a correct run (the w tolerance of issue 15)
      w_tolerance: 0.05
      # 1; a total failure (w = 0) counts as diagnosed only when W_hat reports it at or below this:
      # the identification's clamp w_min = 0.05 is a 95 % loss, not a failure. Chosen, not from the paper.
      failure_w_hat_max: 0.01
