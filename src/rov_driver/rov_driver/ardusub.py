"""
ArduSub driver algorithms: MAVLink frames and clock, force -> PWM, the autopilot session's state.

What the ArduSub driver (`ardusub_driver_node`) computes, with neither middleware nor pymavlink
(numbers in, numbers out), after ../shared/ardusub/README.md (ArduSub 4.5.0 SITL, measured):

* `nav_sample`: LOCAL_POSITION_NED (earth NED, m, m/s) + ATTITUDE (body FRD against NED, rad,
  rad/s) -> a `NavSample` in the `ned` convention with world-frame velocities, which
  `vehicle_driver.NavConverter('ned', origin, 'world')` turns into the contract state (ENU/FLU,
  REP 103/105): x_enu = y_ned, y_enu = x_ned, psi = pi/2 - yaw_ned, (u, v) the world velocity
  in the heading frame, r = -(heading rate of the Euler angles).
* `OdometryPairing`: one sample per LOCAL_POSITION_NED, with the ATTITUDE of (nearly) the same
  time_boot_ms.
* `BootClock`: time_boot_ms -> ROS time by the smallest (arrival - boot) offset seen over a window
  (the least-delayed message); a reboot (time_boot_ms going back) starts it again.
  `AutopilotTime`: time_boot_ms as a clock of its own that never goes back (/clock from SITL).
* `PwmMap`: forces u_1..u_4 of (3) (N, Fig. 2) -> PWM (us) per RC channel through the thrust
  curve (`vehicle_driver.ThrustCurve` on (PWM - neutral) / half range) and each thruster's ArduSub
  motor and direction.
* `ParamLedger` (rov_driver.ardusub_params, imported here for its callers): the autopilot
  parameters the driver changes, their values before it did, what is still to set or to restore.
* `rc_override_values`: the 18 RC_CHANNELS_OVERRIDE fields, everything but our channels ignored.
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Sequence

from rov_driver.ardusub_params import ParamLedger  # noqa: F401 (re-exported for its callers)
from rov_driver.vehicle_driver import NavSample, ThrustCurve, THRUSTER_COUNT

GCS_SYSID = 255
"""ArduSub's SYSID_MYGCS default: RC overrides and the GCS failsafe's heartbeats only from it."""
MODES = {'STABILIZE': 0, 'ACRO': 1, 'ALT_HOLD': 2, 'POSHOLD': 16, 'MANUAL': 19}
"""ArduSub custom_mode numbers (ArduSub/mode.h) of the modes the driver may select."""
RC_CHANNELS = 18
RC_FIRST_FREE = 12
"""ch1..11 are overridden by ArduSub on every MANUAL_CONTROL (README): passthrough uses 12..18."""
RCIN_FUNCTION_BASE = 50
"""SERVOn_FUNCTION = 50 + k passes RC input channel k through (RCIN1 = 51, RCIN12 = 62)."""
MOTOR_FUNCTION_BASE = 32
"""SERVOn_FUNCTION = 32 + n is ArduSub's motor n (Motor1 = 33): the value restored by default."""


def attitude_quaternion(
    roll: float, pitch: float, yaw: float
) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the ZYX Euler angles (rad): body FRD against NED for ATTITUDE."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def heading_rate(roll: float, pitch: float, q: float, r: float) -> float:
    """Return d(yaw)/dt of ZYX Euler angles: (q sin(roll) + r cos(roll)) / cos(pitch)."""
    c = math.cos(pitch)
    if abs(c) < 1e-6:
        return float('nan')
    return (q * math.sin(roll) + r * math.cos(roll)) / c


@dataclass(frozen=True)
class Position:
    """LOCAL_POSITION_NED: time_boot_ms (ms), x, y, z (m) and vx, vy, vz (m/s), earth NED."""

    time_boot_ms: int
    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float


@dataclass(frozen=True)
class Attitude:
    """ATTITUDE: time_boot_ms (ms), roll, pitch, yaw (rad) and body rates (rad/s), FRD vs NED."""

    time_boot_ms: int
    roll: float
    pitch: float
    yaw: float
    rollspeed: float
    pitchspeed: float
    yawspeed: float


def nav_sample(t: float, pos: Position, att: Attitude) -> NavSample:
    """Return a `NavSample` (ned convention, world-frame twist) stamped t (s) of one pair."""
    return NavSample(
        t,
        (pos.x, pos.y, pos.z),
        attitude_quaternion(att.roll, att.pitch, att.yaw),
        (pos.vx, pos.vy, pos.vz),
        (
            att.rollspeed,
            att.pitchspeed,
            heading_rate(att.roll, att.pitch, att.pitchspeed, att.yawspeed),
        ),
    )


