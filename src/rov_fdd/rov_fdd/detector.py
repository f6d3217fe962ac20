"""
Fault detection (8)-(10): SMO, equivalent injection through the LPF, adaptive threshold.

    xi_eq ~ LPF(Gamma s/||s||)                     (9)
    ||Xi xi_eq||_2 > c1 + c2 ||tau_c||_2          (10)

with Xi = M, so Xi xi_eq ~ tau - tau_c in N.

The heading is made continuous (rov_model.model.ContinuousHeading, from the first sample) before
the observer: odometry carries psi in (-pi, pi], while the yaw term p8 |V_c|^2 sin((psi - psi_c)/2)
of (1) is not 2 pi-periodic and the simulator integrates a continuous psi.

Real timing. The SMO (6)-(7) is discretized at the sample time h = 1 / rate_hz and the LPF (9) is
a discrete filter designed at that rate (paper 5.1), so both run on the nominal grid: fdd.rate_hz
is the FDD's processing rate, not the odometry's. Samples arrive at whatever rate the source has
(200 Hz from the simulator by default, 10-50 Hz from a navigation source): an interval of
m > 1 grid periods (rounded; a slower source, lost or late samples) up to the gap limit
max(`max_gap_s`, `max_gap_periods` T), T the source's period (sampling.SourcePeriod; within
sampling.GRID_TOLERANCE_S) is bridged: the m - 1
missing grid samples are taken on the straight line between the previous sample and this one
(x1 with the continuous heading, x2), with the previous tau_c (the controller had not answered
them, so the thrusters held it), and stepped through the observer and the filter before this
sample. Jittered stamps (a step within half a period of h) are taken as one step.

Thruster lag. The thrusters deliver the commanded force through a first-order lag of time
constant T (vehicle.yaml thrusters.time_constant: f' = (u - f) / T), so the wrench acting on the
vehicle is the lagged tau_c, not tau_c itself. Fed with tau_c, the observer sees M^-1 (lag(tau_c) -
tau_c) as a fault-like mismatch (8) whenever tau_c moves fast (a saturated allocation switching
between vertices of its bounds, the hold and resume of an AFD phase). With T > 0 the observer's
input is the wrench the thrusters deliver on average over the step, from the exact solution of the
lag with tau_c held over [t_k, t_k+1):

    F_k+1 = tau_c_k + (F_k - tau_c_k) e^(-h/T)
    input_k = tau_c_k + (F_k - tau_c_k) (T/h) (1 - e^(-h/T))

in the world frame (B(psi) turns by psi' T ~ 0.02 rad over one time constant: neglected). F starts
at the first tau_c (thrusters settled) and after every restart. T = 0 is the plain tau_c of (7).

Bad input (a non-finite value, time not advancing, or a gap over the gap limit) never
produces a detection: the sample is reported invalid, the observer and the filter are reset,
and detection stays off for `warmup_s` after the next valid sample while the filter settles. A
restart after a long gap starts the observer at this sample, which is reported invalid (reason
"restarted ..."): the residual carries no flag of its own, and the supervisor restarts its own
warm-up on an invalid sample. The warm-up counts from the stamp of the (re)starting sample,
whatever the clock's origin (0 in simulation, ~1.7e9 s on a vehicle's wall clock).
"""

from dataclasses import dataclass, field
import math
from typing import Any, Sequence

import numpy as np
from rov_fdd.lowpass import SosFilter
from rov_fdd.observer import SlidingModeObserver
from rov_fdd.sampling import SourcePeriod
from rov_fdd.thruster_lag import ThrusterLag
from rov_model.model import ContinuousHeading
from rov_msgs_py.codecs import Residual

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


