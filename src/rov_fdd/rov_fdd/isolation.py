"""
Active fault isolation (15) and the bookkeeping of one AFD phase, on the samples' own stamps.

r is the amplitude at the injection frequency f of the measured velocities x_dot, y_dot, psi_dot
over the last `window_s` (4 s) of the injection:

    r_i = |A_i|,  x2_i(t) ~ m_i + Re(A_i exp(j 2 pi f (t - t0)))   (least squares on the stamps)

(goertzel.fit_sinusoid, which says why this form). On the paper's uniform window (800 samples
at 200 Hz, two periods of 0.5 Hz) it equals the Goertzel value 2 |X(f)| / N of (15) to roundoff;
on jittered, lossy or bursty samples it still estimates the amplitude without the mean leaking
in. Decision (15): fault if ||R r||_inf > c3, otherwise disturbance. A fault decision is then
tested by the identification (identification.py), which models the force at f from the thrust
actually commanded (u clipped at u_max): when that model with the current W_hat already explains
it (the force beyond W_hat under `identification.min_response_n`), r came from the known inputs
(e.g. an injection that saturated the thrusters), not from an actuator fault, and the decision is
'disturbance'.

Validity (`WindowRule`, numbers in config/fdd.yaml `isolation.*`): a window decides only when
  - its samples account for at least `min_coverage` of its length at the source's own sample
    period (rov_fdd.sampling.nominal_period of the recorded stamps: pre-roll and phase; any
    odometry rate, fdd.rate_hz plays no part),
  - no interval of it longer than `max_gap_periods` / f is without a sample (window edges count),
  - it holds at least `min_samples` samples;
otherwise the result is invalid with the reason (`WindowCheck`). Non-finite velocity samples and
samples not after the previous stamp (reordered, duplicated) are left out of the window and
counted, not fatal by themselves.

The isolator also keeps a ring buffer of the last samples (t, psi, u, tau_c, xi_eq), the last
preroll_s + max_phase_s seconds of them (at most that many seconds at fdd.rate_hz), so that the
identification (identification.py) sees a pre-roll before the phase; at the first sample with
t >= t0 + Delta t it returns the result. Identification with too few samples gives no new W_hat.
"""

from collections import deque
from dataclasses import dataclass, field
import math
from typing import Any, Sequence

import numpy as np
from rov_fdd.afd_timing import SequentialRule, Verdict
from rov_fdd.goertzel import fit_sinusoid
from rov_fdd.identification import FaultIdentifier, IdentificationResult
from rov_fdd.sampling import check_window, nominal_period, WindowCheck, WindowRule
from rov_msgs_py.codecs import Isolation

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""

_NAN3 = (math.nan,) * 3
_NAN4 = (math.nan,) * 4


def _float_values(values: Vector | None, missing: Sequence[float]) -> Sequence[float]:
    """[float(v) for v in values] (`missing` for None), without numpy's per-element cost."""
    if values is None:
        return missing
    if type(values) is np.ndarray and values.dtype == np.float64 and values.ndim == 1:
        return values.tolist()
    return [float(v) for v in values]


@dataclass
class IsolationResult:
    """
    The result of one AFD phase (ISOLATION_LAYOUT).

    Valid with a decision, or invalid with the reason.
    """

    stamp: float
    t0: float
    decision: str | None
    r: np.ndarray
    isolated_thruster: int | None
    w_hat: np.ndarray
    valid: bool
    reason: str = ''
    identification: IdentificationResult | None = None
    velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    window: WindowCheck | None = None
    noise_gain: float = math.nan

    def message(self) -> Isolation:
        """Return the /rov/fdd/isolation result (rov_msgs_py.codecs.Isolation)."""
        r1, r2, r3 = map(float, self.r)
        w1, w2, w3, w4 = map(float, self.w_hat)
        return Isolation(
            self.stamp,
            self.t0,
            self.decision,
            (r1, r2, r3),
            self.isolated_thruster,
            (w1, w2, w3, w4),
            self.valid,
        )

    def as_list(self) -> list[float]:
        """Values in ISOLATION_LAYOUT order."""
        return self.message().to_values()


