"""
The FDD supervisor.

The state machine around detection (10), AFD (11), isolation (15), identification.

    NOMINAL --(10) holds for persistence_s, detection armed--> DETECTED
        freeze the reference, settle
    DETECTED --settle_s--> INJECTING
        u_aux (11) for Delta t from t0
    INJECTING --t >= t0 + Delta t--> DECIDING
        wait for the isolator's result
    DECIDING --invalid, tries left--> INJECTING
        repeat the injection at once
    DECIDING --disturbance / invalid after the last try--> NOMINAL
        resume, W_hat unchanged
    DECIDING --fault, identified--> IDENTIFYING
        publish the new W_hat, keep holding
    IDENTIFYING --identify_hold_s--> NOMINAL
        resume with the new allocation

Detection re-arms after a phase by the first of three rules, so that a persistent disturbance
gives one AFD phase, not a loop, and a new fault is not masked:
- rise: the excess e of the residual over the threshold has changed over the last
  rearm_rise_window_s W by more than rearm_rise_n beyond its (positive) change over the W before:
  (e(t) - e(t - W)) - max(0, e(t - W) - e(t - 2 W)) > rearm_rise_n, counted from the release (e
  before the first sample since then is that sample's). A new fault is a step of the residual
  (hundreds to thousands of N within 1 s after the LPF); a disturbance the phase decided on grows
  back steadily as the vehicle re-accelerates, a change the window before had too. Measured on
  campaign runs (seed 1) after releases: up to 158 N in runs without a fault (30 releases),
  against over 300 N for 39 of 50 faults. This rule runs from the release on, so a fault in the
  re-arm period is detected about as fast as one in NOMINAL.
- under: the residual has stayed under the threshold for rearm_s, evaluated only from
  rearm_delay_s after the reference is released: while the vehicle re-accelerates from the stop,
  a velocity-dependent disturbance (a current error acts through the drag) looks smaller than it
  is.
- bound: rearm_max_s after the release, whatever the residual does (a slow change no rule above
  sees: an incipient fault that began during the phase).
Invalid residual samples never trigger a detection.

Sequential test (fdd.yaml sequential.test: cusum; rov_fdd.sequential_test): its alarm, the
`alarm` of `step`, starts a phase in NOMINAL whether or not (10) has re-armed (the test restarts
itself at each release, so it is never disarmed); an alarm after the injection (deciding,
identifying) starts a new phase at the release, its t_detect the alarm's time. In the settle and
the injection the phase under way covers a new fault. alarm = False throughout is (10) alone.
With `sequential` set (rov_fdd.sequential_step, rov_fdd.config.build_sequential_step) the
supervisor runs the test itself on each `sample` of `step` as it answers it (a deferred sample
after the decision), with its last command (hold, u_aux on) and W_hat; the sample's velocity
feeds the steady settle the same way.

Scheduled test (fdd.yaml supervisor.scheduled_s, not in the paper; 0: off): once detection has
been armed that long with no phase, a phase starts by itself. A loss the loop hides from every
passive test (a thruster it hardly asks to push leaves (1 - w) b_i u_i of a few newtons, under
thresholds sized for model error) is then seen by the injection (11), whose DFT at f rejects what
is constant.

Warm-up: no detection for `warmup_s` from the first valid residual sample, and again from the
first valid one after invalid samples (the detector restarts its observer and LPF on bad input
and signals a restart with an invalid sample): the observer and the 8th-order LPF settle first.
The time counts from that sample's stamp, not from t = 0, so it holds on a vehicle's wall clock
(stamps ~1.7e9 s) as in simulation.

Invalid phases: an isolation result that cannot decide (too few samples in the window, a gap,
no result in time: the isolator's reason), or a fault isolated but not identified (r over c3 but
no one- or two-thruster fault explains the response), does not end the phase as a disturbance.
The vehicle is still held and settled, so the injection is repeated at once with a new t0, up to
`afd_tries` injections in all; each retry is an event (level 'warn', code 'afd_retry') with the
reason. After the last try the phase's decision is 'invalid' with the reason (level 'error', code
'afd_invalid'), W_hat is unchanged and the vehicle resumes.

In the DECIDING phase the supervisor defers: `step` buffers the residual samples and returns no
command until `on_isolation` delivers the result for that phase, then answers the buffered
samples in order. A lockstep graph therefore waits for the decision deterministically.
"""

import bisect
from collections import deque
from dataclasses import dataclass, field
import enum
import math
from typing import Sequence