class OdometryPairing:
    """
    Pair each LOCAL_POSITION_NED with the latest ATTITUDE within tolerance_s of it.

    A position whose attitude has not come yet waits for the next ATTITUDE (ArduPilot sends both in
    one stream slot, either first); one pair per position, none without a matching attitude.
    """

    def __init__(self, tolerance_s: float) -> None:
        if not (math.isfinite(tolerance_s) and tolerance_s >= 0.0):
            raise ValueError(f'pair_tolerance_s: expected a time >= 0 s, got {tolerance_s!r}')
        self.tolerance_ms = 1000.0 * tolerance_s
        self.attitude: Attitude | None = None
        self._pending: Position | None = None

    def reset(self) -> None:
        self.attitude, self._pending = None, None

    def _match(self, pos: Position, att: Attitude | None) -> bool:
        return att is not None and abs(att.time_boot_ms - pos.time_boot_ms) <= self.tolerance_ms

    def add_position(self, pos: Position) -> tuple[Position, Attitude] | None:
        if self.attitude is not None and self._match(pos, self.attitude):
            self._pending = None
            return pos, self.attitude
        self._pending = pos
        return None

    def add_attitude(self, att: Attitude) -> tuple[Position, Attitude] | None:
        self.attitude = att
        pos, self._pending = self._pending, None
        if pos is not None and self._match(pos, att):
            return pos, att
        return None


class BootClock:
    """
    Autopilot time (time_boot_ms) -> local time (s), the offset the smallest seen over window_s.

    offset_k = arrival_k - boot_k; the least-delayed message of the last window_s gives the offset
    (a sliding minimum: the transport's delay and jitter drop out, a slow clock drift is followed
    within window_s). time_boot_ms going back by more than reboot_s means a reboot: start again.
    """

    def __init__(self, window_s: float, reboot_s: float = 1.0) -> None:
        if not (math.isfinite(window_s) and window_s > 0.0):
            raise ValueError(f'clock_window_s: expected a time > 0 s, got {window_s!r}')
        self.window_s = float(window_s)
        self.reboot_s = float(reboot_s)
        self.reboots = 0
        self._window: deque[tuple[float, float]] = deque()
        self._last_boot: float | None = None

    def reset(self) -> None:
        self._window.clear()
        self._last_boot = None

    def stamp(self, time_boot_ms: int, arrival: float) -> float:
        """Local time (s) of the autopilot's time_boot_ms, given this message's arrival (s)."""
        boot = 1e-3 * float(time_boot_ms)
        if self._last_boot is not None and boot < self._last_boot - self.reboot_s:
            self.reboots += 1
            self.reset()
        self._last_boot = boot if self._last_boot is None else max(boot, self._last_boot)
        offset = float(arrival) - boot
        while self._window and self._window[-1][1] >= offset:
            self._window.pop()
        self._window.append((float(arrival), offset))
        while self._window[0][0] < arrival - self.window_s:
            self._window.popleft()
        return boot + self._window[0][1]


class AutopilotTime:
    """
    time_boot_ms -> the autopilot's time (s) that never goes back, for /clock (SITL at --speedup).

    Boot seconds, plus, after a reboot (time_boot_ms going back by more than reboot_s), the time
    reached before it: the graph's clock stops while the autopilot is away, then goes on.
    """

    def __init__(self, reboot_s: float = 1.0) -> None:
        self.reboot_s = float(reboot_s)
        self.offset = 0.0
        self.last: float | None = None

    def time(self, time_boot_ms: int) -> float:
        boot = 1e-3 * float(time_boot_ms)
        if self.last is not None and boot + self.offset < self.last - self.reboot_s:
            self.offset = self.last - boot
        value = boot + self.offset
        self.last = value if self.last is None else max(self.last, value)
        return value


@dataclass(frozen=True)
class MotorChannel:
    """Thruster i of Fig. 2 on ArduSub: its `motor` (SERVOn), `direction` and `rc_channel`."""

    motor: int
    direction: int
    rc_channel: int


