"""
The controller node's parameters (config/controller.yaml), declared once by `controller_node`.

`PARAMETERS` is the table `rov_msgs_py.node_main.declare_settings` declares (type, range,
description); `CORE_PREFIXES` are the blocks ControllerCore.from_param_dict reads.
"""

import dataclasses
from pathlib import Path
from typing import Any, Callable

from rov_control.core import ControllerCore
from rov_control.reference import REFERENCE_TYPES
from rov_control.safe_state import POLICIES as SAFE_STATE_POLICIES
from rov_msgs_py.node_main import Param

DEFAULT_CONTROLLER_FILE = Path(__file__).with_name('config') / 'controller.yaml'
VEHICLE_CONTROLLER_FILES = {
    'bluerov2_heavy': DEFAULT_CONTROLLER_FILE.with_name('controller_bluerov2_heavy.yaml'),
}
"""The controller values of bundled vehicle profiles over controller.yaml, by profile name:
run_graph, the launch file and the closed loop pass them for --vehicle NAME (before --params),
as rov_fdd.config.VEHICLE_FDD_FILES for the FDD nodes."""


def vehicle_controller_file(vehicle: str | Path | None) -> Path | None:
    """Return the controller file of a bundled profile (by name or its file), else None."""
    from rov_model.vehicle_files import bundled_profile_name

    return VEHICLE_CONTROLLER_FILES.get(bundled_profile_name(vehicle) or '')


