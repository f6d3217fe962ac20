"""
Reference generator.

The counter-clockwise ellipse of Fig. 5 and the freeze/hold of Section 4 / Fig. 8.

A reference is sampled as `ReferenceSample(pos, vel, acc)` in x1 coordinates [x, y, psi] of (2):
the backstepping law needs x_d, x_d_dot and x_d_ddot.

The ellipse is p(theta) = c + (a cos theta, b sin theta), traversed counter-clockwise from
(c_x + a, c_y). The path parameter theta(t) starts at rest: its rate rises from 0 to 2 pi / T over
`ramp_s` seconds with the quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5 (s' = s'' = 0 at both
ends), so x_d_ddot is continuous and the tangent-heading rate is smooth. The tangent heading is the
direction of dp/dtheta, which exists even at rest; it is returned unwrapped (continuous).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any, Protocol, TYPE_CHECKING

import numpy as np
from rov_model.heading import wrap_angle


@dataclass(frozen=True)
class ReferenceSample:
    """x_d, x_d_dot, x_d_ddot in x1 = [x, y, psi] (m, rad; m/s, rad/s; m/s^2, rad/s^2)."""

    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray

    def __init__(self, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> None:
        # frozen per-step result: filling the instance dict at once is cheaper than the generated
        # __init__'s object.__setattr__ per field; same signature, instances stay frozen
        self.__dict__.update(pos=pos, vel=vel, acc=acc)


class Reference(Protocol):
    """Anything sampled in time: x_d(t) and its first two derivatives."""

    def sample(self, t: float) -> ReferenceSample: ...


def smoothstep(u: float) -> tuple[float, float, float, float]:
    """Quintic smoothstep: (int_0^u s, s(u), s'(u), s''(u)), clamped to u in [0, 1]."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if u >= 1.0:
        return 0.5 + (u - 1.0), 1.0, 0.0, 0.0
    u2 = u * u
    u3 = u2 * u
    integral = u3 * u * (2.5 - 3.0 * u + u2)
    s = u3 * (10.0 - 15.0 * u + 6.0 * u2)
    ds = 30.0 * u2 * (1.0 - u) * (1.0 - u)
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return integral, s, ds, dds


_ELLIPSE_KEYS = (
    'type',
    'center_x',
    'center_y',
    'semi_axis_x',
    'semi_axis_y',
    'period_s',
    'heading',
    'heading_rad',
    'ramp_s',
)


@dataclass(frozen=True)
class EllipseReference:
    """
    Counter-clockwise elliptic trajectory of Fig. 5 with a smooth start.

    heading 'tangent': psi_d = direction of the path velocity, unwrapped; 'fixed': psi_d =
    heading_rad.
    """

    center_x: float
    center_y: float
    semi_axis_x: float
    semi_axis_y: float
    period_s: float
    heading: str = 'tangent'
    heading_rad: float = 0.0
    ramp_s: float = 0.0

    if TYPE_CHECKING:  # set in __post_init__, not fields
        _rate: float = field(init=False)
        _rate_ramp: float = field(init=False)
        _aa: float = field(init=False)
        _bb: float = field(init=False)
        _ab: float = field(init=False)
        _a_minus_b: float = field(init=False)
        _k_ddpsi: float = field(init=False)
        _tangent: bool = field(init=False)

    def __post_init__(self) -> None:
        for name in (
            'center_x',
            'center_y',
            'semi_axis_x',
            'semi_axis_y',
            'period_s',
            'heading_rad',
            'ramp_s',
        ):
            value = getattr(self, name)
            if (
                not isinstance(value, (int, float))
                or isinstance(value, bool)
                or not math.isfinite(value)
            ):
                raise ValueError(f'reference.{name} must be a finite number, got {value!r}')
        for name in ('semi_axis_x', 'semi_axis_y', 'period_s'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'reference.{name} must be > 0, got {getattr(self, name)}')
        if self.ramp_s < 0.0:
            raise ValueError(f'reference.ramp_s must be >= 0 s, got {self.ramp_s}')
        if self.heading not in ('tangent', 'fixed'):
            raise ValueError(
                f"reference.heading must be 'tangent' or 'fixed', got {self.heading!r}"
            )
        # products of the parameters used every sample, each formed as `sample_components` groups
        # it
        a, b = self.semi_axis_x, self.semi_axis_y
        rate = 2.0 * math.pi / self.period_s
        for name, value in (
            ('_rate', rate),
            ('_rate_ramp', rate * self.ramp_s),
            ('_aa', a * a),
            ('_bb', b * b),
            ('_ab', a * b),
            ('_a_minus_b', a - b),
            ('_k_ddpsi', -2.0 * a * b * (a * a - b * b)),
            ('_tangent', self.heading == 'tangent'),
        ):
            object.__setattr__(self, name, value)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> 'EllipseReference':
        """Build from a `reference` block (controller.yaml section or a scenario's `reference`)."""
        if not isinstance(d, dict):
            raise ValueError(f'reference must be a mapping, got {type(d).__name__}')
        unknown = sorted(k for k in d if k not in _ELLIPSE_KEYS)
        if unknown:
            raise ValueError(
                f'reference: unknown keys {unknown}; expected some of {list(_ELLIPSE_KEYS)}'
            )
        if d.get('type') != 'ellipse':
            raise ValueError(f"reference.type must be 'ellipse', got {d.get('type')!r}")
        required = ('center_x', 'center_y', 'semi_axis_x', 'semi_axis_y', 'period_s')
        missing = [k for k in required if k not in d]
        if missing:
            raise ValueError(f'reference: missing keys {missing}')
        kwargs: dict[str, Any] = {k: d[k] for k in required}
        for key in ('heading', 'heading_rad', 'ramp_s'):
            if key in d:
                kwargs[key] = d[key]
        for key, value in kwargs.items():
            if key != 'heading' and isinstance(value, int) and not isinstance(value, bool):
                kwargs[key] = float(value)
        return cls(**kwargs)

    @property
    def rate(self) -> float:
        """Nominal path-parameter rate 2 pi / T, rad/s."""
        return 2.0 * math.pi / self.period_s

    def path_parameter(self, t: float) -> tuple[float, float, float]:
        """theta(t), theta_dot, theta_ddot: at rest for t <= 0, ramp to 2 pi / T over ramp_s."""
        w = self._rate
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        r = self.ramp_s
        if r == 0.0:
            return w * t, w, 0.0
        integral, s, ds, _ = smoothstep(t / r)
        return self._rate_ramp * integral, w * s, w * ds / r

    def sample(self, t: float) -> ReferenceSample:
        """x_d(t), x_d_dot(t), x_d_ddot(t) (chain rule through theta(t))."""
        pos, vel, acc = self.sample_components(t)
        return ReferenceSample(np.array(pos), np.array(vel), np.array(acc))

    def sample_components(
        self, t: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]:
        """`sample` as three tuples of floats (pos, vel, acc): the controller's per-step path."""
        a, b = self.semi_axis_x, self.semi_axis_y
        th, thd, thdd = self.path_parameter(t)
        c, s = math.cos(th), math.sin(th)
        # p'(theta) = (-a s, b c), p''(theta) = (-a c, -b s)
        dx, dy = -a * s, b * c
        ddx, ddy = -a * c, -b * s
        px, py = self.center_x + a * c, self.center_y + b * s
        vx, vy = dx * thd, dy * thd
        ax, ay = ddx * thd * thd + dx * thdd, ddy * thd * thd + dy * thdd
        if self._tangent:
            # psi = pi/2 + theta + atan2((a - b) s c, b c^2 + a s^2): the angle of (-a s, b c),
            # continuous in theta because b c^2 + a s^2 > 0. dpsi/dtheta = ab / D, D = a^2 s^2 +
            # b^2 c^2; d2psi/dtheta2 = -2ab (a^2 - b^2) s c / D^2.
            den = self._aa * s * s + self._bb * c * c
            psi = 0.5 * math.pi + th + math.atan2(self._a_minus_b * s * c, b * c * c + a * s * s)
            dpsi = self._ab / den
            ddpsi = self._k_ddpsi * s * c / (den * den)
            return (px, py, psi), (vx, vy, dpsi * thd), (ax, ay, ddpsi * thd * thd + dpsi * thdd)
        return (px, py, self.heading_rad), (vx, vy, 0.0), (ax, ay, 0.0)


class HoldableReference:
    """
    Freeze/hold of Section 4 and resume as in Fig. 8.

    Freeze/hold of Section 4 ("the reference is frozen and the ROV is stabilized in the current
    position") and resume as in Fig. 8.

    Internally the base reference is evaluated at a re-timed clock tau(t). hold(t, x1) freezes the
    output at the vehicle's pose x1 (heading taken as the equivalent of x1[2] nearest the reference
    heading, so psi_d stays continuous) with zero velocity and acceleration. release(t) resumes the
    base reference from tau_hold: tau advances at rate sigma(t) rising 0 -> 1 with the quintic
    smoothstep over `resume_ramp_s`, and the offset delta = x1_hold - x_base(tau_hold) fades out
    with 1 - s(u). At release: x_d = x1_hold and x_d_dot = 0 (no jump), x_d_ddot finite.
    """

    def __init__(self, reference: Reference, resume_ramp_s: float | None = None) -> None:
        if resume_ramp_s is None:
            resume_ramp_s = getattr(reference, 'ramp_s', 0.0)
        if not (
            isinstance(resume_ramp_s, (int, float))
            and math.isfinite(resume_ramp_s)
            and resume_ramp_s > 0.0
        ):
            raise ValueError(f'resume_ramp_s must be a finite number > 0 s, got {resume_ramp_s!r}')
        self.base = reference
        self.resume_ramp_s = float(resume_ramp_s)
        components = getattr(reference, 'sample_components', None)
        self._base_components = components if components is not None else self._sampled_components
        # Segment since the last release: tau = tau0 + (t - t_release) after the ramp.
        self._t_release = -math.inf
        self._tau0 = 0.0
        self._delta = np.zeros(3)
        self._delta_values: tuple[float, ...] = (0.0, 0.0, 0.0)
        self._held: np.ndarray | None = None
        self._held_pos = (0.0, 0.0, 0.0)
        self._tau_hold = 0.0

    def _sampled_components(
        self, t: float
    ) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """`sample_components` of a base reference that only has `sample`."""
        base = self.base.sample(t)
        return (
            tuple(np.asarray(base.pos, dtype=float).tolist()),
            tuple(np.asarray(base.vel, dtype=float).tolist()),
            tuple(np.asarray(base.acc, dtype=float).tolist()),
        )

    @property
    def held(self) -> bool:
        return self._held is not None

    def clock(self, t: float) -> float:
        """Return the base reference's time tau(t) (t itself until the first release)."""
        return self._clock(t)[0]

    def _clock(self, t: float) -> tuple[float, float, float]:
        """Re-timed clock tau(t), sigma = dtau/dt and dsigma/dt."""
        if self._t_release == -math.inf:
            return t, 1.0, 0.0
        r = self.resume_ramp_s
        integral, s, ds, _ = smoothstep((t - self._t_release) / r)
        return self._tau0 + r * integral, s, ds / r

    def sample(self, t: float) -> ReferenceSample:
        pos, vel, acc = self.sample_components(t)
        return ReferenceSample(np.array(pos), np.array(vel), np.array(acc))

    def sample_components(
        self, t: float
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]:
        """`sample` as three tuples of floats (pos, vel, acc): the controller's per-step path."""
        if self._held is not None:
            return self._held_pos, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        if self._t_release == -math.inf:
            tau, sigma, dsigma = t, 1.0, 0.0
        else:
            r = self.resume_ramp_s
            integral, s, ds, dds = smoothstep((t - self._t_release) / r)
            tau, sigma, dsigma = self._tau0 + r * integral, s, ds / r
        (p0, p1, p2), (v0, v1, v2), (a0, a1, a2) = self._base_components(tau)
        ss = sigma * sigma
        pos = (p0, p1, p2)
        vel = (v0 * sigma, v1 * sigma, v2 * sigma)
        acc = (a0 * ss + v0 * dsigma, a1 * ss + v1 * dsigma, a2 * ss + v2 * dsigma)
        if self._t_release != -math.inf:
            d0, d1, d2 = self._delta_values
            fade, dfade, ddfade = 1.0 - s, ds / r, dds / (r * r)
            pos = (p0 + d0 * fade, p1 + d1 * fade, p2 + d2 * fade)
            vel = (vel[0] - d0 * dfade, vel[1] - d1 * dfade, vel[2] - d2 * dfade)
            acc = (acc[0] - d0 * ddfade, acc[1] - d1 * ddfade, acc[2] - d2 * ddfade)
        return pos, vel, acc

    def hold(self, t: float, x1: np.ndarray) -> None:
        """Freeze at the vehicle's pose x1 = [x, y, psi] (station keeping); no-op when held."""
        if self._held is not None:
            return
        x1 = np.asarray(x1, dtype=float)
        if x1.shape != (3,) or not np.all(np.isfinite(x1)):
            raise ValueError(f'hold needs a finite pose [x, y, psi], got {x1}')
        current = self.sample(t)
        held = x1.copy()
        held[2] = current.pos[2] + wrap_angle(x1[2] - current.pos[2])
        self._tau_hold = self._clock(t)[0]
        self._held = held
        self._held_pos = tuple(held.tolist())

    def release(self, t: float) -> None:
        """Resume from where the reference stopped, re-timed, with no jump in x_d or x_d_dot."""
        if self._held is None:
            return
        base = self.base.sample(self._tau_hold)
        self._delta = self._held - base.pos
        self._delta_values = tuple(self._delta.tolist())
        self._tau0 = self._tau_hold
        self._t_release = float(t)
        self._held = None


Pose = tuple[float, float, float]
"""A planar pose (x, y, psi) in x1 coordinates of (2): m, m, rad."""
Components = tuple[Pose, Pose, Pose]

_REST: Pose = (0.0, 0.0, 0.0)
QUINTIC_PEAK_RATE = 1.875
"""max s'(u) of the quintic smoothstep (at u = 1/2): length L over T peaks at 1.875 L / T."""


def _finite(name: str, value: Any) -> float:
    """Return value as a float, or raise ValueError naming reference.<name>."""
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ValueError(f'reference.{name} must be a finite number, got {value!r}')
    return float(value)


def _pose(name: str, x1: Any) -> Pose:
    """Return x1 = [x, y, psi] as a finite Pose, or raise ValueError."""
    values = np.asarray(x1, dtype=float).reshape(-1)
    if values.shape != (3,) or not np.all(np.isfinite(values)):
        raise ValueError(f'{name} needs a finite pose [x, y, psi], got {x1!r}')
    return (float(values[0]), float(values[1]), float(values[2]))


@dataclass(frozen=True)
class QuinticSegment:
    """
    Rest-to-rest motion from `start` to `end` over [t0, t0 + duration].

    x_d = a + (b - a) s(u), u = (t - t0) / T, with the quintic smoothstep s: x_d_dot and
    x_d_ddot are zero at both ends, so consecutive segments join with continuous pos/vel/acc.
    """

    start: Pose
    end: Pose
    t0: float
    duration: float

    def sample_components(self, t: float) -> Components:
        """x_d, x_d_dot, x_d_ddot at t (the end pose at rest after the segment)."""
        a, b, d = self.start, self.end, self.duration
        _, s, ds, dds = smoothstep((t - self.t0) / d)
        delta = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
        rate, curvature = ds / d, dds / (d * d)
        return (
            (a[0] + delta[0] * s, a[1] + delta[1] * s, a[2] + delta[2] * s),
            (delta[0] * rate, delta[1] * rate, delta[2] * rate),
            (delta[0] * curvature, delta[1] * curvature, delta[2] * curvature),
        )


def rest_to_rest(
    start: Pose, end: Pose, t0: float, speed: float, turn_rate: float
) -> QuinticSegment:
    """
    Segment start -> end whose peak speed is `speed` (m/s) and peak yaw rate `turn_rate` (rad/s).

    T = 1.875 max(L / speed, |dpsi| / turn_rate) (QUINTIC_PEAK_RATE); end's heading is taken as
    the equivalent nearest start's, so a turn never exceeds half a revolution.
    """
    psi = start[2] + wrap_angle(end[2] - start[2])
    length = math.hypot(end[0] - start[0], end[1] - start[1])
    duration = QUINTIC_PEAK_RATE * max(length / speed, abs(psi - start[2]) / turn_rate)
    return QuinticSegment(start, (end[0], end[1], psi), t0, max(duration, 1e-9))


class _StartPoseReference:
    """A reference that starts from the vehicle's pose: `anchor(x1)` once, at the 1st odometry."""

    def __init__(self) -> None:
        self._start: Pose = _REST
        self._t_start = 0.0
        self._anchored = False

    @property
    def anchored(self) -> bool:
        return self._anchored

    @property
    def start_pose(self) -> Pose:
        """The pose anchored at the first odometry ((0, 0, 0) before it)."""
        return self._start

    @property
    def start_time(self) -> float:
        """The reference time at which it was anchored (0 before), s."""
        return self._t_start

    def anchor(self, x1: Any, t: float = 0.0) -> None:
        """
        Start from the vehicle's pose x1 = [x, y, psi] at reference time t; once only.

        t is the first odometry's time on the reference's clock: 0 on a fresh start, later for
        a controller restarted with the mission's time origin (the mission then starts anew).
        """
        if self._anchored:
            return
        self._start = _pose('anchor', x1)
        self._t_start = _finite('anchor time', t)
        self._anchored = True
        self._on_anchor()

    def _on_anchor(self) -> None:
        """Build what depends on the start pose (nothing by default)."""

    def sample_components(self, t: float) -> Components:
        raise NotImplementedError

    def sample(self, t: float) -> ReferenceSample:
        pos, vel, acc = self.sample_components(t)
        return ReferenceSample(np.array(pos), np.array(vel), np.array(acc))


class StationKeepingReference(_StartPoseReference):
    """Hold the pose of the first odometry: x_d = x1(0), x_d_dot = x_d_ddot = 0 (no start step)."""

    def sample_components(self, t: float) -> Components:
        return self._start, _REST, _REST


class SegmentedReference(_StartPoseReference):
    """A chain of rest-to-rest `QuinticSegment`s; the last end pose is held after the chain."""

    def __init__(self) -> None:
        super().__init__()
        self._segments: list[QuinticSegment] = []
        self._starts: list[float] = []

    @property
    def segments(self) -> tuple[QuinticSegment, ...]:
        return tuple(self._segments)

    @property
    def duration_s(self) -> float:
        """Time at which the last segment ends (0 without segments), s."""
        return self._segments[-1].t0 + self._segments[-1].duration if self._segments else 0.0

    def _set_segments(self, segments: list[QuinticSegment]) -> None:
        self._segments = segments
        self._starts = [s.t0 for s in segments]

    def sample_components(self, t: float) -> Components:
        if not self._segments or t <= self._starts[0]:
            first = self._segments[0].start if self._segments else self._start
            return first, _REST, _REST
        k = bisect.bisect_right(self._starts, t) - 1
        return self._segments[k].sample_components(t)


@dataclass(frozen=True)
class Waypoint:
    """Goal (x, y) m, heading psi rad (NaN: along the leg), peak speed along the leg m/s."""

    x: float
    y: float
    psi: float
    speed: float


class WaypointReference(SegmentedReference):
    """
    Straight legs from the first odometry's pose through the waypoints, at rest at each one.

    A leg is one `rest_to_rest` segment (heading turned to the waypoint's psi while moving); with
    psi NaN the vehicle first turns on the spot to the leg's direction and then moves along it.
    The last waypoint is held.
    """

    def __init__(self, waypoints: tuple[Waypoint, ...], turn_rate: float) -> None:
        super().__init__()
        if not waypoints:
            raise ValueError('reference.waypoints: at least one waypoint (x, y, psi, speed)')
        for k, w in enumerate(waypoints):
            for name in ('x', 'y', 'speed'):
                _finite(f'waypoints[{k}].{name}', getattr(w, name))
            if not w.speed > 0.0:
                raise ValueError(f'reference.waypoints[{k}].speed must be > 0 m/s, got {w.speed}')
            if math.isinf(w.psi):
                raise ValueError(
                    f'reference.waypoints[{k}].psi must be finite or NaN, got {w.psi}'
                )
        if not _finite('turn_rate', turn_rate) > 0.0:
            raise ValueError(f'reference.turn_rate must be > 0 rad/s, got {turn_rate}')
        self.waypoints = tuple(waypoints)
        self.turn_rate = float(turn_rate)

    def _on_anchor(self) -> None:
        pose, t, segments = self._start, self._t_start, []
        for w in self.waypoints:
            if math.isnan(w.psi):
                if math.hypot(w.x - pose[0], w.y - pose[1]) > 0.0:
                    along = math.atan2(w.y - pose[1], w.x - pose[0])
                    heading = (pose[0], pose[1], along)
                    turn = rest_to_rest(pose, heading, t, w.speed, self.turn_rate)
                    segments.append(turn)
                    pose, t = turn.end, t + turn.duration
                goal = (w.x, w.y, pose[2])
            else:
                goal = (w.x, w.y, w.psi)
            leg = rest_to_rest(pose, goal, t, w.speed, self.turn_rate)
            segments.append(leg)
            pose, t = leg.end, t + leg.duration
        self._set_segments(segments)


class SetpointReference(SegmentedReference):
    """
    Setpoints from a mission layer: hold the first odometry's pose, then go to the latest one.

    `set_target(t, pose)` starts a `rest_to_rest` segment at t from the reference's pose at t to
    the setpoint (peak `speed`, `turn_rate`), so a setpoint given while the reference is at rest
    moves it with continuous x_d, x_d_dot and x_d_ddot; one given during a motion restarts from
    the pose reached (x_d continuous, x_d_dot drops to 0: a mission layer sends the next setpoint
    once the last is reached, or accepts that). The setpoint is held once reached.
    """

    def __init__(self, speed: float, turn_rate: float) -> None:
        super().__init__()
        for name, value in (('speed', speed), ('turn_rate', turn_rate)):
            if not _finite(name, value) > 0.0:
                raise ValueError(f'reference.{name} must be > 0, got {value}')
        self.speed = float(speed)
        self.turn_rate = float(turn_rate)
        self._target: Pose | None = None

    @property
    def target(self) -> Pose | None:
        """The latest setpoint (None before the first)."""
        return self._target

    def set_target(self, t: float, pose: Any) -> None:
        """Go from the reference's pose at t to the setpoint pose = [x, y, psi]."""
        self.set_path(t, [pose])

    def set_path(self, t: float, poses: Any) -> None:
        """
        Go from the reference's pose at t through poses [[x, y, psi], ...], at rest at each.

        One rest-to-rest leg per pose (a nav_msgs/Path followed as waypoints); the last is held.
        """
        goals = [_pose(f'path[{k}]', p) for k, p in enumerate(poses)]
        if not goals:
            raise ValueError('a path needs at least one pose')
        here = self.sample_components(_finite('setpoint time', t))[0]
        segments = []
        for goal in goals:
            segments.append(rest_to_rest(here, goal, t, self.speed, self.turn_rate))
            here, t = segments[-1].end, t + segments[-1].duration
        self._target = goals[-1]
        self._set_segments(segments)


class PoseAnchoredReference(_StartPoseReference):
    """
    A base reference moved rigidly (SE(2)) so that it starts at the first odometry's pose.

    With p0 = base x_d(0) and q0 the vehicle's pose at time t0, R = R(q0_psi - p0_psi): x_d(t) =
    q0_xy + R (p_xy - p0_xy), psi_d = psi + q0_psi - p0_psi, with p = base x_d(t - t0); velocity
    and acceleration rotate with R (the base must start at rest, as the ellipse's ramp does).
    """

    def __init__(self, base: 'EllipseReference') -> None:
        super().__init__()
        self.base = base
        self.ramp_s = base.ramp_s
        self.period_s = base.period_s
        self._origin: Pose = base.sample_components(0.0)[0]
        self._transform = (0.0, 0.0, 0.0, 1.0, 0.0)

    def _on_anchor(self) -> None:
        q, p = self._start, self._origin
        dpsi = q[2] - p[2]
        self._transform = (q[0], q[1], dpsi, math.cos(dpsi), math.sin(dpsi))

    def sample_components(self, t: float) -> Components:
        tau = t - self._t_start
        (px, py, ppsi), (vx, vy, vpsi), (ax, ay, apsi) = self.base.sample_components(tau)
        qx, qy, dpsi, c, s = self._transform
        ex, ey = px - self._origin[0], py - self._origin[1]
        if not self._anchored:
            return (px, py, ppsi), (vx, vy, vpsi), (ax, ay, apsi)
        return (
            (qx + c * ex - s * ey, qy + s * ex + c * ey, ppsi + dpsi),
            (c * vx - s * vy, s * vx + c * vy, vpsi),
            (c * ax - s * ay, s * ax + c * ay, apsi),
        )


REFERENCE_TYPES = ('ellipse', 'station_keeping', 'waypoints', 'topic')
"""The values of `reference.type`."""
_TYPE_KEYS = {
    'ellipse': (*_ELLIPSE_KEYS[1:], 'scale', 'from_current_pose'),
    'station_keeping': (),
    'waypoints': ('waypoints', 'waypoints_file', 'turn_rate'),
    'topic': ('topic', 'path_topic', 'speed', 'turn_rate'),
}
"""The keys each reference type reads besides `type`."""


def reference_keys(kind: str) -> tuple[str, ...]:
    """Return the keys of a `reference` block of type `kind` (besides `type`)."""
    return _TYPE_KEYS[kind]


def parse_waypoints(value: Any) -> tuple[Waypoint, ...]:
    """
    Waypoints from a flat list [x, y, psi, speed, ...] (the ROS parameter) or rows of four.

    A row is a sequence (x, y, psi, speed) or a mapping with keys x, y, psi, speed; psi None or
    NaN (or left out of a mapping) means along the leg. Raises ValueError naming the row.
    """
    if not isinstance(value, (list, tuple)) or not value:
        raise ValueError(f'reference.waypoints must be a non-empty list, got {value!r}')
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        if len(value) % 4:
            raise ValueError(
                f'reference.waypoints: a flat list needs 4 numbers per waypoint (x, y, psi, '
                f'speed), got {len(value)}'
            )
        value = [value[k:k + 4] for k in range(0, len(value), 4)]
    out = []
    for k, row in enumerate(value):
        if isinstance(row, dict):
            unknown = sorted(set(row) - {'x', 'y', 'psi', 'speed'})
            if unknown or not {'x', 'y', 'speed'} <= set(row):
                raise ValueError(
                    f'reference.waypoints[{k}] needs x, y, speed and optionally psi, got {row!r}'
                )
            row = [row['x'], row['y'], row.get('psi'), row['speed']]
        if not isinstance(row, (list, tuple)) or len(row) != 4:
            raise ValueError(f'reference.waypoints[{k}] must be (x, y, psi, speed), got {row!r}')
        psi = math.nan if row[2] is None else row[2]
        numbers = [_finite(f'waypoints[{k}]', v) if i != 2 else v for i, v in enumerate(row)]
        if not isinstance(psi, (int, float)) or isinstance(psi, bool) or math.isinf(psi):
            raise ValueError(f'reference.waypoints[{k}].psi must be a number or null, got {psi!r}')
        out.append(Waypoint(numbers[0], numbers[1], float(psi), numbers[3]))
    return tuple(out)


def load_waypoints(path: str | Path) -> tuple[Waypoint, ...]:
    """
    Waypoints from a text file: one `x, y, psi, speed` (m, m, rad, m/s) per line.

    `#` starts a comment; psi `nan` or empty means along the leg.
    """
    rows: list[list[float]] = []
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ValueError(f'reference.waypoints_file {str(path)!r}: {exc.strerror}') from None
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        fields = [f.strip() for f in line.split(',')]
        try:
            if len(fields) != 4:
                raise ValueError
            rows.append([float(f) if f else math.nan for f in fields])
        except ValueError:
            raise ValueError(
                f'reference.waypoints_file {str(path)!r} line {number}: expected x, y, psi, '
                f'speed, got {line!r}'
            ) from None
    return parse_waypoints(rows)


def make_reference(block: dict[str, Any]) -> Reference:
    """
    Build the reference a `reference` block names by its `type` (REFERENCE_TYPES).

    Keys of the other types are ignored (the controller declares them all as parameters); a key
    of no type is an error. ellipse: EllipseReference with its semi-axes times `scale`, moved
    to the first odometry's pose when `from_current_pose` (PoseAnchoredReference);
    station_keeping: StationKeepingReference; waypoints: WaypointReference from `waypoints_file`
    when not empty, else `waypoints`; topic: SetpointReference (the controller node feeds it the
    PoseStamped setpoints on `topic`).
    """
    if not isinstance(block, dict):
        raise ValueError(f'reference must be a mapping, got {type(block).__name__}')
    known = {'type'}.union(*_TYPE_KEYS.values())
    unknown = sorted(k for k in block if k not in known)
    if unknown:
        raise ValueError(f'reference: unknown keys {unknown}; expected some of {sorted(known)}')
    kind = block.get('type')
    if kind not in REFERENCE_TYPES:
        raise ValueError(f'reference.type must be one of {list(REFERENCE_TYPES)}, got {kind!r}')
    if kind == 'station_keeping':
        return StationKeepingReference()
    if kind == 'topic':
        missing = [k for k in ('topic', 'speed', 'turn_rate') if k not in block]
        if missing:
            raise ValueError(f'reference type topic needs {missing}')
        for key in ('topic', 'path_topic'):
            if not isinstance(block.get(key, '/'), str) or not block.get(key, '/'):
                raise ValueError(f'reference.{key} must be a topic name, got {block[key]!r}')
        return SetpointReference(block['speed'], block['turn_rate'])
    if kind == 'waypoints':
        path = block.get('waypoints_file', '')
        if path:
            waypoints = load_waypoints(path)
        elif 'waypoints' in block:
            waypoints = parse_waypoints(block['waypoints'])
        else:
            raise ValueError('reference type waypoints needs waypoints or waypoints_file')
        if 'turn_rate' not in block:
            raise ValueError('reference type waypoints needs turn_rate (rad/s)')
        return WaypointReference(waypoints, block['turn_rate'])
    ellipse = {k: v for k, v in block.items() if k in _ELLIPSE_KEYS}
    scale = _finite('scale', block.get('scale', 1.0))
    if not scale > 0.0:
        raise ValueError(f'reference.scale must be > 0, got {scale}')
    for key in ('semi_axis_x', 'semi_axis_y'):
        if key in ellipse:
            ellipse[key] = _finite(key, ellipse[key]) * scale
    base = EllipseReference.from_dict(ellipse)
    anchored = block.get('from_current_pose', False)
    if not isinstance(anchored, bool):
        raise ValueError(f'reference.from_current_pose must be true or false, got {anchored!r}')
    return PoseAnchoredReference(base) if anchored else base
