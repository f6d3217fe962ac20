"""
Real-vehicle driver algorithms: navigation frame conversion, thrust curves, command watchdog.

The driver (`vehicle_driver_node`) replaces the simulator by honouring the first three rows of the
topic contract (docs/ARCHITECTURE.md): it publishes /rov/odom, consumes /rov/thrusters/cmd and
never publishes /clock. This module holds everything it computes, with no middleware:

* `NavConverter`: a lab's navigation solution (nav_msgs/Odometry, ENU/FLU per REP 103/105 or marine
  NED/FRD) -> the contract state of (2): pose x1 = (x, y, psi) in `world` (the paper's X-Y plane,
  psi counter-clockwise, Fig. 1) and the twist (u, v, r) in `base_link` (forward-left-up),
  optionally re-based on a `WorldOrigin` so the mission's reference is placed in the lab's pool
  frame.
* `SampleGate`: rejects non-finite, out-of-order and stale navigation samples, with counts.
* `ThrustCurve` / `ThrusterMap`: the forces u = [u_1..u_4] of (3) (N, thrusters numbered and signed
  as in Fig. 2) -> one normalized command in [-1, 1] per vehicle channel, through each thruster's
  piecewise-linear force -> command table, a direction sign, a deadband and clamping.
* `CommandWatchdog`: the time since the last valid thruster command, against a timeout.

All angles are radians, forces newtons, times seconds.
"""

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from rov_model.heading import wrap_angle
from rov_model.limits import ThrustLimits
from rov_msgs_py.orientation import quaternion_yaw

CONVENTIONS = ('enu', 'ned')
TWIST_FRAMES = ('body', 'world')
THRUSTER_COUNT = 4


@dataclass(frozen=True)
class WorldOrigin:
    """
    Pose of the mission's `world` frame in the lab's (ENU-converted) navigation frame.

    x_m, y_m: the `world` origin in the lab frame, m; yaw_rad: the angle from the lab's x axis to
    `world`'s X axis, counter-clockwise, rad. The identity (0, 0, 0) uses the lab frame as `world`.
    """

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        for name in ('x_m', 'y_m', 'yaw_rad'):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(
                    f'world_origin.{name} must be finite, got {getattr(self, name)!r}'
                )


@dataclass(frozen=True)
class NavSample:
    """
    One navigation message as received.

    Stamp t (s), position (m), orientation quaternion (x, y, z, w), linear (m/s) and angular
    (rad/s) twist, all in the source's convention.
    """

    t: float
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    linear: tuple[float, float, float]
    angular: tuple[float, float, float]

    def values(self) -> tuple[float, ...]:
        return (self.t, *self.position, *self.orientation, *self.linear, *self.angular)