@dataclass
class DetectorOutput:
    """One residual sample: RESIDUAL_LAYOUT plus validity and the raw injection v of (7)."""

    t: float
    xi_eq: np.ndarray
    norm: float
    threshold: float
    detected: bool
    valid: bool
    reason: str = ''
    injection: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def message(self) -> Residual:
        """Return the /rov/fdd/residual sample (rov_msgs_py.codecs.Residual)."""
        x, y, psi = map(float, self.xi_eq)
        return Residual((x, y, psi), self.norm, self.threshold, self.t)

    def as_list(self) -> list[float]:
        """Values in RESIDUAL_LAYOUT order: xi_eq (3), ||Xi xi_eq||, threshold, NaN..., stamp."""
        return self.message().to_values()


def _floats3(values: Any) -> tuple[float, float, float] | None:
    """Three finite floats, or None (wrong length, not numbers, NaN or inf)."""
    try:
        if type(values) is np.ndarray and values.ndim == 1:
            a, b, c = values.tolist()
        elif len(values) != 3:
            return None
        else:
            a, b, c = values[0], values[1], values[2]
        a, b, c = float(a), float(b), float(c)
    except (TypeError, ValueError):
        return None
    # the sum is finite only if every term is (inf - inf is NaN)
    return (a, b, c) if math.isfinite(a + b + c) else None


def _no_residual(t: float, reason: str, injection: np.ndarray) -> DetectorOutput:
    """Return the invalid sample at t (NaN residual) with its reason and the injection v."""
    return DetectorOutput(
        t=t,
        xi_eq=np.full(3, math.nan),
        norm=math.nan,
        threshold=math.nan,
        detected=False,
        valid=False,
        reason=reason,
        injection=injection,
    )