MODES = ('lockstep', 'realtime')
PARAMETERS = (
    Param(
        'mode',
        'lockstep: event-driven on /rov/odom, waits for the supervisor; realtime: event-driven on '
        '/rov/odom, the latest command in force',
        choices=MODES,
    ),
    Param(
        'realtime_rate_hz',
        "realtime: the vehicle's odometry rate, Hz (a gap over 1.5 periods counts as a "
        'missed deadline)',
        range=(1.0, 1000.0),
    ),
    Param(
        'stamp_resync_s',
        'odometry this far (s) behind the newest is a new time base, not a late sample',
        range=(0.001, 3600.0),
    ),
    Param(
        'reference_origin_s',
        "realtime: reference time origin, s (NaN = the first valid odometry's stamp)",
    ),
    Param('wait_for_supervisor', "lockstep: wait for the supervisor's command answering step k-L"),
    Param(
        'supervisor_timeout_s',
        'wall s to wait for the supervisor before proceeding',
        range=(0.01, 600.0),
    ),
    Param(
        'supervisor_lag_steps',
        "lockstep: step k applies the supervisor's command answering step k-L",
        range=(1, 100),
    ),
    Param('odom_timeout_s', 'odometry older than this (s) -> zero thrust', range=(0.001, 60.0)),
    Param(
        'odom_max_age_s',
        'realtime: odometry older than this (s) when taken is dropped, not acted on',
        range=(0.001, 60.0),
    ),
    Param(
        'health_period_s',
        "realtime: wall s between the 'rov_control: odometry' health reports",
        range=(0.1, 3600.0),
    ),
    Param('path_points', 'poses in the latched /rov/reference/path', range=(2, 100000)),
    Param('log_throttle_s', 'wall s between repeated error messages', range=(0.01, 3600.0)),
    Param(
        'afd_record_samples',
        "steps kept for the isolator's AFD record (>= its identification record)",
        range=(1, 1000000),
    ),
    Param(
        'vehicle_file',
        "ROS parameter file with vehicle.* and thrusters.*; '' = bundled vehicle.yaml",
    ),
    Param('gains.k1', 'backstepping K1 [x, y, psi], 1/s, > 0; tunable', read_only=False),
    Param('gains.k2', 'backstepping K2 [x, y, psi], 1/s, > 0; tunable', read_only=False),
    Param('gains.lambda', 'backstepping Lambda [x, y, psi], 1/s^2, > 0; tunable', read_only=False),
    Param('current_estimate.vx', 'nominal current estimate V_cx, m/s', range=(-10.0, 10.0)),
    Param('current_estimate.vy', 'nominal current estimate V_cy, m/s', range=(-10.0, 10.0)),
    Param('reference.type', 'reference type', choices=REFERENCE_TYPES),
    Param('reference.center_x', 'ellipse centre x, m'),
    Param('reference.center_y', 'ellipse centre y, m'),
    Param('reference.semi_axis_x', 'ellipse semi-axis along x, m'),
    Param('reference.semi_axis_y', 'ellipse semi-axis along y, m'),
    Param('reference.period_s', 'one lap, s'),
    Param('reference.heading', 'heading of the reference', choices=('tangent', 'fixed')),
    Param('reference.heading_rad', 'heading for heading: fixed, rad'),
    Param('reference.ramp_s', 'smooth start from rest, s'),
    Param('reference.scale', 'ellipse semi-axes times this'),
    Param('reference.from_current_pose', "ellipse moved to start at the first odometry's pose"),
    Param('reference.waypoints', 'waypoints x, y, psi, speed (m, m, rad, m/s), flat'),
    Param('reference.waypoints_file', "waypoints file, one 'x, y, psi, speed' per line"),
    Param('reference.turn_rate', "waypoint legs' and setpoints' peak yaw rate, rad/s"),
    Param('reference.topic', 'type topic: the PoseStamped setpoints of a mission layer'),
    Param('reference.speed', 'type topic: peak speed towards a setpoint, m/s'),
    Param('reference.path_topic', 'type topic: nav_msgs/Path followed as waypoints'),
    Param('hold.resume_ramp_s', 're-acceleration time after a freeze, s'),
    Param('allocation.solver', 'allocation solver', choices=('active_set', 'qpsolvers')),
    Param('allocation.thrust_weights', 'thrust-effort weights q_i, 1/N'),
    Param(
        'allocation.moment_error_weight', 'k_m of the allocation-error weight diag(1, 1, k_m), 1/m'
    ),
    Param('allocation.w_floor', 'w_hat floor in the stage-2 cost weights'),
    Param(
        'allocation.min_load_n',
        "each working thruster's command at least this where the null space allows, N",
        range=(0.0, 1.0e6),
    ),
    Param('allocation.max_iterations', 'active-set iteration cap', range=(1, 1000)),
    Param(
        'capability.membership_tolerance',
        'a demand is attainable when its utilisation is <= 1 + this',
        range=(0.0, 0.1),
    ),
    Param(
        'capability.rank_tolerance',
        'singular values of B W_hat below this times ||B_alpha|| count as zero',
        range=(1e-15, 1e-3),
    ),
    Param(
        'capability.mission_samples',
        "reference samples (ramp and one period) for the mission's peak demand",
        range=(1, 100000),
    ),
    Param(
        'safe_state.policy',
        "when the mission's wrench cannot be produced: hold_or_zero, zero or continue",
        choices=SAFE_STATE_POLICIES,
    ),
    Param(
        'safe_state.unattainable_s',
        'step s of demand outside the attainable set that end the mission',
        range=(0.005, 3600.0),
    ),
)
"""The controller's parameters (defaults: config/controller.yaml). Read-only but the backstepping
gains, which `ros2 param set` changes at run time (from the next step on); the reference and
allocation blocks are checked by ControllerCore.from_param_dict, which names the key."""
CORE_PREFIXES = (
    'gains.',
    'current_estimate.',
    'reference.',
    'hold.',
    'allocation.',
    'capability.',
    'safe_state.',
)


def gain_tuners(core: ControllerCore) -> dict[str, Callable[[Any], Callable[[], None]]]:
    """
    Return the tuners of the gains K1, K2 and Lambda of (4) (rov_msgs_py.node_main).

    Each validates a new value (BacksteppingGains: ValueError with the reason) and returns the
    function that applies it from the next step on.
    """

    def tuner(field: str) -> Callable[[Any], Callable[[], None]]:
        def tune(value: Any) -> Callable[[], None]:
            checked = getattr(dataclasses.replace(core.law.gains, **{field: value}), field)
            return lambda: core.set_gains(dataclasses.replace(core.law.gains, **{field: checked}))

        return tune

    return {'gains.k1': tuner('k1'), 'gains.k2': tuner('k2'), 'gains.lambda': tuner('lam')}