@dataclass(frozen=True)
class PlanarState:
    """
    The contract state.

    Stamp t (s); pose x, y (m), psi (rad, in (-pi, pi]) in `world`; body-frame (base_link, FLU)
    surge u, sway v (m/s) and yaw rate r (rad/s). World rates of (2): x_dot = u cos psi - v sin
    psi, y_dot = u sin psi + v cos psi, psi_dot = r.
    """

    t: float
    x: float
    y: float
    psi: float
    u: float
    v: float
    r: float

    @property
    def x1(self) -> np.ndarray:
        return np.array([self.x, self.y, self.psi])

    @property
    def x2(self) -> np.ndarray:
        """World-frame rates (x_dot, y_dot, psi_dot) of (2), i.e. B_psi(psi) [u, v, r]^T of (3)."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        return np.array([c * self.u - s * self.v, s * self.u + c * self.v, self.r])


class NavConverter:
    """
    A navigation solution -> the contract state of (2) in `world` / `base_link`.

    `enu` (REP 103/105): x east (or forward), y north (or left), z up, yaw counter-clockwise about
    z, body frame FLU: passed through. `ned` (marine): x north, y east, z down, heading psi_ned
    clockwise from north, body frame FRD. With P the NED<->ENU axis swap (x <-> y, z -> -z) and F =
    diag(1, -1, -1) the FRD -> FLU flip, R_enu_flu = P R_ned_frd F, whose yaw is atan2(R_ned[0,0],
    R_ned[1,0]) = pi/2 - psi_ned for any roll and |pitch| < pi/2 (heading north = psi pi/2, east =
    0). Positions: (x, y)_enu = (y, x)_ned; body twist: (u, v, r)_flu = (u, -v, -r)_frd (a
    starboard sway is negative in FLU, a clockwise turn is a negative yaw rate).

    `twist_frame`: `body` (nav_msgs/Odometry's definition: the twist is in child_frame_id) or
    `world` (some INS drivers publish world-frame velocities; they are rotated into the body frame
    by the converted heading). Heave, roll and pitch are outside the planar model (1) and are
    dropped.

    Finally the pose is re-based on `origin`: p_world = B_psi(yaw_0)^T (p_lab - p_0), psi = psi_lab
    - yaw_0; the body twist does not depend on where `world` is placed.
    """

    def __init__(
        self,
        convention: str = 'enu',
        origin: WorldOrigin = WorldOrigin(),
        twist_frame: str = 'body',
        quaternion_tolerance: float = 1e-2,
    ) -> None:
        if convention not in CONVENTIONS:
            raise ValueError(
                f'nav_frame_convention: expected one of {", ".join(CONVENTIONS)}, got '
                f'{convention!r}'
            )
        if twist_frame not in TWIST_FRAMES:
            raise ValueError(
                f'nav_twist_frame: expected one of {", ".join(TWIST_FRAMES)}, got {twist_frame!r}'
            )
        if not (math.isfinite(quaternion_tolerance) and 0.0 < quaternion_tolerance < 1.0):
            raise ValueError(
                'quaternion_norm_tolerance: expected a value in (0, 1), got '
                f'{quaternion_tolerance!r}'
            )
        self.convention = convention
        self.origin = origin
        self.twist_frame = twist_frame
        self.quaternion_tolerance = float(quaternion_tolerance)
        self._c0, self._s0 = math.cos(origin.yaw_rad), math.sin(origin.yaw_rad)

    def convert(self, sample: NavSample) -> PlanarState:
        """
        Return the contract state of `sample`.

        ValueError if its quaternion is not (close to) unit norm.
        """
        qx, qy, qz, qw = sample.orientation
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        if abs(norm - 1.0) > self.quaternion_tolerance:
            raise ValueError(f'orientation quaternion has norm {norm:.6g}, not 1')
        px, py, _ = sample.position
        vx, vy, _ = sample.linear
        wz = sample.angular[2]
        yaw = quaternion_yaw(qx, qy, qz, qw)
        if self.convention == 'ned':
            px, py = py, px
            yaw = math.pi / 2.0 - yaw
            if self.twist_frame == 'body':
                vy = -vy
            else:
                vx, vy = vy, vx
            wz = -wz
        if self.twist_frame == 'world':
            c, s = math.cos(yaw), math.sin(yaw)
            vx, vy = c * vx + s * vy, -s * vx + c * vy
        dx, dy = px - self.origin.x_m, py - self.origin.y_m
        x = self._c0 * dx + self._s0 * dy
        y = -self._s0 * dx + self._c0 * dy
        psi = wrap_angle(yaw - self.origin.yaw_rad)
        return PlanarState(
            t=float(sample.t), x=x, y=y, psi=psi, u=float(vx), v=float(vy), r=float(wz)
        )


class SampleGate:
    """
    Gate for navigation samples: finite, newer than the last, not too old.

    Accepts a navigation sample only if every number is finite, its stamp is newer than the last
    accepted one, and |now - stamp| <= max_age_s (the navigation and driver clocks must agree: a
    stamp far in the future is as suspect as a stale one). Counts each kind of rejection.
    """

    def __init__(self, max_age_s: float) -> None:
        if not (math.isfinite(max_age_s) and max_age_s > 0.0):
            raise ValueError(f'max_odom_age_s: expected a time > 0 s, got {max_age_s!r}')
        self.max_age_s = float(max_age_s)
        self.last_t: float | None = None
        self.accepted = 0
        self.rejected_non_finite = 0
        self.rejected_out_of_order = 0
        self.rejected_stale = 0

    @property
    def rejected(self) -> int:
        return self.rejected_non_finite + self.rejected_out_of_order + self.rejected_stale

    def check(self, values: Sequence[float], t: float, now: float) -> str | None:
        """None if the sample (stamp t, all its numbers `values`) is accepted, else the reason."""
        if not all(math.isfinite(v) for v in values) or not math.isfinite(t):
            self.rejected_non_finite += 1
            return 'non-finite value (NaN/inf)'
        if self.last_t is not None and t <= self.last_t:
            self.rejected_out_of_order += 1
            return f'stamp {t:.6f} s not newer than the last forwarded {self.last_t:.6f} s'
        age = now - t
        if abs(age) > self.max_age_s:
            self.rejected_stale += 1
            return (
                f'stamp {t:.6f} s is {age:+.3f} s from now ({now:.6f} s), '
                f'beyond {self.max_age_s:g} s'
            )
        self.last_t = float(t)
        self.accepted += 1
        return None


class ThrustCurve:
    """
    One thruster's force -> normalized command table, piecewise linear (`numpy.interp`).

    force_n: strictly increasing forces along the thruster's own positive direction, N; command:
    strictly increasing normalized commands in [-1, 1] (e.g. read off the datasheet's thrust vs
    command plot). The table must map 0 N to the neutral command 0. |force| <= deadband_n -> 0;
    forces outside [force_n[0], force_n[-1]] are clamped to the table's range.
    """

    def __init__(
        self,
        force_n: Sequence[float],
        command: Sequence[float],
        deadband_n: float = 0.0,
        name: str = 'thrust curve',
    ) -> None:
        f = np.asarray(force_n, dtype=float).ravel()
        c = np.asarray(command, dtype=float).ravel()
        if f.size != c.size or f.size < 2:
            raise ValueError(
                f'{name}: curve_force_n and curve_command need the same length >= 2, '
                f'got {f.size} and {c.size}'
            )
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(c))):
            raise ValueError(f'{name}: the curve has non-finite values')
        for label, arr in (('curve_force_n', f), ('curve_command', c)):
            bad = np.flatnonzero(np.diff(arr) <= 0.0)
            if bad.size:
                i = int(bad[0])
                raise ValueError(
                    f'{name}: {label} is not strictly increasing (monotonic) at index {i + 1}: '
                    f'{arr[i]:g} then {arr[i + 1]:g}'
                )
        if c[0] < -1.0 or c[-1] > 1.0:
            raise ValueError(
                f'{name}: curve_command must lie in [-1, 1], got [{c[0]:g}, {c[-1]:g}]'
            )
        if not f[0] <= 0.0 <= f[-1]:
            raise ValueError(
                f'{name}: curve_force_n must contain 0 N, got [{f[0]:g}, {f[-1]:g}] N'
            )
        neutral = float(np.interp(0.0, f, c))
        if abs(neutral) > 1e-9:
            raise ValueError(
                f'{name}: the curve maps 0 N to {neutral:g}; it must map 0 N to the neutral '
                'command 0'
            )
        if not (math.isfinite(deadband_n) and 0.0 <= deadband_n < max(-f[0], f[-1])):
            raise ValueError(
                f"{name}: deadband_n must be >= 0 N and inside the table's range, got "
                f'{deadband_n!r}'
            )
        self.force_n = f
        self.command_table = c
        self.deadband_n = float(deadband_n)
        self.name = name

    @property
    def force_range(self) -> tuple[float, float]:
        return float(self.force_n[0]), float(self.force_n[-1])

    def command(self, force: float) -> tuple[float, bool]:
        """Return (normalized command, clamped) for a force along the thruster's direction, N."""
        force = float(force)
        if abs(force) <= self.deadband_n:
            return 0.0, False
        lo, hi = self.force_range
        clamped = force < lo or force > hi
        return float(np.interp(min(max(force, lo), hi), self.force_n, self.command_table)), clamped


@dataclass(frozen=True)
class ThrusterChannel:
    """
    Thruster i of Fig. 2 on the vehicle.

    Its output `channel` (0-based), `direction` +1 or -1 (-1 when the thruster's own positive
    thrust points against Fig. 2's arrow: reversed propeller or mounting) and its `curve` in
    the thruster's own direction.
    """

    channel: int
    direction: int
    curve: ThrustCurve


class ThrusterMap:
    """
    u of (3) (4 forces, N, Fig. 2) -> `channel_count` normalized commands; unused channels are 0.

    Thruster i drives channel c_i with command curve_i(direction_i * u_i).
    """

    def __init__(self, thrusters: Sequence[ThrusterChannel], channel_count: int) -> None:
        if (
            isinstance(channel_count, bool)
            or not isinstance(channel_count, (int, np.integer))
            or channel_count < 1
        ):
            raise ValueError(f'channel_count: expected an integer >= 1, got {channel_count!r}')
        if len(thrusters) != THRUSTER_COUNT:
            raise ValueError(f'expected {THRUSTER_COUNT} thrusters (Fig. 2), got {len(thrusters)}')
        seen: dict[int, int] = {}
        for i, t in enumerate(thrusters, 1):
            if (
                isinstance(t.channel, bool)
                or not isinstance(t.channel, (int, np.integer))
                or not 0 <= t.channel < channel_count
            ):
                raise ValueError(
                    f'thrusters.t{i}.channel: {t.channel!r} is out of range '
                    f'0..{channel_count - 1} '
                    f'(channel_count = {channel_count})'
                )
            if t.channel in seen:
                raise ValueError(
                    f'thrusters.t{i}.channel: channel {t.channel} is already used by thruster '
                    f't{seen[t.channel]} (duplicate channels)'
                )
            seen[t.channel] = i
            if t.direction not in (1, -1) or isinstance(t.direction, bool):
                raise ValueError(
                    f'thrusters.t{i}.direction: expected +1 or -1, got {t.direction!r}'
                )
        self.thrusters = tuple(thrusters)
        self.channel_count = int(channel_count)
        self.clamped_commands = 0
        self.clamped_per_thruster = [0] * THRUSTER_COUNT

    def neutral(self) -> np.ndarray:
        """All channels at the neutral command 0."""
        return np.zeros(self.channel_count)

    def map(  # noqa: A003 (a method: the builtin stays visible)
        self, forces: Sequence[float]
    ) -> tuple[np.ndarray, list[int]]:
        """(channel commands, thrusters 1..4 that were clamped); counts clamping."""
        out = self.neutral()
        clamped = []
        for i, (t, u) in enumerate(zip(self.thrusters, forces)):
            out[t.channel], hit = t.curve.command(t.direction * float(u))
            if hit:
                clamped.append(i + 1)
                self.clamped_per_thruster[i] += 1
        if clamped:
            self.clamped_commands += 1
        return out, clamped

    def uncovered(self, limits: ThrustLimits | float) -> list[int]:
        """
        Return thrusters 1..4 whose table cannot give their limits along Fig. 2's arrow.

        limits: the vehicle's per-thruster limits (ThrusterParameters.bounds: u_max_i along the
        arrow, -u_min_i against it) or a symmetric u_max. Such a thruster would clamp.
        """
        if not isinstance(limits, ThrustLimits):
            limits = ThrustLimits.symmetric(float(limits))
        out = []
        for i, t in enumerate(self.thrusters, 1):
            lo, hi = t.curve.force_range
            forward, reverse = (hi, -lo) if t.direction == 1 else (-lo, hi)
            if forward < limits.upper[i - 1] or reverse < -limits.lower[i - 1]:
                out.append(i)
        return out


def thruster_forces(data: Sequence[float]) -> np.ndarray | None:
    """Return the 4 forces of a /rov/thrusters/cmd message, or None if not 4 finite numbers."""
    try:
        values = np.array([float(v) for v in data])
    except (TypeError, ValueError):
        return None
    if values.shape != (THRUSTER_COUNT,) or not np.all(np.isfinite(values)):
        return None
    return values


class CommandWatchdog:
    """
    Watchdog on the thruster commands.

    Expired when no valid command was fed for more than `timeout_s` (or none ever was), on a
    monotonic clock the caller supplies.
    """

    def __init__(self, timeout_s: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f'command_timeout_s: expected a time > 0 s, got {timeout_s!r}')
        self.timeout_s = float(timeout_s)
        self.last_feed: float | None = None
        self.expirations = 0
        self._expired = True

    def feed(self, now: float) -> bool:
        """Record a valid command at `now`; True if this ends an expiry (commands returned)."""
        self.last_feed = float(now)
        was = self._expired
        self._expired = False
        return was

    def expired(self, now: float) -> bool:
        """Whether the timeout has passed at `now`; counts each transition to expired."""
        if self.last_feed is None:
            return True
        if not self._expired and now - self.last_feed > self.timeout_s:
            self._expired = True
            self.expirations += 1
        return self._expired
