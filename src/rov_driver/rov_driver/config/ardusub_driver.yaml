# ArduSub driver node `rov_ardusub_driver` (ardusub_driver_node), ROS 2 parameter format.
# It replaces the simulator on ArduSub (a BlueROV2, or ArduSub SITL): LOCAL_POSITION_NED + ATTITUDE
# over MAVLink -> /rov/odom, /rov/thrusters/cmd -> PWM on the four horizontal motors by RC
# passthrough (SERVOn_FUNCTION = RCINk, RC_CHANNELS_OVERRIDE ch k). Sources:
#   [README] ../shared/ardusub/README.md: ArduSub 4.5.0 SITL, measured (frame vectored_6dof)
#   [SITL]   ArduPilot libraries/SITL/SIM_Submarine.cpp (thrust model), as quoted in [README]
#   [MAV]    MAVLink common.xml (RC_CHANNELS_OVERRIDE, SET_MESSAGE_INTERVAL)
# Every other value is CHOSEN and says so. Integer-looking doubles carry a decimal point (rclpy
# rejects an int for a double parameter).
/**:
  ros__parameters:
    # ---- the link
    mavlink_url: tcp:127.0.0.1:5760   # SITL's SERIAL0 [README]; a BlueROV2 behind BlueOS: udpin:0.0.0.0:14550
    source_component: 190        # -; our MAVLink component id (MAV_COMP_ID_MISSIONPLANNER, as [README]'s smoke test); the system id is 255 (SYSID_MYGCS [README])
    heartbeat_rate_hz: 2.0       # Hz; GCS HEARTBEAT; ArduSub disarms 2.5 s after the last one [README]: >= 1 Hz needed, 2 Hz chosen
    link_timeout_s: 3.0          # s; no autopilot HEARTBEAT (1 Hz [README]) this long -> link lost; chosen (3 missed)
    reconnect_interval_s: 1.0    # s; between connection attempts while there is no link; chosen
    request_retry_s: 1.0         # s; an unanswered SET_MESSAGE_INTERVAL / PARAM_* / mode / arm request is sent again; chosen
    io_rate_hz: 200.0            # Hz; the MAVLink poll (recv_match non-blocking) and send timer: <= 5 ms added delay; chosen
    # ---- odometry
    odometry_rate_hz: 50.0       # Hz; SET_MESSAGE_INTERVAL of LOCAL_POSITION_NED (32) and ATTITUDE (30): 50.3 Hz measured [README]; chosen
    pair_tolerance_s: 0.005      # s; an ATTITUDE pairs with a LOCAL_POSITION_NED within this of its time_boot_ms: 2 ArduSub loops at 400 Hz [README]; chosen
    clock_window_s: 2.0          # s; time_boot_ms -> ROS time: the least-delayed message of this window sets the offset; chosen
    max_odom_age_s: 0.5          # s; a sample this far from now is not forwarded (the controller's odom_timeout_s); chosen
    odom_reliable: false         # false: sensor-data QoS on /rov/odom, as the project's vehicle driver
    publish_clock: false         # true: /clock = the autopilot's time_boot_ms (SITL's simulated time, also at --speedup N), odometry stamped with it; the graph then needs use_sim_time
    world_origin:                # the mission's `world` in the EKF frame converted to ENU (x east, y north, from the EKF origin)
      x_m: 0.0                   # m; chosen
      y_m: 0.0                   # m; chosen
      yaw_rad: 0.0               # rad; world X from east, counter-clockwise; chosen
    # ---- vehicle state the driver sets (logged), undone on exit
    flight_mode: ALT_HOLD          # ALT_HOLD: ArduSub holds depth, roll and pitch with motors 5..8; MANUAL: they stay neutral (at the surface); '' = leave the mode
    arm: true                    # arm once per link (after the passthrough is set); disarm on exit if the driver armed. A disarm by the autopilot or a pilot is kept until the link is made again
    manual_control_rate_hz: 5.0  # Hz; neutral MANUAL_CONTROL (x = y = r = 0, z = 500) so the pilot-input failsafe of a real vehicle (3 s [README]) stays quiet; 0 = none; chosen
    rc_override_time_s: 1.0      # s; RC_OVERRIDE_TIME while the driver runs (ArduSub's default 3 s [README]): a dead driver's last PWM lasts <= 1 s, then output 0 = no thrust [README]; -1 = leave it; chosen
    param_attempts: 5            # -; a PARAM_REQUEST_READ / PARAM_SET sent this many times (request_retry_s apart) without its PARAM_VALUE echo -> ERROR: the driver sets no mode, does not arm and keeps neutral PWM until a new link; chosen
    restore_timeout_s: 3.0       # s; on exit, the wait for the restores' PARAM_VALUE echoes (each PARAM_SET sent again every restore_timeout_s / param_attempts); chosen
    # ---- /rov/thrusters/cmd in, PWM out
    command_timeout_s: 0.25      # s wall; no valid command this long -> neutral PWM (the issue asks <= 0.5 s); chosen, as vehicle_driver.yaml
    rc_keepalive_s: 0.1          # s; an unchanged RC_CHANNELS_OVERRIDE is sent again this often (10 per rc_override_time_s); chosen
    log_throttle_s: 1.0          # s wall; minimum interval between repeated warnings/errors; chosen
    neutral_pwm_us: 1500         # us; no thrust [SITL]
    # ---- a scenario's events on SITL (rov_driver.sitl_events): SIM_ENGINE_FAIL/MUL and SIM_SHOVE_*
    # PARAM_SETs, emulated losses (the command scaled here, before the thrust curve), each at its
    # time from the first odometry published, each published on /rov/faults/injected; the SIM_*
    # parameters set back to no fault on exit. Never on a real vehicle: SIM_* exist only in SITL.
    sitl_scenario: ''            # a bundled scenario name or a YAML path; '' = apply nothing
    vehicle_file: ''             # the vehicle profile of the pushes' p1, p6; '' = ardusub_sitl (run_graph --vehicle sets it)
    sitl_engine_fail: auto       # SIM_ENGINE_FAIL's meaning: index = the 0-based output (ArduSub 4.5, AP_Int8 [README]), mask = a bitmask of outputs (ArduPilot 4.6+, AP_Int32: libraries/SITL/SITL.cpp), auto = from the MAV_PARAM_TYPE of its PARAM_VALUE (INT8: index), read before the first event; chosen
    # One thrust curve for the four T200-class thrusters, in each thruster's own positive direction,
    # chosen by thrust_curve.profile: `sitl` = thrust_curve.{deadband_n,pwm_us,force_n} below
    # (ArduSub SITL's model, or a table of your own there), `t200_16v` = thrust_curve.t200_16v.*
    # (a real BlueROV2's T200 on a 4S battery, 16 V; docs/VEHICLE.md).
    # sitl: [SITL] F = 51.48 N * u|u|, u = (PWM - 1500) / 400, F = 0 for 1475..1525 (deadzone).
    # Sampled every 20 us and just outside the deadzone (1474, 1526): linear interpolation is within
    # 0.04 N of the model (a 1 us PWM step is up to 0.26 N).
    thrust_curve:
      profile: sitl              # sitl | t200_16v; chosen: the bundled default is ArduSub SITL
      deadband_n: 0.2175         # N; |force| up to the deadzone edge's 0.2175 N (PWM 1526 [SITL]) -> neutral
      pwm_us: [1100.0, 1120.0, 1140.0, 1160.0, 1180.0, 1200.0, 1220.0, 1240.0, 1260.0, 1280.0, 1300.0,
               1320.0, 1340.0, 1360.0, 1380.0, 1400.0, 1420.0, 1440.0, 1460.0, 1474.0, 1500.0, 1526.0,
               1540.0, 1560.0, 1580.0, 1600.0, 1620.0, 1640.0, 1660.0, 1680.0, 1700.0, 1720.0, 1740.0,
               1760.0, 1780.0, 1800.0, 1820.0, 1840.0, 1860.0, 1880.0, 1900.0]
      force_n: [-51.48, -46.4607, -41.6988, -37.1943, -32.9472, -28.9575, -25.2252, -21.7503, -18.5328,
                -15.5727, -12.87, -10.4247, -8.2368, -6.3063, -4.6332, -3.2175, -2.0592, -1.1583, -0.5148,
                -0.2175, 0.0, 0.2175, 0.5148, 1.1583, 2.0592, 3.2175, 4.6332, 6.3063, 8.2368, 10.4247,
                12.87, 15.5727, 18.5328, 21.7503, 25.2252, 28.9575, 32.9472, 37.1943, 41.6988, 46.4607,
                51.48]
      # [T200] Blue Robotics, "T200 Public Performance Data 10-20V (September 2019)", the 16 V
      # sheet, https://cad.bluerobotics.com/T200-Public-Performance-Data-10-20V-September-2019.xlsx
      # (linked from https://bluerobotics.com/store/thrusters/t100-t200-thrusters/t200-thruster-r2-rp/);
      # bollard thrust, Basic ESC R3 (BLHeli_S 16.6), one row every 4 us of PWM 1100..1900. Read on
      # 2026-12-25 as two public extractions of that sheet give it, which agree to 0.001 N at 16 V:
      # github.com/zehdari/talos-explained public/data/electrical/t200.json (N = kgf x 9.80665) and
      # github.com/AndreaBedei1/HoloVirtualBattery holoenergy/profiles/thrusters/bluerobotics_t200.json.
      # Every published row outside the dead band, in N: forward (PWM > 1500) 0.400 N at 1532 up to
      # 51.436 N = 5.245 kgf at 1900, reverse 0.356 N at 1468 up to 39.908 N = 4.069 kgf at 1100
      # (the asymmetry of the T200: the table's ends are the saturation, clamped and counted);
      # 1472..1528 give 0 kgf [T200]: the table jumps from neutral 1500 to 1468 / 1532.
      t200_16v:
        deadband_n: 0.356        # N; |force| up to the smaller first measured thrust (reverse, 1468 us [T200]) -> neutral 1500
        pwm_us: [1100.0, 1104.0, 1108.0, 1112.0, 1116.0, 1120.0, 1124.0, 1128.0, 1132.0, 1136.0,
                  1140.0, 1144.0, 1148.0, 1152.0, 1156.0, 1160.0, 1164.0, 1168.0, 1172.0, 1176.0,
                  1180.0, 1184.0, 1188.0, 1192.0, 1196.0, 1200.0, 1204.0, 1208.0, 1212.0, 1216.0,
                  1220.0, 1224.0, 1228.0, 1232.0, 1236.0, 1240.0, 1244.0, 1248.0, 1252.0, 1256.0,
                  1260.0, 1264.0, 1268.0, 1272.0, 1276.0, 1280.0, 1284.0, 1288.0, 1292.0, 1296.0,
                  1300.0, 1304.0, 1308.0, 1312.0, 1316.0, 1320.0, 1324.0, 1328.0, 1332.0, 1336.0,
                  1340.0, 1344.0, 1348.0, 1352.0, 1356.0, 1360.0, 1364.0, 1368.0, 1372.0, 1376.0,
                  1380.0, 1384.0, 1388.0, 1392.0, 1396.0, 1400.0, 1404.0, 1408.0, 1412.0, 1416.0,
                  1420.0, 1424.0, 1428.0, 1432.0, 1436.0, 1440.0, 1444.0, 1448.0, 1452.0, 1456.0,
                  1460.0, 1464.0, 1468.0, 1500.0, 1532.0, 1536.0, 1540.0, 1544.0, 1548.0, 1552.0,
                  1556.0, 1560.0, 1564.0, 1568.0, 1572.0, 1576.0, 1580.0, 1584.0, 1588.0, 1592.0,
                  1596.0, 1600.0, 1604.0, 1608.0, 1612.0, 1616.0, 1620.0, 1624.0, 1628.0, 1632.0,
                  1636.0, 1640.0, 1644.0, 1648.0, 1652.0, 1656.0, 1660.0, 1664.0, 1668.0, 1672.0,
                  1676.0, 1680.0, 1684.0, 1688.0, 1692.0, 1696.0, 1700.0, 1704.0, 1708.0, 1712.0,
                  1716.0, 1720.0, 1724.0, 1728.0, 1732.0, 1736.0, 1740.0, 1744.0, 1748.0, 1752.0,
                  1756.0, 1760.0, 1764.0, 1768.0, 1772.0, 1776.0, 1780.0, 1784.0, 1788.0, 1792.0,
                  1796.0, 1800.0, 1804.0, 1808.0, 1812.0, 1816.0, 1820.0, 1824.0, 1828.0, 1832.0,
                  1836.0, 1840.0, 1844.0, 1848.0, 1852.0, 1856.0, 1860.0, 1864.0, 1868.0, 1872.0,
                  1876.0, 1880.0, 1884.0, 1888.0, 1892.0, 1896.0, 1900.0]
        force_n: [-39.908, -39.723, -39.456, -38.877, -38.255, -37.943, -37.498, -37.276, -36.787, -36.431,
                   -35.853, -35.185, -34.518, -33.851, -33.317, -32.472, -31.894, -31.404, -30.47, -29.803,
                   -29.358, -28.824, -28.068, -27.668, -27.179, -26.556, -26.067, -25.31, -24.999, -24.599,
                   -24.065, -23.353, -23.086, -22.33, -21.93, -21.529, -20.773, -20.417, -19.839, -19.394,
                   -19.038, -18.238, -17.793, -17.304, -16.681, -16.369, -15.791, -15.257, -14.857, -14.59,
                   -14.101, -13.701, -13.211, -12.766, -12.322, -11.788, -11.387, -10.987, -10.809, -10.32,
                   -10.008, -9.608, -9.252, -8.852, -8.541, -8.051, -7.695, -7.295, -7.028, -6.672,
                   -6.361, -6.05, -5.694, -5.293, -5.026, -4.715, -4.359, -4.092, -3.781, -3.47,
                   -3.158, -2.891, -2.535, -2.313, -2.046, -1.779, -1.468, -1.246, -1.023, -0.845,
                   -0.667, -0.489, -0.356, 0.0, 0.4, 0.534, 0.756, 0.979, 1.246, 1.512,
                   1.779, 2.135, 2.447, 2.847, 3.158, 3.514, 3.914, 4.27, 4.626, 5.026,
                   5.471, 5.916, 6.272, 6.672, 7.073, 7.606, 8.007, 8.541, 8.896, 9.297,
                   9.742, 10.142, 10.765, 11.21, 11.61, 12.144, 12.544, 13.033, 13.612, 14.101,
                   14.546, 15.079, 15.569, 16.192, 16.592, 17.259, 17.882, 18.416, 18.949, 19.528,
                   20.061, 20.818, 21.351, 21.752, 22.33, 23.353, 23.842, 24.688, 25.266, 26.022,
                   26.778, 27.045, 27.846, 28.335, 29.18, 29.937, 30.47, 31.093, 31.538, 32.383,
                   33.095, 33.54, 34.429, 35.363, 36.12, 36.653, 37.454, 38.121, 38.788, 39.812,
                   40.657, 41.724, 42.214, 42.97, 44.215, 44.393, 45.594, 46.173, 46.929, 47.418,
                   48.352, 49.153, 49.776, 50.443, 50.754, 51.199, 51.436]
    # Thrusters 1..4 of the paper's Fig. 2 (u_i > 0 along its arrow: forward-right for 1 and 2,
    # forward-left for 3 and 4; 1 front left, 2 rear right, 3 rear left, 4 front right) on ArduSub's
    # vectored frame [README frame table, FRD]: motor 1 front right (PWM > 1500 pushes back-right),
    # 2 front left (back-left), 3 rear right (forward-right), 4 rear left (forward-left). So
    # t1 = -motor 2, t2 = +motor 3, t3 = +motor 4, t4 = -motor 1 (the front thrusters push reverse
    # along Fig. 2; check: 1..4 = 1300, 1300, 1700, 1700 is pure surge [README]).
    #   motor: ArduSub motor n = output SERVOn; rc_channel: RC input passed through to it
    #   (SERVOn_FUNCTION = 50 + rc_channel, RCIN12 = 62 [README]), 12..18 (MANUAL_CONTROL takes
    #   ch1..11 [README]); restored to 32 + n (Motor n) unless it held another value before.
    thrusters:
      t1: {motor: 2, direction: -1, rc_channel: 13}
      t2: {motor: 3, direction: 1, rc_channel: 14}
      t3: {motor: 4, direction: 1, rc_channel: 15}
      t4: {motor: 1, direction: -1, rc_channel: 12}