import numpy as np
from rov_fdd.afd_timing import Steadiness, SteadyRule
from rov_fdd.sampling import SourcePeriod
from rov_fdd.sequential_step import SequentialStep
from rov_msgs_py.codecs import FddCommand, Residual

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


class Phase(enum.Enum):
    NOMINAL = 'nominal'
    DETECTED = 'detected'
    INJECTING = 'injecting'
    DECIDING = 'deciding'
    IDENTIFYING = 'identifying'


_NOMINAL, _INJECTING, _DECIDING, _IDENTIFYING = (
    Phase.NOMINAL,
    Phase.INJECTING,
    Phase.DECIDING,
    Phase.IDENTIFYING,
)


@dataclass
class AfdPhaseRecord:
    """One AFD phase as summary.json reports it."""

    t_detect: float
    t_start: float = math.nan
    t_end: float = math.nan
    decision: str | None = None
    r: list[float] = field(default_factory=lambda: [math.nan] * 3)
    isolated_thruster: int | None = None
    w_hat: list[float] = field(default_factory=list)
    t_resume: float = math.nan
    reason: str = ''
    tries: int = 1
    invalid_reasons: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        """
        t_start / t_end are those of the last injection (the one that decided).

        Decision 'fault', 'disturbance' or 'invalid' (then `reason` says why; also for a
        phase not over yet).
        """
        decision, reason = self.decision, self.reason
        if decision is None:  # still running when asked (the run ended first): it did not decide
            decision, reason = 'invalid', 'the phase was not over'
        return {
            't_detect': self.t_detect,
            't_start': self.t_start,
            't_end': self.t_end,
            'decision': decision,
            'r': list(self.r),
            'isolated_thruster': self.isolated_thruster,
            'w_hat': list(self.w_hat),
            'reason': reason,
            'tries': self.tries,
        }


@dataclass(frozen=True)
class SupervisorEvent:
    """
    A logged transition or notice.

    Time (s), severity ('info' | 'warn' | 'error'), message, and a machine-readable code for
    the events a node may act on ('' for plain transitions; 'afd_retry', 'afd_invalid').
    """

    t: float
    level: str
    message: str
    code: str = ''


def _check_arguments(
    w_hat0: np.ndarray,
    *,
    amplitude_n: float,
    frequency_hz: float,
    duration_s: float,
    rearm_rise_n: float,
    decision_timeout_s: float,
    settle_s: float,
    identify_hold_s: float,
    persistence_s: float,
    rearm_s: float,
    rearm_delay_s: float,
    warmup_s: float,
    afd_tries: int,
    rearm_max_s: float,
    rearm_rise_window_s: float,
    max_gap_s: float,
    scheduled_s: float,
) -> None:
    """Raise ValueError for an argument of `Supervisor` out of its range."""
    if w_hat0.shape != (4,) or not np.all((w_hat0 > 0.0) & (w_hat0 <= 1.0)):
        raise ValueError(f'supervisor: initial W_hat must be 4 values in (0, 1], got {w_hat0}')
    for name, value in (
        ('amplitude_n', amplitude_n),
        ('frequency_hz', frequency_hz),
        ('duration_s', duration_s),
        ('rearm_rise_n', rearm_rise_n),
        ('decision_timeout_s', decision_timeout_s),
    ):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f'supervisor: {name} must be > 0, got {value}')
    for name, value in (
        ('settle_s', settle_s),
        ('identify_hold_s', identify_hold_s),
        ('persistence_s', persistence_s),
        ('rearm_s', rearm_s),
        ('rearm_delay_s', rearm_delay_s),
        ('scheduled_s', scheduled_s),
    ):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f'supervisor: {name} must be >= 0, got {value}')
    if not (math.isfinite(warmup_s) and warmup_s >= 0.0):
        raise ValueError(f'supervisor: warmup_s must be >= 0, got {warmup_s}')
    if isinstance(afd_tries, bool) or int(afd_tries) != afd_tries or afd_tries < 1:
        raise ValueError(f'supervisor: afd_tries must be an integer >= 1, got {afd_tries}')
    if not (rearm_max_s >= rearm_delay_s):
        raise ValueError(
            f'supervisor: rearm_max_s must be >= rearm_delay_s {rearm_delay_s}, got '
            f'{rearm_max_s}'
        )
    if not (rearm_rise_window_s > 0.0):
        raise ValueError(
            f'supervisor: rearm_rise_window_s must be > 0, got {rearm_rise_window_s}'
        )
    if not (max_gap_s > 0.0):
        raise ValueError(f'supervisor: max_gap_s must be > 0, got {max_gap_s}')


