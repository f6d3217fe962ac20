"""
A shorter AFD phase than the paper's (issue 27): when to stop the injection, when to start it.

The paper (5.1) injects u_aux (11) for a fixed Delta t = 10 s after a fixed settle. This module
holds the two rules of the `sequential` window and the `steady` settle (fdd.yaml `afd_timing`):

Sequential window. The injection is judged at check points T_k = skip_s + k / f (k = 1, 2, ...,
whole periods of f in the identification's DFT window [t0 + skip_s, t0 + T_k); skip_s of
afd_timing, shorter than the identification's) and at Delta t, the last (the paper's window).
At each the isolator evaluates (15) on the last window_s (or the injection so far, if shorter)
and the identification on the window so far; the phase stops at T_k when the two last check
points agree (`SequentialRule.accepts`):
  - fault: both identified the same thruster(s) and their health estimates differ by at most
    `agree_tol` (the estimate is the Goertzel least-squares value of identification.py, so the
    difference of two nested windows bounds how far the shorter one is from the longer);
  - disturbance: both decided 'disturbance', each with ||R r||_inf at most `quiet_ratio` c3 or
    (r over c3 but no actuator fault, isolation.py) a force response at f beyond W_hat at most
    `quiet_ratio` identification.min_response_n.
Otherwise the injection goes on to the next check point; at Delta t the paper's result stands.

Steady settle. The paper's settle_s lets the vehicle stop after the reference freezes. The
injection may start after `min_settle_s` once the vehicle has been steady for `steady_hold_s`:
planar speed at most `steady_speed_mps` and yaw rate at most `steady_yaw_rate`. The
identification models the thrust that brakes the vehicle (its regressor holds all of u), so it
does not need a stopped vehicle; (15) sees the braking only as a larger r, which the
identification's response then rejects (isolation.py).
"""

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

PAPER = 'paper'
SEQUENTIAL = 'sequential'
STEADY = 'steady'


def check_points(skip_s: float, frequency_hz: float, duration_s: float) -> tuple[float, ...]:
    """Return the check points T_k (s from t0) of the sequential window, Delta t the last."""
    if not (skip_s >= 0.0 and frequency_hz > 0.0 and duration_s > 0.0):
        raise ValueError(
            f'afd_timing: need skip_s >= 0, f > 0, Delta t > 0, got {skip_s}, {frequency_hz}, '
            f'{duration_s}'
        )
    period = 1.0 / frequency_hz
    points = []
    k = 1
    while skip_s + k * period < duration_s - 1e-9:
        points.append(skip_s + k * period)
        k += 1
    points.append(float(duration_s))
    return tuple(points)


@dataclass(frozen=True)
class SequentialRule:
    """When two successive check points agree (module docstring); numbers from fdd.yaml."""

    agree_tol: float
    quiet_ratio: float
    skip_s: float = 0.0

    def __post_init__(self) -> None:
        if not (self.agree_tol > 0.0 and 0.0 < self.quiet_ratio <= 1.0 and self.skip_s >= 0.0):
            raise ValueError(
                f'afd_timing: need agree_tol > 0, 0 < quiet_ratio <= 1 and skip_s >= 0, got '
                f'{self.agree_tol}, {self.quiet_ratio}, {self.skip_s}'
            )

    def accepts(
        self, before: 'Verdict | None', now: 'Verdict', c3: float, min_response_n: float
    ) -> bool:
        """Return True when the check points `before` and `now` agree well enough to stop."""
        if before is None or before.decision != now.decision:
            return False
        if now.decision == 'fault':
            return (
                before.thrusters == now.thrusters
                and len(now.thrusters) > 0
                and float(np.max(np.abs(now.w_hat - before.w_hat))) <= self.agree_tol
            )
        if now.decision == 'disturbance':
            return all(
                v.r_norm <= self.quiet_ratio * c3
                or v.response_n <= self.quiet_ratio * min_response_n
                for v in (before, now)
            )
        return False


@dataclass(frozen=True)
class Verdict:
    """
    What one check point found.

    Decision, identified thrusters, W_hat, ||R r||_inf and the identification's force response
    at f beyond W_hat (N; NaN when not identified).
    """

    decision: str | None
    thrusters: tuple[int, ...]
    w_hat: np.ndarray
    r_norm: float
    response_n: float = math.nan


@dataclass(frozen=True)
class SteadyRule:
    """The steadiness test of the steady settle (module docstring); numbers from fdd.yaml."""

    min_settle_s: float
    steady_hold_s: float
    steady_speed_mps: float
    steady_yaw_rate: float

    def __post_init__(self) -> None:
        values = (self.min_settle_s, self.steady_hold_s, self.steady_speed_mps,
                  self.steady_yaw_rate)
        if not all(math.isfinite(v) and v >= 0.0 for v in values):
            raise ValueError(f'afd_timing: steady settle values must be finite >= 0, got {values}')


class Steadiness:
    """Since when the vehicle has been steady by a `SteadyRule`; feed velocities in time order."""

    def __init__(self, rule: SteadyRule) -> None:
        self.rule = rule
        self.since: float | None = None

    def note(self, t: float, x2: Sequence[float] | np.ndarray) -> None:
        """One velocity sample (x_dot, y_dot m/s, psi_dot rad/s) stamped t (s)."""
        vx, vy, r = (float(v) for v in x2)
        steady = (
            math.isfinite(vx + vy + r)
            and math.hypot(vx, vy) <= self.rule.steady_speed_mps
            and abs(r) <= self.rule.steady_yaw_rate
        )
        if not steady:
            self.since = None
        elif self.since is None:
            self.since = float(t)

    def settled(self, t: float, held_s: float) -> bool:
        """Return True after min_settle_s of hold with the vehicle steady for steady_hold_s."""
        rule = self.rule
        return (
            held_s >= rule.min_settle_s - 1e-9
            and self.since is not None
            and t - self.since >= rule.steady_hold_s - 1e-9
        )
