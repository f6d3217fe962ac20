# The campaign's scenario distribution for a pool-sized vehicle, the BlueROV2 Heavy
# (campaign --vehicle bluerov2_heavy brings it, as the profile brings its FDD calibration;
# rov_eval.distribution.VEHICLE_CAMPAIGN_FILES). The schema and the categories of campaign.yaml
# (the paper's vehicle); the base mission is the bundled pool_fault (a 6 m x 4 m ellipse from the
# start pose, 120 s) without its events, and every force, moment, current and time is sized for a
# 20 kg vehicle with 40-51 N per thruster (129.7 N in surge and sway, 34.6 N m in yaw: the
# capability report of bluerov2_heavy) instead of the paper's 6000 kg and 3.5 kN per thruster.
# Forces are the paper distribution's divided by 80 (about the ratio of the thrust limits,
# 3500 N / 45 N), rounded; chosen, not measured on a BlueROV2. Currents are those of a pool pump
# or a harbour's tide at a pier (0.02-0.1 m/s), chosen. ROS 2 parameter format, each value's unit
# beside it.
/**:
  ros__parameters:
    campaign:
      # bundled rov_scenario scenario giving initial state, nominal current, reference and duration
      base_scenario: pool_fault
      # the default mix of campaign.yaml, drawn round-robin (scenario i is category i mod len)
      categories: [fault_free, single, incipient, failure, two_faults, three_faults, current, disturbance,
                   fault_in_disturbance, fault_in_afd, fault_in_rearm, sensor_timing]
      noise_seeds: 100               # 1; as campaign.yaml
      decimals: 3                    # drawn values are rounded to this many decimals
    model_error:
      bound: 0.15                    # 1; +-15 % (issues 24 and 27), as campaign.yaml
    fault:
      t_s: [1.0, 80.0]               # s; onset of a single fault: 40 s before the 120 s mission ends
      w: [0.1, 0.8]                  # 1; health after an abrupt loss: campaign.yaml up to issue 27 (issue 24)
    incipient:
      t_s: [1.0, 60.0]               # s; start of the ramp
      ramp_s: [5.0, 30.0]            # s; ramp length, as campaign.yaml
      w: [0.2, 0.8]                  # 1; final health: campaign.yaml up to issue 27 (issue 24)
    failure:
      t_s: [1.0, 80.0]               # s; onset of w = 0
    sequential:
      first_t_s: [5.0, 20.0]         # s; onset of the first of two or three faults (three end by 100 s)
      gap_s: [25.0, 40.0]            # s; between onsets: more than one AFD cycle, as campaign.yaml
      w: [0.3, 0.8]                  # 1; campaign.yaml up to issue 27 (issue 24)
    current:
      t_s: [1.0, 90.0]               # s; start of the unmeasured change
      duration_s: [2.0, 40.0]        # s; how long it lasts
      delta_m_s: [0.02, 0.1]         # m/s; a pool pump or a tide at a pier (pool_fault: 0.05 m/s)
    disturbance:
      t_s: [1.0, 90.0]               # s; start of the force
      kinds: [impulse, step, sinusoid]   # drawn with equal probability
      impulse_force_n: [6.0, 38.0]       # N; a tether snag or a diver's push: the paper's [500, 3000] / 80
      impulse_s: [0.1, 1.0]              # s; as campaign.yaml
      step_force_n: [1.2, 10.0]          # N; the tether's drag: the paper's [100, 800] / 80
      step_s: [5.0, 40.0]                # s; its duration
      sinusoid_force_n: [1.2, 7.5]       # N; the paper's [100, 600] / 80
      sinusoid_hz: [0.02, 0.2]           # Hz; below the AFD frequency 0.5 Hz, as campaign.yaml
      sinusoid_s: [10.0, 40.0]           # s; its duration
      moment_nm: [-4.0, 4.0]             # N m; yaw moment added to each force: about 1/8 of the 34.6 N m yaw reach
    overlap:
      t_s: [10.0, 40.0]              # s; start of the trigger
      duration_s: [30.0, 50.0]       # s; trigger length (long enough for a whole AFD phase)
      delta_m_s: [0.04, 0.1]         # m/s; current trigger: large enough to be detected (pool_fault's 0.05 m/s was)
      # N; step trigger: over c1 = 2.9 N of fdd_bluerov2_heavy.yaml (+-5 %), but under the 12.6 N of
      # fdd_bluerov2_heavy_pe15.yaml's (10) at the median ||tau_c|| (33.4 N): with that file a step trigger
      # starts its phase only at a low demand or through the CUSUM. Kept: a tether's drag (disturbance.step_force_n)
      step_force_n: [5.0, 10.0]
      w: [0.2, 0.8]                  # 1; campaign.yaml up to issue 27 (issue 24)
      # s after the trigger start, as campaign.yaml (the same settle and injection times)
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
