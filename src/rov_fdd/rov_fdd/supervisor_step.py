"""
The supervisor node's step: what it decides per residual sample, result, tick or request.

No middleware: `SupervisorStep` holds `rov_fdd.supervisor.Supervisor` and the node-side rules
around it (supervisor_node's docstring): the W_hat restore wait and the residual samples deferred
during it, stamp ordering and resynchronisation (rov_msgs_py.stamp_order), the isolation results
kept until the deciding phase asks for them, the wall-clock watchdogs (isolation result missing,
residual stale), the input problem and its level, the reason of the last transition, each
thruster's state and since when, and the isolator's residual record. What it sends goes to an
`Outbox` at once, in the order the node publishes it; times `now` are the node's wall clock
(time.monotonic, s).
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np
from rov_fdd.residual_record import ResidualRecord
from rov_fdd.supervisor import Phase, Supervisor
from rov_fdd.supervisor_io import (
    ERROR,
    OK,
    Outbox,
    STALE_RESIDUAL,
    status_values,
    StatusReport,
    StepSettings,
    WARN,
)
from rov_msgs_py.codecs import CodecError, FddCommand, Isolation, Residual
from rov_msgs_py.log_throttle import LogThrottle
from rov_msgs_py.stamp_order import NEW, RESYNC, StampOrder


class SupervisorStep:
    """The supervisor node's per-step rules; see the module docstring."""

    def __init__(
        self,
        build: Callable[[], Supervisor],
        settings: StepSettings,
        thruster_state: Callable[[float], str],
        outbox: Outbox,
        now: float,
    ) -> None:
        self._build = build
        self.settings = settings
        self.supervisor = build()
        self.order = StampOrder(settings.stamp_resync_s)
        self.restored_w_hat: np.ndarray | None = None  # the controller's W_hat, if in time
        self.started = False  # start-up command sent (after the W_hat restore wait)
        self._waiting: list[Sequence[float]] = []  # residual samples received before that
        self._start_wall = now
        self._results: dict[float, Isolation] = {}
        self._last_status_t = -math.inf
        self.last_residual_wall: float | None = None
        self._deciding_since: float | None = None
        self._throttle = LogThrottle(settings.log_throttle_s)
        self.level = OK
        self.problem = ''
        self.reason = 'start-up'
        self.commands_sent = 0
        self.out = outbox
        self.record = ResidualRecord(settings.record_samples)
        self._state = thruster_state
        self.thrusters = [thruster_state(w) for w in self.supervisor.w_hat]
        self.thruster_since: list[float | None] = [None] * 4

    # ------------------------------------------------------------------ start-up
    def on_control_w_hat(self, values: Sequence[float], now: float) -> None:
        """Take the controller's W_hat in force (before the start only), then start."""
        if self.started:
            return
        w = np.array(values, dtype=float)
        if w.size != 4:
            self.out.log(
                'error',
                f'malformed W_hat from the controller (Float64MultiArray has {w.size} values, '
                'expected 4): ignored',
            )
            return
        if not (np.all(np.isfinite(w)) and np.all((w >= 0.0) & (w <= 1.0))):
            text = f'W_hat from the controller {w.tolist()} is not 4 values in [0, 1]: ignored'
            self.out.log('error', text)
            return
        self.restored_w_hat = w.copy()
        self.supervisor.w_hat = w.copy()
        self._start("the controller's W_hat in force", now)

    def _start(self, why: str, now: float) -> None:
        """End the W_hat restore wait: W_hat and the start-up command out, the waiting answered."""
        self.started = True
        sup = self.supervisor
        self.out.log('info', f'starting with W_hat = {sup.w_hat.tolist()} ({why})')
        self._thruster_states(sup.w_hat, None)
        self.reason = why
        self.out.diagnostics()
        self.out.w_hat(tuple(sup.w_hat.tolist()))
        self.out.command(sup.startup_command().with_w_hat(sup.w_hat))
        self._status(0.0)
        waiting, self._waiting = self._waiting, []
        for values in waiting:
            self._residual(values, now)

    # ------------------------------------------------------------------ inputs
    def on_residual(self, values: Sequence[float], now: float) -> None:
        """Take one /rov/fdd/residual sample (its Float64MultiArray data) at wall time now."""
        if self.problem == STALE_RESIDUAL and self.last_residual_wall is not None:
            self.out.log(
                'info',
                f'residual back after {now - self.last_residual_wall:.2f} s: detection resumes',
            )
            # no status of its own: the next one says OK (a status that only the wall clock
            # makes would differ from one run of the same scenario to the next)
            self.level, self.problem = OK, ''
        self.last_residual_wall = now
        if not self.started:
            self._waiting.append(values)
            return
        self._residual(values, now)

    def _residual(self, values: Sequence[float], now: float) -> None:
        try:
            res = Residual.from_values(values)
        except CodecError as exc:
            self._log_throttled('residual', now, f'malformed residual ({exc}): sample dropped')
            self.set_problem(WARN, f'malformed residual: {exc}')
            return
        t, valid = res.stamp, res.valid
        order = self.order.check(t)
        if order == RESYNC:
            self._resync(t)
        elif order != NEW:
            return  # a repeated or late sample: answered already (counted in self.order.stale)
        sup = self.supervisor
        if not valid:
            self.set_problem(WARN, f'invalid residual at t = {t:.3f} s: detection suspended')
        elif self.level == WARN and sup.input_ok:
            self.set_problem(OK, '')
        if valid and sup.uses_samples:
            self._check_sample(res, now)
        was_deciding = sup.waiting_for_isolation
        commands = sup.step(t, res.norm, res.threshold, valid, sample=res)
        if sup.waiting_for_isolation and not was_deciding:
            self._deciding_since = now
        commands += self._try_isolation()
        self.flush(commands, t)
        for rows in self.record.add_sample(sup, t, res.xi_eq):
            self.out.record_rows(rows)

    def _check_sample(self, res: Residual, now: float) -> None:
        """Log a valid residual without the heading, thrust or velocity the supervisor uses."""
        sup = self.supervisor
        if sup.sequential is not None and not all(map(math.isfinite, (res.psi, *res.u))):
            what = "heading and thrust u (sequential.test cusum: the detector's too?)"
        elif sup.steady_settle and not all(map(math.isfinite, res.x2)):
            what = 'velocity (afd_timing.settle steady: the settle is settle_s)'
        else:
            return
        self._log_throttled('sample', now, f'residual at t = {res.stamp:.3f} s without its {what}')

    def _resync(self, t: float) -> None:
        """Start the machine again on a new time base (a stamp far behind the newest)."""
        w = self.supervisor.w_hat.copy()
        self.supervisor = self._build()
        self.supervisor.w_hat = w
        self._results.clear()
        self._deciding_since = None
        self.out.log(
            'warn',
            f'residual stamp {t:.3f} s is more than {self.order.resync_s:g} s behind the newest: '
            'a new time base; state machine restarted (nominal, warm-up), W_hat kept',
        )
        self.set_problem(WARN, 'residual stamps jumped back: resynchronised')

    def on_isolation(self, values: Sequence[float], now: float) -> None:
        """Take one /rov/fdd/isolation result (its Float64MultiArray data)."""
        try:
            iso = Isolation.from_values(values)
        except CodecError as exc:
            self._log_throttled('isolation', now, f'malformed isolation result ({exc}): ignored')
            return
        self._results[round(iso.t0, 6)] = iso
        self.flush(self._try_isolation(), None)

    def _try_isolation(self) -> list[FddCommand]:
        sup = self.supervisor
        if not sup.waiting_for_isolation:
            return []
        iso = self._results.pop(round(sup.current_t0, 6), None)
        if iso is None:
            return []
        self._deciding_since = None
        out = sup.on_isolation(
            iso.t0,
            iso.decision,
            list(iso.r),
            iso.isolated_thruster,
            np.array(iso.w_hat),
            iso.valid,
            '' if iso.valid else 'isolator reported invalid samples in the window',
        )
        # a sequential window's undecided check point goes on with the same injection: no problem
        injecting_on = sup.phase is Phase.INJECTING and sup.current_t0 == iso.t0
        if (not iso.valid or iso.decision is None) and not injecting_on:
            self.set_problem(ERROR, f'AFD phase t0 = {iso.t0:.3f} s without a valid decision')
        return out

    def on_tick(self, now: float) -> None:
        """Run the wall-clock watchdogs: restore wait, isolation result missing, no residual."""
        s = self.settings
        if not self.started:
            if now - self._start_wall >= s.w_hat_restore_wall_s:
                self._start(
                    f'no W_hat from the controller within {s.w_hat_restore_wall_s:g} s: the '
                    'initial one',
                    now,
                )
            return
        sup = self.supervisor
        since = self._deciding_since
        if sup.waiting_for_isolation and since is not None:
            if now - since > s.isolation_timeout_wall_s:
                self._abandon_phase()
        last = self.last_residual_wall
        if (
            last is not None
            and now - last > s.stale_timeout_s
            and not sup.waiting_for_isolation
            and self.level != ERROR
        ):
            self._log_throttled(
                'stale', now, f'no residual for {now - last:.2f} s: detection stopped'
            )
            self.set_problem(ERROR, STALE_RESIDUAL)

    def _abandon_phase(self) -> None:
        sup = self.supervisor
        t0 = sup.current_t0
        self.out.log(
            'error',
            f'no isolation result for the phase t0 = {t0:.3f} s within '
            f'{self.settings.isolation_timeout_wall_s:g} s wall: phase abandoned, W_hat unchanged',
        )
        self.set_problem(ERROR, 'isolation result missing: phase abandoned')
        why = 'isolation result timed out (wall clock)'
        self.flush(sup.on_isolation(t0, None, [math.nan] * 3, None, sup.w_hat, False, why), None)

    def _log_throttled(self, key: str, now: float, text: str) -> None:
        """Log an error at most once per log_throttle_s (wall) for each kind `key`."""
        if self._throttle.due(key, now):
            self.out.log('error', text)

    # ------------------------------------------------------------------ outputs
    def set_problem(self, level: int, text: str) -> None:
        """Set the input problem; a change goes out on the status, one of level on /diagnostics."""
        if level != self.level or text != self.problem:
            forced = level != self.level  # /diagnostics at once on a change of level only
            self.level, self.problem = level, text
            self._status(None)
            if forced:
                self.out.diagnostics()

    def flush(self, commands: list[FddCommand], t: float | None) -> None:
        """Send a new W_hat, the commands with the W_hat in force, the events and the status."""
        sup = self.supervisor
        w_new = sup.take_w_hat_update()
        stamp = commands[-1].stamp if commands else t
        if w_new is not None:
            self.out.w_hat(tuple(w_new.tolist()))
            self._thruster_states(w_new, stamp)
        w = tuple(sup.w_hat.tolist())
        for cmd in commands:
            self.out.command(cmd.with_w_hat(w))
            self.commands_sent += 1
        events = sup.drain_events()
        for ev in events:
            self.out.log(ev.level, ev.message)
        if events or (
            stamp is not None and stamp - self._last_status_t >= self.settings.status_period_s
        ):
            self._status(stamp)
        if events:
            self.reason = events[-1].message
            self.out.diagnostics()

    def _thruster_states(self, w_hat: Sequence[float] | np.ndarray, t: float | None) -> None:
        """Note each thruster whose state (healthy, degraded, failed) W_hat changes, at t (s)."""
        for i, w in enumerate(w_hat):
            state = self._state(float(w))
            if state != self.thrusters[i]:
                self.thrusters[i], self.thruster_since[i] = state, t

    def _status(self, t: float | None) -> None:
        if t is not None:
            self._last_status_t = t
        sup = self.supervisor
        self.out.status(
            StatusReport(
                max(t if t is not None else self._last_status_t, 0.0),
                self.level,
                self.problem or f'phase {sup.phase.value}',
                status_values(sup),
            )
        )