class PwmMap:
    """
    Forces u_1..u_4 (N, Fig. 2) -> {rc_channel: PWM us}, through one thrust curve in PWM.

    Thruster i drives ArduSub motor m_i, passed through from RC channel c_i, with PWM =
    neutral + half_range * curve(direction_i * u_i), rounded to 1 us; the curve's table is in PWM
    (`pwm_us`, increasing, neutral at 0 N) and `half_range_us` = max |PWM - neutral| it may give.
    """

    def __init__(
        self,
        thrusters: Sequence[MotorChannel],
        force_n: Sequence[float],
        pwm_us: Sequence[float],
        deadband_n: float,
        neutral_us: int,
    ) -> None:
        if len(thrusters) != THRUSTER_COUNT:
            raise ValueError(f'expected {THRUSTER_COUNT} thrusters (Fig. 2), got {len(thrusters)}')
        for label, attr in (('motor', 'motor'), ('rc_channel', 'rc_channel')):
            values = [getattr(t, attr) for t in thrusters]
            if len(set(values)) != len(values):
                raise ValueError(f'thrusters.t1..t4.{label}: each must be different, got {values}')
        for i, t in enumerate(thrusters, 1):
            if t.direction not in (1, -1) or isinstance(t.direction, bool):
                raise ValueError(
                    f'thrusters.t{i}.direction: expected +1 or -1, got {t.direction!r}'
                )
            if not 1 <= t.motor <= 16:
                raise ValueError(f'thrusters.t{i}.motor: expected 1..16, got {t.motor!r}')
            if not RC_FIRST_FREE <= t.rc_channel <= RC_CHANNELS:
                raise ValueError(
                    f'thrusters.t{i}.rc_channel: expected {RC_FIRST_FREE}..{RC_CHANNELS} '
                    f'(ArduSub overrides ch1..11 on every MANUAL_CONTROL), got {t.rc_channel!r}'
                )
        offsets = [float(p) - neutral_us for p in pwm_us]
        self.half_range_us = max(abs(o) for o in offsets) if offsets else 0.0
        if not self.half_range_us > 0.0:
            raise ValueError('thrust_curve.pwm_us: expected PWMs other than the neutral')
        self.curve = ThrustCurve(
            force_n, [o / self.half_range_us for o in offsets], deadband_n, name='thrust_curve'
        )
        self.thrusters = tuple(thrusters)
        self.neutral_us = int(neutral_us)
        self.clamped_commands = 0

    def neutral(self) -> dict[int, int]:
        return {t.rc_channel: self.neutral_us for t in self.thrusters}

    def pwm(self, forces: Sequence[float]) -> tuple[dict[int, int], list[int]]:
        """({rc_channel: PWM}, thrusters 1..4 clamped to the curve's range); counts clamping."""
        out, clamped = {}, []
        for i, (t, u) in enumerate(zip(self.thrusters, forces), 1):
            c, hit = self.curve.command(t.direction * float(u))
            out[t.rc_channel] = int(round(self.neutral_us + self.half_range_us * c))
            if hit:
                clamped.append(i)
        if clamped:
            self.clamped_commands += 1
        return out, clamped

    def servo_functions(self) -> dict[str, int]:
        """Return the RC passthrough: {'SERVOm_FUNCTION': RCINc} for each thruster."""
        return {
            f'SERVO{t.motor}_FUNCTION': RCIN_FUNCTION_BASE + t.rc_channel for t in self.thrusters
        }


def rc_override_values(pwm: dict[int, int]) -> list[int]:
    """
    Return the 18 channel fields of RC_CHANNELS_OVERRIDE that set only the channels of `pwm`.

    ch1..8: 65535 = ignore this field; ch9..18: 0 = ignore (MAVLink common.xml).
    """
    values = [65535] * 8 + [0] * (RC_CHANNELS - 8)
    for ch, us in pwm.items():
        values[ch - 1] = int(us)
    return values


@dataclass
class Session:
    """
    What the driver knows of the autopilot on the current link, and the health that follows.

    Times are the driver's monotonic clock (s). `status(now)` -> (level, reason) with level
    'ok', 'warn' or 'error': no link, no HEARTBEAT for link_timeout_s, parameters not applied,
    disarmed (when the driver needs it armed), waiting for the EKF origin.
    """

    link_timeout_s: float
    require_armed: bool
    connected: bool = False
    connect_error: str = ''
    lost_reason: str = ''
    last_heartbeat: float | None = None
    armed: bool = False
    custom_mode: int | None = None
    first_position: float | None = None
    params_applied: bool = False
    params_failed: str = ''
    arm_refused: str = ''

    def start(self) -> None:
        """Start over: a new link, or heartbeats again after a loss."""
        self.last_heartbeat = None
        self.armed = False
        self.custom_mode = None
        self.first_position = None
        self.params_applied = False
        self.params_failed = ''
        self.arm_refused = ''

    def heartbeat_age(self, now: float) -> float | None:
        return None if self.last_heartbeat is None else now - self.last_heartbeat

    def alive(self, now: float) -> bool:
        age = self.heartbeat_age(now)
        return self.connected and age is not None and age <= self.link_timeout_s

    def may_publish(self, now: float) -> bool:
        """Odometry goes out only on a live link, configured, armed if required."""
        return self.alive(now) and self.params_applied and (self.armed or not self.require_armed)

    def status(self, now: float) -> tuple[str, str]:
        if not self.connected:
            why = f': {self.connect_error}' if self.connect_error else ''
            return 'error', f'no link to the autopilot{why}'
        age = self.heartbeat_age(now)
        if age is None:
            why = f' ({self.lost_reason})' if self.lost_reason else ''
            return 'error', f'link up, no HEARTBEAT from the autopilot yet{why}'
        if age > self.link_timeout_s:
            return 'error', f'link lost: no HEARTBEAT for {age:.1f} s'
        if self.params_failed:
            return 'error', (
                f'autopilot parameters not confirmed: {self.params_failed}; not armed, neutral PWM'
            )
        if not self.params_applied:
            return 'error', 'setting the autopilot parameters (RC passthrough)'
        if self.require_armed and not self.armed:
            why = f': {self.arm_refused}' if self.arm_refused else ''
            return 'error', f'autopilot disarmed: neutral PWM, no odometry{why}'
        if self.first_position is None:
            return 'warn', 'waiting for the EKF origin: no LOCAL_POSITION_NED yet'
        return 'ok', 'odometry and thrusters'
