"""
The simulator node's parameters (rov_sim.sim_node; defaults: config/sim.yaml), declared once.

Each with its type (from the default), range and description, as both backends declare them.
"""

from rov_msgs_py.node_main import Param

MODES = ('lockstep', 'realtime')
NOISE_NAMES = (
    'position_sigma_m',
    'heading_sigma_rad',
    'velocity_sigma_m_s',
    'yaw_rate_sigma_rad_s',
)
PARAMETERS = (
    Param('scenario', 'bundled scenario name (paper, nominal, ...) or a scenario YAML path'),
    Param('seed', 'sensor-noise seed', range=(0, 2**31 - 1)),
    Param('mode', 'lockstep: step on each command; realtime: a wall-clock timer', choices=MODES),
    Param('rate_hz', 'physics step rate, Hz (plant dt = 1 / rate_hz)', range=(1.0, 10000.0)),
    Param(
        'odom_rate_hz',
        '/rov/odom rate, Hz: every (rate_hz / odom_rate_hz)-th physics step, which must be a '
        'whole number; the command is held between samples',
        range=(0.1, 10000.0),
    ),
    Param(
        'vehicle_file',
        "ROS parameter file with vehicle.* and thrusters.*; '' = bundled vehicle.yaml",
    ),
    Param('substeps', 'RK4 steps per sample', range=(1, 1000)),
    Param(
        'plant_error',
        "plant/model error bound: the plant's parameters times factors in [1 - b, 1 + b] drawn "
        'from the seed (rov_sim.plant_error); 0 = the profile exactly',
        range=(0.0, 0.99),
    ),
    Param(
        'lockstep_timeout_s',
        'wall s without a command after odom_k before stepping with the held command',
        range=(0.001, 3600.0),
    ),
    Param(
        'startup_republish_s',
        'wall s between re-publications of step 0 before the first command',
        range=(0.001, 3600.0),
    ),
    Param('exit_on_complete', "stop at the scenario's duration_s"),
    Param(
        'exit_linger_s',
        'wall s main keeps spinning after completion so the last messages go out',
        range=(0.0, 3600.0),
    ),
    Param(
        'log_throttle_s',
        'wall s between repeated warnings (rejected commands, lockstep timeouts)',
        range=(0.001, 3600.0),
    ),
    Param(
        'lockstep_history_depth',
        'lockstep: samples kept by the reliable /rov/odom and /rov/sim/truth writers',
        range=(1, 1000000),
    ),
    Param(
        'clock_period_s',
        'sim s between /clock messages (rounded to whole steps; 0 = every step); '
        'step 0 and the final step always',
        range=(0.0, 3600.0),
    ),
    Param(
        'thruster_efficiency',
        'run-time fault: 4 factors in [0, 1] multiplying the scenario W(t) per thruster from the '
        'next step on; [1, 1, 1, 1] = none; tunable',
        read_only=False,
    ),
    Param(
        'thruster_efficiency_ramp_s',
        'sim s over which a new thruster_efficiency is reached linearly (0 = abrupt); tunable',
        range=(0.0, 3600.0),
        read_only=False,
    ),
    Param('noise.position_sigma_m', 'white position noise sigma, m', range=(0.0, 1000.0)),
    Param('noise.heading_sigma_rad', 'white heading noise sigma, rad', range=(0.0, 10.0)),
    Param(
        'noise.velocity_sigma_m_s', 'white world-velocity noise sigma, m/s', range=(0.0, 1000.0)
    ),
    Param('noise.yaw_rate_sigma_rad_s', 'white yaw-rate noise sigma, rad/s', range=(0.0, 100.0)),
)
"""The simulator's parameters (defaults: config/sim.yaml), read-only but the thruster_efficiency
ones; the ranges are the descriptors' (both backends reject a value outside them on declare and
set)."""