def _checked_points(check_points: Sequence[float] | None, duration: float) -> tuple[float, ...]:
    """Return the injection's check points, increasing to Delta t (ValueError otherwise)."""
    points = (duration,) if check_points is None else tuple(map(float, check_points))
    if not points or abs(points[-1] - duration) > 1e-9 or list(points) != sorted(points):
        raise ValueError(
            f'supervisor: check points must increase to Delta t {duration}, got {points}'
        )
    return points


class Supervisor:
    """State machine of the module docstring. Feed residual samples in time order with `step`."""

    sequential: SequentialStep | None = None
    """The sequential test beside (10), run on `step`'s samples; None: (10) alone (the paper)."""

    def __init__(
        self,
        w_hat0: Vector,
        amplitude_n: float,
        frequency_hz: float,
        duration_s: float,
        settle_s: float,
        identify_hold_s: float,
        persistence_s: float,
        rearm_s: float,
        rearm_delay_s: float,
        rearm_rise_n: float,
        decision_timeout_s: float,
        *,
        warmup_s: float = 0.0,
        afd_tries: int = 1,
        rearm_max_s: float = math.inf,
        rearm_rise_window_s: float = math.inf,
        max_gap_s: float = math.inf,
        max_gap_periods: float = 0.0,
        check_points: Sequence[float] | None = None,
        steady: SteadyRule | None = None,
        scheduled_s: float = 0.0,
    ) -> None:
        """
        Set the supervisor's timing and thresholds (see the module docstring).

        warmup_s = 0, afd_tries = 1 and rearm_max_s = inf (the keyword defaults) are the behaviour
        before they existed; rearm_rise_window_s = inf takes the rise against the first sample
        after the release. max_gap_s, max_gap_periods: a residual gap over the detector's limit
        (sampling.gap_limit) restarts the warm-up, with or without the detector's invalid sample
        (inf: only that sample). rov_fdd.config.build_supervisor passes fdd.yaml's values.
        check_points: the injection lengths (s) at which the isolator judges a sequential window
        (rov_fdd.afd_timing), the last Delta t; None: Delta t only (the paper). steady: the
        steady settle's rule (None: settle_s always, the paper); `note_motion` feeds it.
        scheduled_s: the scheduled test's period (module docstring; 0: none, the paper).
        """
        w_hat0 = np.asarray(w_hat0, dtype=float)
        _check_arguments(
            w_hat0,
            amplitude_n=amplitude_n,
            frequency_hz=frequency_hz,
            duration_s=duration_s,
            rearm_rise_n=rearm_rise_n,
            decision_timeout_s=decision_timeout_s,
            settle_s=settle_s,
            identify_hold_s=identify_hold_s,
            persistence_s=persistence_s,
            rearm_s=rearm_s,
            rearm_delay_s=rearm_delay_s,
            warmup_s=warmup_s,
            afd_tries=afd_tries,
            rearm_max_s=rearm_max_s,
            rearm_rise_window_s=rearm_rise_window_s,
            max_gap_s=max_gap_s,
            scheduled_s=scheduled_s,
        )
        self.scheduled_s = float(scheduled_s)
        self.rearm_max_s = float(rearm_max_s)
        self.rearm_rise_window_s = float(rearm_rise_window_s)
        self.gaps = SourcePeriod(max_gap_s, max_gap_periods)
        self.warmup_s = float(warmup_s)
        self.afd_tries = int(afd_tries)
        self._valid_since: float | None = None
        self.w_hat = w_hat0.copy()
        self.amplitude = float(amplitude_n)
        self.frequency = float(frequency_hz)
        self.duration = float(duration_s)
        self.settle_s = float(settle_s)
        self.identify_hold_s = float(identify_hold_s)
        self.persistence_s = float(persistence_s)
        self.rearm_s = float(rearm_s)
        self.rearm_delay_s = float(rearm_delay_s)
        self._t_released = -math.inf
        self.rearm_rise_n = float(rearm_rise_n)
        self.decision_timeout_s = float(decision_timeout_s)
        self.check_points = _checked_points(check_points, self.duration)
        self._steadiness = Steadiness(steady) if steady is not None else None
        self._init_state()

    def _init_state(self) -> None:
        """Set the state machine's state at its start: nominal, armed, nothing recorded."""
        self.phase = Phase.NOMINAL
        self.armed = True
        self._armed_since: float | None = None  # the scheduled test's clock
        self.detection_enabled = True
        self._requested: float | None = None
        self.paused = False  # the operator's pause: the reference frozen between phases
        # stamp from which the pause holds: a sample stamped before it (a lagging residual) is
        # answered as the mission was then, so no hold starts before the pause or the safe state
        self._paused_from = -math.inf
        self.mission_ended = ''  # the controller's safe state (why), for good: held, no detection
        self.phases: list[AfdPhaseRecord] = []
        self.events: list[SupervisorEvent] = []
        self.w_hat_changed = False
        self.input_ok = True
        self.last_decision: str | None = None
        self.last_r = [math.nan] * 3
        self.last_isolated: int | None = None
        self._t_enter = 0.0
        self._t0 = math.nan
        self._point = 0  # the check point the injection runs to (check_points)
        self._exceed_since: float | None = None
        self._below_since: float | None = None
        # (t, excess) of the samples since the release, from the last at or before t - 2 W on
        self._recent: deque[tuple[float, float]] = deque()
        # (t, norm, threshold, valid, answered by the decision, sequential test alarm, sample)
        self._pending: list[tuple[float, float, float, bool, bool, bool, Residual | None]] = []
        self._in_force = (False, False)  # (hold, afd_active) of the last command made
        self._last_t: float | None = None
        self._alarm_at: float | None = None  # a sequential test alarm during a phase

    # --- helpers ---
    def _log(self, t: float, level: str, message: str, code: str = '') -> None:
        self.events.append(SupervisorEvent(t, level, message, code))

    def drain_events(self) -> list[SupervisorEvent]:
        events, self.events = self.events, []
        return events

    def _enter(self, t: float, phase: Phase, why: str) -> None:
        self._log(t, 'info', f'{self.phase.value} -> {phase.value} at t = {t:.3f} s: {why}')
        self.phase = phase
        self._t_enter = t

    def _command(self, t: float) -> FddCommand:
        phase = self.phase
        if phase is _NOMINAL:
            hold = self.paused and t >= self._paused_from
            self._in_force = (hold, False)
            return FddCommand(t, hold, False, 0.0, 0.0, 0.0, 0.0)
        if phase is _INJECTING:
            t0 = self._t0
            self._in_force = (True, True)
            return FddCommand(
                t,
                True,
                True,
                t0 if math.isfinite(t0) else 0.0,
                self.amplitude,
                self.frequency,
                self.check_points[self._point],
            )
        t0 = self._t0 if phase is _DECIDING or phase is _IDENTIFYING else 0.0
        self._in_force = (True, False)
        return FddCommand(t, True, False, t0 if math.isfinite(t0) else 0.0, 0.0, 0.0, 0.0)

    def request_afd(self, t: float) -> None:
        """
        Start an AFD phase at the first residual sample at or after t, whatever (10) says.

        Start an AFD phase at the first residual sample at or after t, whatever (10) says
        (an operator's request; also how the noise floor of r is measured without a fault).
        """
        self._requested = float(t)

    def end_mission(self, t: float, reason: str) -> None:
        """
        End the mission for good: the controller is in its safe state (rov_control.safe_state).

        The reference stays frozen (a restarted controller gets the hold from the command
        history), no new detection starts a phase, and the operator cannot resume; a phase under
        way ends as it would.
        """
        if self.mission_ended:
            return
        self.mission_ended = reason or 'safe state'
        self.paused = True
        self._paused_from = float(t)
        self.detection_enabled = False
        self._requested = None
        self._log(t, 'error', f'mission ended by the safe state at t = {t:.3f} s: {reason}')

    def operator_afd(self, t: float) -> str:
        """
        Request an AFD phase from t: an operator's diagnosis test now (a pre-dive check).

        Return '' if requested, else why not: only between phases, with AFD possible (no failed
        thruster), and one request at a time. The result comes as any phase's does.
        """
        if self.mission_ended:
            return f'the mission ended in the safe state ({self.mission_ended})'
        if self.phase is not _NOMINAL:
            return f'an FDD phase is under way ({self.phase.value})'
        if not self.afd_possible:
            return 'no AFD with a failed thruster (w_hat = 0): null(B W_hat) moves only it'
        if self._requested is not None:
            return f'an AFD phase is already requested from t = {self._requested:.3f} s'
        self.request_afd(t)
        self._log(t, 'info', f'AFD phase requested by the operator from t = {t:.3f} s')
        return ''

    def reset_w_hat(self, t: float) -> str:
        """
        Reset W_hat to the healthy vehicle (I, after a repair); return '' or why not.

        Only between phases: a phase in progress keeps the W_hat it injects with.
        """
        if self.phase is not _NOMINAL:
            return f'an FDD phase is under way ({self.phase.value})'
        old = self.w_hat.tolist()
        self.w_hat = np.ones(4)
        self.w_hat_changed = True
        self._log(t, 'warn', f'W_hat reset to the healthy vehicle by the operator (was {old})')
        return ''

    def pause(self, t: float, paused: bool) -> str:
        """
        Pause (freeze the reference, as a phase does) or resume the mission; return what it did.

        Detection goes on while paused. Resuming is a release: detection re-arms as after a
        phase (the vehicle re-accelerates). A phase that ends while paused keeps the hold.
        """
        if self.mission_ended:
            return f'refused: the mission ended in the safe state ({self.mission_ended})'
        if paused == self.paused:
            return f'mission already {"paused" if paused else "running"}'
        self.paused = bool(paused)
        if paused:
            self._paused_from = float(t)
            self._log(t, 'info', f'mission paused by the operator at t = {t:.3f} s')
            return 'mission paused: reference frozen'
        self._log(t, 'info', f'mission resumed by the operator at t = {t:.3f} s')
        if self.phase is _NOMINAL:
            self._t_released = t
            self.armed = False
            self._below_since = None
            self._exceed_since = None
            self._recent.clear()
        return 'mission resumed: reference released'

    def startup_command(self, stamp: float = -1.0) -> FddCommand:
        """Return the command published before any residual (stamp -1: it answers no sample)."""
        return self._command(stamp)

    @property
    def waiting_for_isolation(self) -> bool:
        return self.phase is Phase.DECIDING

    @property
    def current_t0(self) -> float:
        return self._t0

    @property
    def injection_s(self) -> float:
        """Return the injection length (s from t0) now commanded: the current check point."""
        return self.check_points[self._point]

    @property
    def steady_settle(self) -> bool:
        """Return whether the settle is the steady one (it needs the samples' velocity)."""
        return self._steadiness is not None

    @property
    def uses_samples(self) -> bool:
        """Return whether `step` uses its samples (the sequential test or the steady settle)."""
        return self.sequential is not None or self._steadiness is not None

    def note_motion(self, t: float, x2: Vector) -> None:
        """Take a measured velocity (x_dot, y_dot, psi_dot) for the steady settle, if used."""
        if self._steadiness is not None:
            self._steadiness.note(t, x2)

    # --- inputs ---
    def step(
        self,
        t: float,
        norm: float,
        threshold: float,
        valid: bool = True,
        alarm: bool = False,
        sample: Residual | None = None,
    ) -> list[FddCommand]:
        """
        One residual sample (time s, ||Xi xi_eq|| N, threshold N, validity).

        alarm: a sequential test's (rov_fdd.sequential_test) on this sample; see the module
        docstring, "Sequential test". sample: the residual message with its heading, velocity and
        thrust (rov_msgs_py.codecs.Residual) for `sequential` and the steady settle. The commands
        it answers.

        Empty while deferring for the isolation result; the commands then come from `on_isolation`.
        """
        if self.phase is _DECIDING:
            self._pending.append((t, norm, threshold, valid, False, alarm, sample))
            if t - (self._t0 + self.injection_s) > self.decision_timeout_s:
                self._undecided(
                    self._pending[0][0],
                    [math.nan] * 3,
                    f'no isolation result {self.decision_timeout_s:.3f} s after the injection '
                    'ended',
                )
                return self._flush()
            return []
        command = self._process(t, norm, threshold, valid, alarm, sample)
        if self.phase is _DECIDING:
            # the sample that ended the injection is answered with the decision (deferred)
            self._pending.append((t, norm, threshold, valid, True, alarm, None))
            return []
        return [command]

    def _flush(self) -> list[FddCommand]:
        pending, self._pending = self._pending, []
        return [
            self._command(p[0]) if p[4] else self._process(*p[:4], alarm=p[5], sample=p[6])
            for p in pending
        ]

    def _sample(self, t: float, valid: bool, sample: Residual | None) -> bool:
        """Take a sample's velocity (steady settle) and run `sequential` on it; its alarm."""
        if self._steadiness is not None and sample is not None:
            self._steadiness.note(t, sample.x2)
        seq = self.sequential
        if seq is None:
            return False
        counts = self.phase is not Phase.DETECTED and self.phase is not _INJECTING
        return seq.step(t, sample, valid, self._in_force, self.w_hat, counts)

    def _process(
        self, t: float, norm: float, threshold: float, valid: bool, alarm: bool = False,
        sample: Residual | None = None,
    ) -> FddCommand:  # fmt: skip
        if self._last_t is not None and t <= self._last_t:
            self._log(
                t,
                'warn',
                f'residual sample at t = {t:.3f} s is not after the previous one; ignored',
            )
            return self._command(t)
        gap = t - self._last_t if self._last_t is not None else 0.0
        long_gap = self._last_t is not None and self.gaps.long(gap)
        self._last_t = t
        alarm = self._sample(t, valid, sample) or alarm
        valid = bool(valid) and math.isfinite(norm) and math.isfinite(threshold)
        self._check_input(t, gap, long_gap, valid)
        if alarm and valid and (self.phase is _DECIDING or self.phase is _IDENTIFYING):
            self._latch_alarm(t)
        if self.phase is _NOMINAL:
            if self._requested is not None and t >= self._requested - 1e-9:
                self._requested = None
                self.phases.append(AfdPhaseRecord(t_detect=t))
                if self.afd_possible:
                    self._enter(t, Phase.DETECTED, 'AFD requested; reference frozen')
                else:
                    self._no_afd(t)
            elif valid and self.detection_enabled:
                self._nominal(t, norm, threshold, alarm)
        elif self.phase is Phase.DETECTED:
            held = t - self._t_enter
            steady = self._steadiness is not None and self._steadiness.settled(t, held)
            if held >= self.settle_s - 1e-9 or steady:
                self._t0 = t
                self._point = 0
                self.phases[-1].t_start = t
                self._enter(
                    t,
                    Phase.INJECTING,
                    f'vehicle settled; injecting u_aux (11) a = {self.amplitude:g} N, '
                    f'f = {self.frequency:g} Hz for {self.duration:g} s',
                )
        elif self.phase is _INJECTING:
            if t >= self._t0 + self.check_points[self._point] - 1e-9:
                self.phases[-1].t_end = t
                self._enter(t, Phase.DECIDING, 'injection over; waiting for the isolation result')
        elif self.phase is _IDENTIFYING:
            if t - self._t_enter >= self.identify_hold_s - 1e-9:
                self._resume(t, 'new W_hat in the allocation')
        return self._command(t)

    def _check_input(self, t: float, gap: float, long_gap: bool, valid: bool) -> None:
        """Restart the warm-up after a residual gap or an invalid sample; log the changes."""
        if valid and self.input_ok and long_gap:
            self._log(
                t,
                'warn',
                f'{gap:.3f} s without a residual sample (> {self.gaps.limit_s():g} s): the '
                'detector '
                f'restarted its observer; detection resumes after a {self.warmup_s:g} s warm-up',
            )
            self._exceed_since = None
            self._below_since = None
            self._valid_since = None
        if not valid:
            if self.input_ok:
                self._log(
                    t,
                    'error',
                    'invalid residual sample (non-finite or flagged by the detector): '
                    'detection suspended',
                )
            self.input_ok = False
            self._exceed_since = None
            self._below_since = None
            self._valid_since = None
        else:
            if not self.input_ok:
                self.input_ok = True
                self._log(
                    t,
                    'info',
                    f'residual valid again: detection resumed after a {self.warmup_s:g} s warm-up',
                )
            if self._valid_since is None:
                self._valid_since = t

    def _nominal(self, t: float, norm: float, threshold: float, alarm: bool = False) -> None:
        assert self._valid_since is not None, 'called on a valid sample'
        if t - self._valid_since < self.warmup_s - 1e-9:
            self._exceed_since = None
            self._recent.clear()
            return
        if alarm:  # never disarmed: the test restarts itself at each release
            self._detect(t, 'sequential test alarm (CUSUM over its threshold)')
            return
        excess = norm - threshold
        if not self.armed:
            self._rearm(t, excess)
            if not self.armed:
                return
        if self.scheduled_s:
            self._armed_since = t if self._armed_since is None else self._armed_since
            if t - self._armed_since >= self.scheduled_s - 1e-9 and self.afd_possible:
                self._detect(t, f'scheduled test: no phase for {self.scheduled_s:g} s')
                return
        if excess > 0.0:
            self._exceed_since = t if self._exceed_since is None else self._exceed_since
            if t - self._exceed_since >= self.persistence_s - 1e-9:
                self._detect(t, f'(10) ||Xi xi_eq|| = {norm:.1f} N > {threshold:.1f} N')
        else:
            self._exceed_since = None

    def _latch_alarm(self, t: float) -> None:
        """
        Keep a sequential test alarm after the injection: a new phase starts at the release.

        In the settle and the injection the phase under way covers a new fault (its injection
        decides it), so only an alarm after the injection is kept.
        """
        if self._alarm_at is None:
            self._alarm_at = t
            self._log(t, 'info', f'sequential test alarm at t = {t:.3f} s during the phase')

    def _detect(self, t: float, why: str, t_detect: float | None = None) -> None:
        """Start an AFD phase detected at t_detect (default t): hold, or no AFD possible."""
        self.phases.append(AfdPhaseRecord(t_detect=t if t_detect is None else t_detect))
        self._exceed_since = None
        self._armed_since = None
        if self.afd_possible:
            self._enter(t, Phase.DETECTED, f'{why}; reference frozen')
        else:
            self._no_afd(t)

    def _rearm(self, t: float, excess: float) -> None:
        """Re-arm detection by the rise, under or bound rule of the module docstring."""
        recent, w = self._recent, self.rearm_rise_window_s
        recent.append((t, excess))
        while len(recent) > 1 and recent[1][0] <= t - 2.0 * w + 1e-9:
            recent.popleft()

        def excess_at(tau: float) -> float:
            i = bisect.bisect_right(recent, tau + 1e-9, key=lambda sample: sample[0])
            return recent[max(i - 1, 0)][1]

        before = excess_at(t - w)
        change = excess - before
        change_before = max(0.0, before - excess_at(t - 2.0 * w))
        since = t - self._t_released
        if change - change_before > self.rearm_rise_n:
            why = (
                f'residual excess {excess:.1f} N rose {change:.1f} N in {w:g} s, '
                f'{change - change_before:.1f} N more than in the {w:g} s before '
                f'(> {self.rearm_rise_n:g} N)'
            )
        elif since >= self.rearm_max_s - 1e-9:
            why = f'{self.rearm_max_s:g} s after the release (residual excess {excess:.1f} N)'
        elif since < self.rearm_delay_s - 1e-9:
            return
        elif excess >= 0.0:
            self._below_since = None
            return
        else:
            self._below_since = t if self._below_since is None else self._below_since
            if t - self._below_since < self.rearm_s - 1e-9:
                return
            why = 'residual under the threshold'
        self.armed = True
        recent.clear()
        self._log(t, 'info', f'detection re-armed at t = {t:.3f} s: {why}')

    def on_isolation(
        self,
        t0: float,
        decision: str | None,
        r: Vector,
        isolated_thruster: int | None,
        w_hat: Vector,
        valid: bool,
        reason: str = '',
    ) -> list[FddCommand]:
        """
        Take the isolator's result for the phase that injected from t0.

        Return the deferred commands.
        """
        if self.phase is not Phase.DECIDING or not math.isclose(t0, self._t0, abs_tol=1e-6):
            self._log(
                self._last_t or 0.0,
                'warn',
                f'isolation result for t0 = {t0:.3f} s ignored '
                f'(phase {self.phase.value}, current t0 = {self._t0:.3f} s)',
            )
            return []
        t = self._pending[0][0] if self._pending else (self._last_t or t0 + self.duration)
        r = [float(v) for v in r]
        w_new = np.asarray(w_hat, dtype=float)
        if not valid and self._point < len(self.check_points) - 1:
            # a sequential window undecided at a check point: inject on to the next one
            self._point += 1
            self.phases[-1].t_end = math.nan
            self._enter(
                t,
                Phase.INJECTING,
                f'undecided after {self.check_points[self._point - 1]:g} s '
                f'({reason or "no reason given"}); injecting on to '
                f'{self.check_points[self._point]:g} s',
            )
        elif not valid or decision not in ('fault', 'disturbance'):
            self._undecided(t, r, reason or 'the isolator gave no reason')
        elif decision == 'disturbance':
            self._log(t, 'info', f'decision: disturbance (r = {r}); W_hat unchanged')
            self._close_phase(t, 'disturbance', r, None, reason)
        else:
            ok = (
                isolated_thruster in (1, 2, 3, 4)
                and w_new.shape == (4,)
                and np.all(np.isfinite(w_new))
                and np.all((w_new >= 0.0) & (w_new <= 1.0))
            )
            if not ok:
                # r over c3 but no consistent fault: the response changed during the injection (a
                # fault began or a disturbance ended inside it) or is no one- or two-thruster
                # fault; the vehicle is still held, so the injection is repeated, and after the
                # last try the phase is 'invalid' (a disturbance at f or several faults: the
                # report cannot tell which)
                self._undecided(t, r, f'fault (r = {r}) not identified: {reason or "no estimate"}')
            else:
                assert isolated_thruster is not None  # ok says it is 1..4
                self.w_hat = w_new.copy()
                self.w_hat_changed = True
                self.last_decision, self.last_r, self.last_isolated = (
                    'fault',
                    r,
                    int(isolated_thruster),
                )
                rec = self.phases[-1]
                rec.decision, rec.r, rec.isolated_thruster, rec.w_hat = (
                    'fault',
                    r,
                    int(isolated_thruster),
                    self.w_hat.tolist(),
                )
                self._enter(
                    t,
                    Phase.IDENTIFYING,
                    f'decision: fault on thruster {isolated_thruster} (r = {r}); '
                    f'W_hat = {np.round(self.w_hat, 4).tolist()}',
                )
        return self._flush()

    @property
    def afd_possible(self) -> bool:
        """
        Return False once a thruster is estimated failed (w_hat_i = 0).

        null(B(psi) W_hat) is then span(e_i), an injection that moves only the dead
        thruster, so no auxiliary input (11) excites the other three without moving the
        vehicle (README "Total failure").
        """
        return bool(np.all(self.w_hat > 0.0))

    def _no_afd(self, t: float) -> None:
        """
        Handle a detection while AFD is impossible.

        The phase is decided 'invalid' at once, without a hold.
        """
        failed = [i + 1 for i in range(4) if self.w_hat[i] <= 0.0]
        reason = (
            f'no AFD: thruster(s) {", ".join(map(str, failed))} failed (w_hat = 0), null(B W_hat) '
            'holds no '
            f'injection that excites the others'
        )
        self._log(
            t,
            'error',
            f'detection at t = {t:.3f} s: {reason}; detection re-arms as after a phase',
            'afd_unavailable',
        )
        self._close_phase(t, 'invalid', [math.nan] * 3, None, reason)

    def _undecided(self, t: float, r: Vector, reason: str) -> None:
        """
        Handle a result that cannot decide.

        Repeat the injection from t while tries are left, else 'invalid'.
        """
        rec = self.phases[-1]
        rec.invalid_reasons.append(reason)
        if rec.tries < self.afd_tries:
            rec.tries += 1
            self._log(
                t,
                'warn',
                f'isolation invalid ({reason}): repeating the AFD injection from t = {t:.3f} s, '
                f'try {rec.tries} of {self.afd_tries}',
                'afd_retry',
            )
            self._t0 = t
            self._point = 0
            rec.t_start, rec.t_end = t, math.nan
            self._enter(
                t, Phase.INJECTING, f'repeated injection u_aux (11) for {self.duration:g} s'
            )
            return
        self._log(
            t,
            'error',
            f'isolation invalid ({reason}) after {rec.tries} of {self.afd_tries} tries: decision '
            f'invalid, W_hat unchanged',
            'afd_invalid',
        )
        self._close_phase(t, 'invalid', r, None, reason)

    def _close_phase(
        self, t: float, decision: str | None, r: Vector, isolated: int | None, reason: str
    ) -> None:
        rec = self.phases[-1]
        rec.decision, rec.r, rec.isolated_thruster, rec.w_hat = (
            decision,
            list(r),
            isolated,
            self.w_hat.tolist(),
        )
        rec.reason = reason
        self.last_decision, self.last_r, self.last_isolated = decision, list(r), isolated
        self._resume(t, f'decision {decision}')

    def _resume(self, t: float, why: str) -> None:
        self.phases[-1].t_resume = t
        self._t_released = t
        self._enter(
            t,
            Phase.NOMINAL,
            f'{why}; reference released, detection re-arms when the residual is back '
            f'under the threshold',
        )
        self.armed = False
        self._below_since = None
        self._exceed_since = None
        self._recent.clear()
        alarm_at, self._alarm_at = self._alarm_at, None
        if alarm_at is not None and self.detection_enabled and not self.mission_ended:
            why = f'sequential test alarm at t = {alarm_at:.3f} s during the phase'
            self._detect(t, why, alarm_at)

    def take_w_hat_update(self) -> np.ndarray | None:
        """Return the new W_hat once after each identification (for publishing), else None."""
        if self.w_hat_changed:
            self.w_hat_changed = False
            return self.w_hat.copy()
        return None
