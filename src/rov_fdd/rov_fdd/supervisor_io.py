"""
What goes in and out of the supervisor's step besides the samples; no middleware.

`Outbox` is what the node implements (publish, log, /diagnostics at once); `StatusReport` one
/rov/fdd/status status; `fdd_report` and `thruster_report` the content of the node's /diagnostics
tasks 'fdd' and 'thruster 1'..'thruster 4'; `operator` and `on_safe_state` the mission layer's
requests (the node's services) and the controller's safe state.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Protocol, Sequence, TYPE_CHECKING

from rov_fdd.supervisor import Supervisor
from rov_msgs_py.codecs import FddCommand

if TYPE_CHECKING:
    from rov_fdd.supervisor_step import SupervisorStep

OK, WARN, ERROR = 0, 1, 2
"""Levels of a problem, as diagnostic_msgs/DiagnosticStatus numbers them."""
STALE_RESIDUAL = 'stale residual: detection stopped'
"""The problem (ERROR) while no residual has come for stale_timeout_s of wall time; it clears
with the next residual."""


@dataclass(frozen=True)
class StatusReport:
    """One /rov/fdd/status status: residual stamp (s), level, message and its values."""

    stamp: float
    level: int
    message: str
    values: dict[str, str]


class Outbox(Protocol):
    """Where the step sends what the node publishes (each call at once, in order)."""

    def command(self, cmd: FddCommand) -> None: ...

    def w_hat(self, w_hat: tuple[float, ...]) -> None: ...

    def status(self, report: StatusReport) -> None: ...

    def record_rows(self, rows: list) -> None: ...

    def diagnostics(self) -> None: ...

    def log(self, level: str, text: str) -> None: ...


@dataclass(frozen=True)
class StepSettings:
    """The node parameters the step uses (wall s, residual s)."""

    w_hat_restore_wall_s: float
    stale_timeout_s: float
    log_throttle_s: float
    status_period_s: float
    isolation_timeout_wall_s: float
    stamp_resync_s: float
    record_samples: int


def status_values(sup: Supervisor) -> dict[str, str]:
    """Return the values of a /rov/fdd/status status (the recorder's phase log reads them)."""
    r = sup.last_r
    values = {
        'phase': sup.phase.value,
        'decision': str(sup.last_decision),
        'r1': f'{r[0]:.6e}',
        'r2': f'{r[1]:.6e}',
        'r3': f'{r[2]:.6e}',
        # 1..4, or 'none' when the last decision isolated no thruster (or none was made)
        'isolated_thruster': str(sup.last_isolated) if sup.last_isolated else 'none',
        'w_hat': ','.join(f'{v:.4f}' for v in sup.w_hat),
        'detection_armed': str(sup.armed),
        'afd_phases': str(len(sup.phases)),
        'input_ok': str(sup.input_ok),
        # the operator's pause (or the safe state's hold for good): a hold that is no phase
        'paused': str(sup.paused),
    }
    if sup.sequential is not None:  # sequential.test cusum: the peak where an alarm counts, N s
        values['sequential_peak_ns'] = repr(float(sup.sequential.peak))
        # the newest phase's detection time (s): a latched alarm starts a phase at a release,
        # within the hold, which the command stream does not show (rov_bringup.run_report)
        if sup.phases:
            values['phase_t_detect'] = repr(float(sup.phases[-1].t_detect))
    return values


Report = tuple[int, str, list[tuple[str, object]]]
"""A /diagnostics status: level, message, its (key, value) pairs."""


def fdd_report(step: SupervisorStep, input_stale: bool) -> Report:
    """Return the 'fdd' status: phase, its reason, the problem, the last decision, W_hat."""
    sup = step.supervisor
    if input_stale and step.started and step.level == OK:
        level, message = WARN, f'phase {sup.phase.value}: no residual'
    else:
        level, message = step.level, step.problem or f'phase {sup.phase.value}: {step.reason}'
    items: list[tuple[str, object]] = [
        ('phase', sup.phase.value),
        ('reason', step.reason),
        ('problem', step.problem or 'none'),
        ('decision', str(sup.last_decision)),
        ('isolated thruster', sup.last_isolated or 'none'),
        ('r', ', '.join(f'{v:.4e}' for v in sup.last_r)),
        ('w_hat', ', '.join(f'{v:.4f}' for v in sup.w_hat)),
        ('detection armed', sup.armed),
        ('afd phases', len(sup.phases)),
        ('input ok', sup.input_ok),
        ('started', step.started),
        ('mission ended', sup.mission_ended or 'no'),
    ]
    if sup.sequential is not None:  # sequential.test cusum: max_i C_i now and its peak
        items.append(('sequential statistic (N s)', f'{sup.sequential.statistic:.1f}'))
        items.append(('sequential peak (N s)', f'{sup.sequential.peak:.1f}'))
    return level, message, items


def thruster_report(step: SupervisorStep, i: int) -> tuple[str, str, list[tuple[str, object]]]:
    """Return thruster i's status (0-based): its state (healthy, ...), message and values."""
    w = float(step.supervisor.w_hat[i])
    state, since = step.thrusters[i], step.thruster_since[i]
    items: list[tuple[str, object]] = [
        ('w_hat', f'{w:.4f}'),
        ('state', state),
        ('since (s)', 'start-up' if since is None else f'{since:.3f}'),
    ]
    return state, f'{state}, w_hat {w:.3f}', items


def operator(
    step: SupervisorStep, name: str, request: str, paused: bool = False
) -> tuple[bool, str]:
    """
    Answer a mission-layer request (RUN_DIAGNOSIS, RESET_W_HAT, PAUSE_MISSION).

    `request` is 'diagnosis', 'reset' or 'pause' (`paused`: pause or release). Return
    (success, message); the call is logged, a refusal with its reason.
    """
    t = step.order.newest if math.isfinite(step.order.newest) else None
    sup = step.supervisor
    if request == 'diagnosis':
        refusal = 'no residual yet' if t is None else sup.operator_afd(t)
        done = (
            f'AFD phase from the next residual sample after t = {t}; its decision on '
            '/diagnostics (rov_fdd_supervisor: fdd) and /rov/fdd/isolation'
        )
    elif request == 'reset':
        refusal, done = sup.reset_w_hat(t if t is not None else 0.0), 'W_hat = [1, 1, 1, 1]'
    elif sup.mission_ended:
        refusal, done = f'the mission ended in the safe state ({sup.mission_ended})', ''
    else:
        refusal, done = '', sup.pause(t if t is not None else 0.0, paused)
    message = done if not refusal else f'refused: {refusal}'
    step.out.log('warn' if refusal else 'info', f'{name}: {message}')
    step.flush([], None)  # the supervisor's events and a changed W_hat go out now
    return not refusal, message

def on_safe_state(step: SupervisorStep, statuses: Sequence[dict[str, str]]) -> None:
    """Take the controller's safe state (its statuses' values): the mission ends for good."""
    for values in statuses:
        if values.get('action') not in ('hold', 'zero'):
            continue  # policy 'continue': reported, the mission goes on
        try:
            t = float(values['t'])
        except (KeyError, ValueError):
            t = step.order.newest
        step.supervisor.end_mission(t, f"{values['action']}: {values.get('reason', '')}")
        step.reason = f'mission ended by the safe state ({values["action"]})'
        step.flush([], None)
        step.out.diagnostics()
