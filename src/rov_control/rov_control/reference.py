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

from dataclasses import dataclass, field
import math
from typing import Any, Protocol, TYPE_CHECKING

import numpy as np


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


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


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