class FaultDetector:
    """SMO + LPF + threshold (10). `step(t, x1, x2, tau_c)` once per sample, in time order."""

    def __init__(
        self,
        observer: SlidingModeObserver,
        lowpass: SosFilter,
        xi_scale: Vector,
        c1: float,
        c2: float,
        warmup_s: float,
        max_gap_s: float,
        thruster_time_constant_s: float = 0.0,
        max_gap_periods: float = 0.0,
    ) -> None:
        """
        thruster_time_constant_s: T of the module docstring's thruster lag, s (0: none).

        max_gap_periods: the gap limit in periods of the source (0: max_gap_s alone).
        """
        xi_scale = np.asarray(xi_scale, dtype=float)
        if xi_scale.shape != (3,) or not np.all(xi_scale > 0.0):
            raise ValueError(
                f'detector: Xi must be diagonal positive definite (3 values > 0), got {xi_scale}'
            )
        if not (c1 > 0.0 and c2 > 0.0):
            raise ValueError(f'detector: c1, c2 of (10) must be > 0, got {c1}, {c2}')
        if lowpass.channels != 3:
            raise ValueError('detector: the LPF must have 3 channels')
        if not (warmup_s >= 0.0 and max_gap_s > 0.0):
            raise ValueError('detector: need warmup_s >= 0 and max_gap_s > 0')
        if not (math.isfinite(thruster_time_constant_s) and thruster_time_constant_s >= 0.0):
            raise ValueError(
                f'detector: thruster_time_constant_s must be >= 0, got {thruster_time_constant_s}'
            )
        self.observer = observer
        self.lowpass = lowpass
        self.thruster_time_constant_s = float(thruster_time_constant_s)
        self._lag = ThrusterLag(observer.dt, self.thruster_time_constant_s)
        self.xi_scale = tuple(float(v) for v in xi_scale)
        self.c1 = float(c1)
        self.c2 = float(c2)
        self.warmup_s = float(warmup_s)
        self.max_gap_s = float(max_gap_s)
        self.gaps = SourcePeriod(max_gap_s, max_gap_periods)
        self.reset()

    def set_threshold(self, c1: float, c2: float) -> None:
        """c1 (N) and c2 of (10) from the next sample on (run-time tuning); both finite and > 0."""
        if not (math.isfinite(c1) and math.isfinite(c2) and c1 > 0.0 and c2 > 0.0):
            raise ValueError(f'detector: c1, c2 of (10) must be finite and > 0, got {c1}, {c2}')
        self.c1, self.c2 = float(c1), float(c2)

    def reset(self) -> None:
        self.observer.reset()
        self.lowpass.reset()
        self._t_last: float | None = None
        self._armed_at: float | None = None
        self._last: tuple | None = None
        self._lag.reset()
        self.gaps.reset()
        self.unwrap_heading = ContinuousHeading()
        self.filled = 0

    def _invalid(self, t: float, reason: str) -> DetectorOutput:
        self.observer.reset()
        self.lowpass.reset()
        self._armed_at = None
        self._last = None
        self._lag.reset()
        return _no_residual(t, reason, np.full(3, math.nan))

    def step(
        self,
        t: float,
        x1: Vector | None,
        x2: Vector | None,
        tau_c: Vector | None,
        psi: float | None = None,
    ) -> DetectorOutput:
        """
        One sample at time t (s): measured x1, x2 (world), tau_c (N, N, N m) applied from t on.

        `psi` is accepted for interface symmetry with the isolator; the observer uses x1[2].
        """
        try:
            t = float(t)
        except (TypeError, ValueError):
            t = math.nan
        if not math.isfinite(t):
            return self._invalid(t, 'non-finite time stamp')
        x1, x2, tau_c = _floats3(x1), _floats3(x2), _floats3(tau_c)
        if x1 is None or x2 is None:
            self._t_last = None
            return self._invalid(t, 'non-finite or malformed state')
        if tau_c is None:
            self._t_last = None
            return self._invalid(t, 'non-finite or malformed tau_c')
        restart = ''
        missing = 0
        if self._t_last is not None:
            gap = t - self._t_last
            if gap <= 0.0:
                return _no_residual(t, 'time did not advance', np.full(3, math.nan))
            if self.gaps.long(gap):
                self._invalid(t, 'gap')
                restart = f'restarted after a {gap:.3f} s gap in the input'
            else:
                missing = int(round(gap / self.observer.dt)) - 1
        self._t_last = t
        if self._armed_at is None:
            self._armed_at = t + self.warmup_s
        psi = self.unwrap_heading(x1[2])
        now = (x1[0], x1[1], psi, x2[0], x2[1], x2[2])
        if missing > 0 and self._last is not None:
            self._bridge(self._last, now, missing)
        self._last = (now, tau_c)
        v = self.observer.step_values(*now, *self._delivered(tau_c))
        xi = self.lowpass.step(v)
        if restart:
            return _no_residual(t, restart, np.array(v))
        sc = self.xi_scale
        norm = math.sqrt((sc[0] * xi[0]) ** 2 + (sc[1] * xi[1]) ** 2 + (sc[2] * xi[2]) ** 2)
        tc = math.sqrt(tau_c[0] ** 2 + tau_c[1] ** 2 + tau_c[2] ** 2)
        threshold = self.c1 + self.c2 * tc
        detected = t >= self._armed_at and norm > threshold
        return DetectorOutput(
            t,
            np.array(xi),
            norm,
            threshold,
            detected,
            True,
            restart or ('' if t >= self._armed_at else 'warming up'),
            np.array(v),
        )

    def _bridge(self, last: tuple, now: tuple, missing: int) -> None:
        """
        Step the observer and the LPF through `missing` grid samples since the last sample.

        A straight line in x1, x2 from the last sample to now, the last tau_c held, as the module
        docstring says.
        """
        before, tau = last
        for j in range(1, missing + 1):
            a = j / (missing + 1)
            x, y, psi, xd, yd, psid = (p + a * (q - p) for p, q in zip(before, now))
            tx, ty, mz = self._delivered(tau)
            self.lowpass.step(self.observer.step_values(x, y, psi, xd, yd, psid, tx, ty, mz))
        self.filled += missing

    def _delivered(self, tau_c: tuple[float, float, float]) -> tuple[float, ...]:
        """Return the observer's input for a step with tau_c held: tau_c, or its lagged mean."""
        return self._lag.step(tau_c)
