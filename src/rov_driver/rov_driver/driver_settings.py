"""
The vehicle driver node's parameters (defaults: config/vehicle_driver.yaml) and their rules.

`PARAMETERS` is declared once by rov_driver.vehicle_driver_node; `check_topics` and `build` turn
the declared values into the driver's objects (ValueError with the parameter's name), no
middleware.
"""

from pathlib import Path

from rov_driver.vehicle_driver import (
    CommandWatchdog,
    NavConverter,
    SampleGate,
    ThrustCurve,
    THRUSTER_COUNT,
    ThrusterChannel,
    ThrusterMap,
    WorldOrigin,
)
from rov_msgs_py.node_main import Param
from rov_msgs_py.topics import CLOCK, ODOM, SIM_TRUTH, THRUSTER_CMD

DEFAULT_DRIVER_FILE = Path(__file__).with_name('config') / 'vehicle_driver.yaml'

PARAMETERS = (
    Param('nav_odom_topic', "nav_msgs/Odometry topic of the vehicle's navigation (EKF) solution"),
    Param(
        'nav_frame_convention',
        'enu: REP 103/105, body FLU; ned: x north, z down, heading clockwise, body FRD',
        choices=('enu', 'ned'),
    ),
    Param(
        'nav_twist_frame',
        'body: twist in child_frame_id (nav_msgs standard); world: twist in the nav frame',
        choices=('body', 'world'),
    ),
    Param(
        'max_odom_age_s',
        's; a navigation sample whose |now - stamp| exceeds this is rejected as stale',
        range=(0.001, 3600.0),
    ),
    Param(
        'quaternion_norm_tolerance',
        '-; a sample whose | |q| - 1 | exceeds this is rejected',
        range=(0.0, 1.0),
    ),
    Param('odom_reliable', 'publish /rov/odom reliable instead of sensor-data best effort'),
    Param('world_origin.x_m', "m; the mission's world origin in the lab frame (ENU), x"),
    Param('world_origin.y_m', "m; the mission's world origin in the lab frame (ENU), y"),
    Param('world_origin.yaw_rad', 'rad; the world X axis from the lab x axis, counter-clockwise'),
    Param(
        'thruster_output_topic',
        'std_msgs/Float64MultiArray topic of the normalized channel commands',
    ),
    Param('channel_count', 'number of vehicle output channels', range=(1, 1024)),
    Param(
        'command_timeout_s',
        's wall; no valid thruster command this long -> neutral on every channel',
        range=(0.001, 3600.0),
    ),
    Param(
        'output_rate_hz',
        'Hz; watchdog check and neutral re-publication rate',
        range=(0.01, 10000.0),
    ),
    Param(
        'log_throttle_s',
        's wall; minimum interval between repeated warnings and errors',
        range=(0.001, 3600.0),
    ),
    Param(
        'vehicle_file',
        "ROS parameter file with thrusters.u_max; '' = bundled vehicle.yaml (start-up check only)",
    ),
) + tuple(
    row
    for i in range(1, THRUSTER_COUNT + 1)
    for row in (
        Param(
            f'thrusters.t{i}.channel',
            f'0-based vehicle output channel of thruster {i} (Fig. 2)',
            range=(0, 1023),
        ),
        Param(
            f'thrusters.t{i}.direction',
            f"+1, or -1 if thruster {i}'s own positive thrust points against Fig. 2's arrow",
            range=(-1, 1, 2),
        ),
        Param(
            f'thrusters.t{i}.deadband_n',
            f'N; |force| up to this gives the neutral command 0 (thruster {i})',
            range=(0.0, 1.0e6),
        ),
        Param(
            f'thrusters.t{i}.curve_force_n',
            f"N; thruster {i}'s thrust table, strictly increasing, contains 0",
        ),
        Param(
            f'thrusters.t{i}.curve_command',
            f'normalized commands in [-1, 1] for curve_force_n (thruster {i}), increasing',
        ),
    )
)
"""The driver's parameters (defaults: config/vehicle_driver.yaml), read-only; the ranges are the
descriptors' (both backends reject a value outside them on declare); the thrust tables are checked
by ThrustCurve, which names the thruster."""


def check_topics(v: dict) -> None:
    """Refuse an empty topic name, or an output on a contract topic (ValueError)."""
    for name in ('nav_odom_topic', 'thruster_output_topic'):
        if not v[name]:
            raise ValueError(f'parameter {name}: expected a topic name, got an empty string')
    if v['thruster_output_topic'] in (ODOM, THRUSTER_CMD, CLOCK, SIM_TRUTH):
        raise ValueError(
            f'parameter thruster_output_topic: {v["thruster_output_topic"]} is a contract topic'
        )


def build(v: dict) -> tuple[NavConverter, SampleGate, ThrusterMap, CommandWatchdog]:
    """Return the driver's converter, gate, thruster map and watchdog of the values `v`."""
    converter = NavConverter(
        str(v['nav_frame_convention']),
        WorldOrigin(v['world_origin.x_m'], v['world_origin.y_m'], v['world_origin.yaw_rad']),
        str(v['nav_twist_frame']),
        float(v['quaternion_norm_tolerance']),
    )
    channels = []
    for i in range(1, THRUSTER_COUNT + 1):
        p = f'thrusters.t{i}.'
        curve = ThrustCurve(
            v[p + 'curve_force_n'],
            v[p + 'curve_command'],
            float(v[p + 'deadband_n']),
            name=f'thrusters.t{i}',
        )
        channels.append(ThrusterChannel(v[p + 'channel'], v[p + 'direction'], curve))
    return (
        converter,
        SampleGate(float(v['max_odom_age_s'])),
        ThrusterMap(channels, v['channel_count']),
        CommandWatchdog(float(v['command_timeout_s'])),
    )