@dataclass
class _Phase:
    t0: float
    duration: float
    w_hat: np.ndarray
    stamps: list = field(default_factory=list)
    velocities: list = field(default_factory=list)
    non_finite: int = 0
    out_of_order: int = 0
    checked_end: float = math.nan  # sequential window: the last check point evaluated
    verdict: Verdict | None = None  # and what it found


class ActiveFaultIsolator:
    """
    Residual r (15) of an AFD phase, decision, then identification.

    Residual r (15) fitted on the stamped velocities of an AFD phase, decision, then
    identification.
    """

    def __init__(
        self,
        sample_rate_hz: float,
        frequency_hz: float,
        window_s: float,
        r_scale: Vector,
        c3: float,
        identifier: FaultIdentifier | None,
        preroll_s: float,
        max_phase_s: float,
        *,
        rule: WindowRule,
        sequential: SequentialRule | None = None,
        duration_s: float = math.inf,
    ) -> None:
        """
        Set up the isolation (module docstring).

        sequential: the sequential window's rule (afd_timing.py), None for the paper's fixed one;
        duration_s: Delta t, the last check point (an announced phase shorter than it is judged
        at its end by `sequential` and goes on when undecided).
        """
        r_scale = np.asarray(r_scale, dtype=float)
        if r_scale.shape != (3,) or not np.all(r_scale > 0.0):
            raise ValueError(
                f'isolation: R must be diagonal positive definite (3 values > 0), got {r_scale}'
            )
        if not c3 > 0.0:
            raise ValueError(f'isolation: c3 of (15) must be > 0, got {c3}')
        if not (
            sample_rate_hz > 0.0 and 0.0 < frequency_hz < sample_rate_hz / 2.0 and window_s > 0.0
        ):
            raise ValueError('isolation: need fs > 0, 0 < f < fs/2 and window_s > 0')
        if not (preroll_s >= 0.0 and max_phase_s > 0.0):
            raise ValueError('isolation: need preroll_s >= 0 and max_phase_s > 0')
        self.sample_rate_hz = float(sample_rate_hz)
        self.dt = 1.0 / self.sample_rate_hz
        self.frequency_hz = float(frequency_hz)
        self.window_s = float(window_s)
        self.window_samples = int(round(window_s * sample_rate_hz))
        self.r_scale = r_scale
        self.c3 = float(c3)
        self.rule = rule
        self.identifier = identifier
        self.sequential = sequential
        self.duration_s = float(duration_s)
        # the last span_s seconds of samples, at most as many as span_s holds at fdd.rate_hz (a
        # source at that rate fills it exactly, a slower one keeps the same seconds)
        self.span_s = float(preroll_s + max_phase_s)
        self._buffer: deque = deque(maxlen=int(math.ceil(self.span_s * sample_rate_hz)) + 1)
        self._phase: _Phase | None = None
        self._t_last = -math.inf
        self.out_of_order = 0
        self.last_result: IsolationResult | None = None

    def set_c3(self, c3: float) -> None:
        """c3 of (15) for the decisions from now on (run-time tuning); finite and > 0."""
        if not (math.isfinite(c3) and c3 > 0.0):
            raise ValueError(f'isolation: c3 of (15) must be finite and > 0, got {c3}')
        self.c3 = float(c3)

    @property
    def active(self) -> bool:
        return self._phase is not None

    def announce(self, t0: float, duration_s: float, w_hat: Vector) -> None:
        """
        Announce an AFD phase injecting from t0 for duration_s (s) (idempotent).

        w_hat: the health estimate in force during the phase.
        """
        if self._phase is not None and self._phase.t0 == t0:
            if self.sequential is not None and duration_s > self._phase.duration:
                self._phase.duration = float(duration_s)  # the next check point
            return
        if self.last_result is not None and self.last_result.t0 == t0:
            return  # that phase is decided already (its commands may still be arriving)
        w_hat = np.asarray(w_hat, dtype=float)
        shortest = self.window_s if self.sequential is None else 0.0  # check points may be shorter
        if not (math.isfinite(t0) and duration_s >= shortest and duration_s > 0.0):
            raise ValueError(
                f'isolation: phase t0 {t0} must be finite and Delta t {duration_s} >= window '
                f'{self.window_s}'
            )
        self._phase = _Phase(t0=float(t0), duration=float(duration_s), w_hat=w_hat.copy())

    def cancel(self) -> None:
        self._phase = None

    def step(
        self,
        t: float,
        x2: Vector,
        psi: float = math.nan,
        u: Vector | None = None,
        tau_c: Vector | None = None,
        xi_eq: Vector | None = None,
    ) -> IsolationResult | None:
        """
        One sample stamped t (s).

        Measured world velocities x2 (3), heading psi, commanded u (4), tau_c (3), xi_eq
        (3). A sample not after the previous stamp (reordered or repeated) is ignored and
        counted.

        Returns the phase's result at its first sample with t >= t0 + Delta t, else None.
        """
        t = float(t)
        ph = self._phase
        if not t > self._t_last:
            self.out_of_order += 1
            if ph is not None:
                ph.out_of_order += 1
            return None
        self._t_last = t
        buffer = self._buffer
        oldest = t - self.span_s - 0.5 * self.dt
        while buffer and buffer[0][0] < oldest:
            buffer.popleft()
        buffer.append(
            (
                t,
                float(psi),
                *_float_values(u, _NAN4),
                *_float_values(tau_c, _NAN3),
                *_float_values(xi_eq, _NAN3),
            )
        )
        if ph is None:
            return None
        half = 0.5 * self.dt
        end = ph.t0 + ph.duration
        interim = None
        if t >= end - half:
            if self.sequential is None or ph.duration >= self.duration_s - half:
                return self._finish(t)
            if ph.checked_end == end:
                return None  # answered; the next check point is not announced yet
            interim = self._check_point(t, ph, end)
            if self._phase is None:
                return interim
        if self.sequential is not None or t >= end - self.window_s - half:
            vel = _float_values(x2, ())
            if len(vel) != 3 or not (
                math.isfinite(vel[0]) and math.isfinite(vel[1]) and math.isfinite(vel[2])
            ):
                ph.non_finite += 1
                return interim
            ph.stamps.append(t)
            ph.velocities.append(vel)
        return interim

    def _check_point(self, t: float, ph: _Phase, end: float) -> IsolationResult:
        """
        Judge a check point of the sequential window (afd_timing.py).

        The phase's result when the rule accepts it (the phase is over), else an invalid result
        saying so (the supervisor injects on to the next check point).
        """
        assert self.sequential is not None, 'sequential window only'
        result = self._evaluate(t, ph, end)
        ident = result.identification
        verdict = Verdict(
            result.decision if result.valid else None,
            ident.thrusters if ident is not None and ident.valid else (),
            result.w_hat.copy(),
            float(np.max(self.r_scale * result.r)) if result.valid else math.inf,
            ident.response_n if ident is not None else math.nan,
        )
        before, ph.verdict, ph.checked_end = ph.verdict, verdict, end
        floor = self.identifier.min_response_n if self.identifier is not None else 0.0
        if self.sequential.accepts(before, verdict, self.c3, floor):
            self._phase = None
            self.last_result = result
            return result
        return IsolationResult(
            stamp=t,
            t0=ph.t0,
            decision=None,
            r=result.r,
            isolated_thruster=None,
            w_hat=ph.w_hat.copy(),
            valid=False,
            reason=(
                f'sequential window: undecided at {end - ph.t0:g} s ({verdict.decision}, '
                f'thrusters {verdict.thrusters}); injecting on'
            ),
            window=result.window,
        )

    def _finish(self, t: float) -> IsolationResult:
        ph = self._phase
        assert ph is not None, 'called while a phase runs'
        self._phase = None
        result = self._evaluate(t, ph, ph.t0 + ph.duration)
        self.last_result = result
        return result

    def _evaluate(self, t: float, ph: _Phase, end: float) -> IsolationResult:
        """
        Decide (15) on the velocities of [end - window_s, end), then identify on [t0, end).

        A sequential window's check point shorter than window_s takes the injection so far.
        """
        stamps = np.array(ph.stamps, dtype=float)
        velocities = np.array(ph.velocities, dtype=float).reshape(-1, 3)
        window_s = self.window_s
        if self.sequential is not None:  # the whole injection is kept: its last window_s
            window_s = min(window_s, end - ph.t0)
            keep = stamps >= end - window_s - 0.5 * self.dt
            stamps, velocities = stamps[keep], velocities[keep]
        excluded = ', '.join(
            f'{count} {what} samples left out'
            for count, what in ((ph.non_finite, 'non-finite'), (ph.out_of_order, 'out-of-order'))
            if count
        )
        period = nominal_period([row[0] for row in self._buffer])
        check = check_window(
            stamps, end - window_s, end, period, self.frequency_hz, self.rule, excluded
        )
        r = np.full(3, math.nan)
        noise_gain = math.nan
        if stamps.shape[0] >= 3:
            fit = fit_sinusoid(
                stamps,
                velocities,
                self.frequency_hz,
                ph.t0,
                check.expected_samples or self.window_samples,
            )
            r, noise_gain = fit.r, fit.noise_gain
        common: dict[str, Any] = {
            'stamp': t,
            't0': ph.t0,
            'r': r,
            'w_hat': ph.w_hat.copy(),
            'velocities': velocities,
            'window': check,
            'noise_gain': noise_gain,
        }
        if not check.valid:
            result = IsolationResult(
                decision=None,
                isolated_thruster=None,
                valid=False,
                reason=f'isolation window invalid: {check.reason}',
                **common,
            )
            return result
        fault = float(np.max(self.r_scale * r)) > self.c3
        result = IsolationResult(
            decision='fault' if fault else 'disturbance',
            isolated_thruster=None,
            valid=True,
            **common,
        )
        if fault and self.identifier is not None:
            self._apply_identification(result, ph, end)
        return result

    def _apply_identification(self, result: IsolationResult, ph: _Phase, end: float) -> None:
        """Identify the faulty thruster of a phase decided a fault; into ``result``."""
        assert self.identifier is not None, 'called with an identifier'
        ident = self._identify(ph, end)
        result.identification = ident
        if ident.valid:
            result.isolated_thruster = ident.thruster
            result.w_hat = ident.w_hat.copy()
            result.reason = ident.reason
        elif ident.response_n < self.identifier.min_response_n:
            # the force at f is what W_hat predicts from the thrust actually commanded (clipped
            # at u_max included): the velocity response is no actuator fault
            result.decision = 'disturbance'
            result.reason = (
                'r over c3, but the force response at f beyond W_hat is '
                f'{ident.response_n:.1f} N, '
                f'under min_response_n {self.identifier.min_response_n:g} N: no actuator '
                'fault '
                f"(the injection saturated, or the response is the known inputs' own)"
            )
        else:
            result.reason = f'fault isolated but not identified: {ident.reason}'

    def _identify(self, ph: _Phase, end: float) -> IdentificationResult:
        assert self.identifier is not None, 'called with an identifier'
        rec = np.array(self._buffer)
        t = rec[:, 0]
        start = ph.t0
        if self.sequential is not None and end < ph.t0 + self.duration_s - 0.5 * self.dt:
            # a check point before Delta t: its DFT window starts afd_timing.skip_s after t0
            start -= self.identifier.skip_s - self.sequential.skip_s
        return self.identifier.identify(
            t,
            rec[:, 1],
            rec[:, 2:6],
            rec[:, 6:9],
            rec[:, 9:12],
            ph.w_hat,
            start,
            end,
        )
