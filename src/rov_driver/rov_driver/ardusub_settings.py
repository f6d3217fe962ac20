"""
The ArduSub driver's parameters and what is built of them, without middleware.

`PARAMETERS`: the node's read-only parameters (defaults, units and sources:
config/ardusub_driver.yaml). `DriverConfig.from_values` turns their values ({name: value}, as
`declare_settings(...).as_dict()` gives them) into the typed parts the driver's steps use: the
thrusters' motors and RC channels, the force -> PWM map through the chosen thrust curve
(`thrust_curve.profile`: `sitl`, ArduSub SITL's model, or `t200_16v`, Blue Robotics' T200 at
16 V for a real BlueROV2) and the autopilot parameters the driver sets and restores.
"""

from dataclasses import dataclass
from typing import Any

from rov_driver.ardusub import MODES, MOTOR_FUNCTION_BASE, MotorChannel, PwmMap
from rov_driver.ardusub_params import ParamLedger
from rov_driver.sitl_events import ENCODINGS
from rov_driver.vehicle_driver import THRUSTER_COUNT
from rov_msgs_py.node_main import Param

THRUST_CURVES = ('sitl', 't200_16v')
"""thrust_curve.profile: 'sitl' = thrust_curve.{pwm_us,force_n,deadband_n}; 't200_16v' = the
same under thrust_curve.t200_16v."""


def _curve_rows(prefix: str, what: str) -> tuple[Param, ...]:
    return (
        Param(
            f'{prefix}.deadband_n', f'N; |force| up to this -> neutral ({what})', range=(0.0, 1e4)
        ),
        Param(f'{prefix}.pwm_us', f'us; PWM table of the thrust curve, increasing ({what})'),
        Param(f'{prefix}.force_n', f'N; force table, increasing, 0 at neutral ({what})'),
    )


PARAMETERS = (
    Param('mavlink_url', 'pymavlink connection URL (tcp:HOST:PORT, udpin:ADDR:PORT, ...)'),
    Param('source_component', '-; our MAVLink component id (system id 255)', range=(1, 255)),
    Param('heartbeat_rate_hz', 'Hz; GCS HEARTBEAT rate', range=(1.0, 100.0)),
    Param('link_timeout_s', 's; no autopilot HEARTBEAT this long -> link lost', range=(0.1, 60.0)),
    Param('reconnect_interval_s', 's; between connection attempts', range=(0.05, 60.0)),
    Param('request_retry_s', 's; an unanswered request is sent again', range=(0.05, 60.0)),
    Param(
        'param_attempts',
        '-; PARAM_REQUEST_READs / PARAM_SETs of one parameter without its PARAM_VALUE -> error',
        range=(1, 100),
    ),
    Param('io_rate_hz', 'Hz; MAVLink poll and send timer', range=(10.0, 2000.0)),
    Param(
        'odometry_rate_hz',
        'Hz; SET_MESSAGE_INTERVAL of LOCAL_POSITION_NED and ATTITUDE',
        range=(0.1, 400.0),
    ),
    Param('pair_tolerance_s', 's; ATTITUDE vs LOCAL_POSITION_NED time_boot_ms', range=(0.0, 1.0)),
    Param('clock_window_s', 's; window of the time_boot_ms offset minimum', range=(0.01, 600.0)),
    Param('max_odom_age_s', 's; |now - stamp| beyond this -> not forwarded', range=(0.001, 60.0)),
    Param('odom_reliable', 'publish /rov/odom reliable instead of sensor-data best effort'),
    Param(
        'publish_clock',
        "publish /clock from the autopilot's time_boot_ms and stamp odometry with it (SITL)",
    ),
    Param('world_origin.x_m', "m; the mission's world origin in the EKF frame (ENU), x"),
    Param('world_origin.y_m', "m; the mission's world origin in the EKF frame (ENU), y"),
    Param('world_origin.yaw_rad', 'rad; the world X axis from east, counter-clockwise'),
    Param('flight_mode', "ArduSub mode set per link ('' = leave it)", choices=('', *MODES)),
    Param('arm', 'arm once per link, disarm on exit if the driver armed'),
    Param('manual_control_rate_hz', 'Hz; neutral MANUAL_CONTROL, 0 = none', range=(0.0, 100.0)),
    Param(
        'rc_override_time_s', 's; RC_OVERRIDE_TIME while running, -1 = leave', range=(-1.0, 120.0)
    ),
    Param('restore_timeout_s', 's; on exit, the wait for the restores', range=(0.1, 60.0)),
    Param('command_timeout_s', 's wall; no command this long -> neutral PWM', range=(0.001, 0.5)),
    Param('rc_keepalive_s', 's; an unchanged RC override is sent again', range=(0.01, 1.0)),
    Param('log_throttle_s', 's wall; between repeated warnings', range=(0.001, 3600.0)),
    Param('neutral_pwm_us', 'us; the no-thrust PWM', range=(800, 2200)),
    Param('sitl_scenario', "scenario whose events are applied to SITL ('' = none)"),
    Param('vehicle_file', "vehicle profile of the pushes' p1, p6 ('' = ardusub_sitl)"),
    Param(
        'sitl_engine_fail',
        "SIM_ENGINE_FAIL's encoding: index (4.5), mask (4.6+), auto (from its PARAM_VALUE type)",
        choices=('auto', *ENCODINGS),
    ),
    Param('thrust_curve.profile', 'the thrust curve of force -> PWM', choices=THRUST_CURVES),
    *_curve_rows('thrust_curve', 'profile sitl'),
    *_curve_rows('thrust_curve.t200_16v', 'profile t200_16v'),
) + tuple(
    row
    for i in range(1, THRUSTER_COUNT + 1)
    for row in (
        Param(f'thrusters.t{i}.motor', f'ArduSub motor (SERVOn) of thruster {i}', range=(1, 16)),
        Param(
            f'thrusters.t{i}.direction',
            f"+1, or -1 if the motor's positive thrust points against thruster {i}'s arrow",
            range=(-1, 1, 2),
        ),
        Param(
            f'thrusters.t{i}.rc_channel',
            f'RC channel passed through to thruster {i} (12..18)',
            range=(12, 18),
        ),
    )
)
"""The driver's parameters (defaults: config/ardusub_driver.yaml), read-only."""


def curve_prefix(profile: str) -> str:
    """Return the parameter prefix of a thrust_curve.profile's table."""
    if profile not in THRUST_CURVES:
        raise ValueError(
            f'thrust_curve.profile = {profile!r}: expected one of {" | ".join(THRUST_CURVES)}'
        )
    return 'thrust_curve' if profile == 'sitl' else f'thrust_curve.{profile}'


def pwm_map(v: dict[str, Any], thrusters: list[MotorChannel]) -> PwmMap:
    """Return the force -> PWM map of the values' thrust_curve.profile."""
    prefix = curve_prefix(str(v.get('thrust_curve.profile', 'sitl')))
    return PwmMap(
        thrusters,
        v[f'{prefix}.force_n'],
        v[f'{prefix}.pwm_us'],
        float(v[f'{prefix}.deadband_n']),
        int(v['neutral_pwm_us']),
    )


@dataclass
class DriverConfig:
    """What the driver's steps are built of: see the module docstring."""

    values: dict[str, Any]
    thrusters: list[MotorChannel]
    pwm_map: PwmMap
    targets: dict[str, float]
    fallbacks: dict[str, float]

    @classmethod
    def from_values(cls, v: dict[str, Any]) -> 'DriverConfig':
        """Build from {parameter: value}; ValueError names a parameter that does not fit."""
        if not str(v['mavlink_url']).strip():
            raise ValueError(
                'parameter mavlink_url: expected a pymavlink URL, got an empty string'
            )
        thrusters = [
            MotorChannel(
                v[f'thrusters.t{i}.motor'],
                v[f'thrusters.t{i}.direction'],
                v[f'thrusters.t{i}.rc_channel'],
            )
            for i in range(1, THRUSTER_COUNT + 1)
        ]
        pwm = pwm_map(v, thrusters)
        targets = {k: float(x) for k, x in pwm.servo_functions().items()}
        fallbacks = {
            f'SERVO{t.motor}_FUNCTION': float(MOTOR_FUNCTION_BASE + t.motor) for t in thrusters
        }
        if float(v['rc_override_time_s']) >= 0.0:
            targets['RC_OVERRIDE_TIME'] = float(v['rc_override_time_s'])
        return cls(dict(v), thrusters, pwm, targets, fallbacks)

    def ledger(self) -> ParamLedger:
        return ParamLedger(dict(self.targets), dict(self.fallbacks))

    def summary(self, odom_topic: str, cmd_topic: str) -> str:
        """Return the start-up log line: what goes where, what is set and restored."""
        v = self.values
        return (
            f'ArduSub on {v["mavlink_url"]}: odometry at {v["odometry_rate_hz"]:g} Hz -> '
            f'{odom_topic}; {cmd_topic} -> RC ch {[t.rc_channel for t in self.thrusters]} passed '
            f'through to motors {[t.motor for t in self.thrusters]} (thrust curve '
            f'{v["thrust_curve.profile"]}); will set {self.targets} (confirmed, restored on '
            'exit), '
            f'mode {v["flight_mode"] or "(left)"}, arm {v["arm"]}'
        )
