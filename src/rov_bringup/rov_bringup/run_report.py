"""
Evaluation of a graph run: summary.json, the paper's figures 5-10 and Table 2.

Pure functions on a `RunRecord` (arrays gathered by the recorder node or by any other
source); no middleware. AFD phases are reconstructed from the supervisor's per-step
command (FDD_COMMAND_LAYOUT: hold onset = detection, AFD t0 = injection start) and the
isolator's results (ISOLATION_LAYOUT), so the report does not depend on status wording.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field, fields, replace
import json
import math
from pathlib import Path
from typing import Optional

import numpy as np
from rov_control.safe_state import summarise
from rov_msgs_py.codecs import FddCommand, Isolation, Residual

SUMMARY_KEYS = (
    'scenario',
    'sim_time_s',
    'wall_time_s',
    'afd_phases',
    'injected_faults',
    'w_hat_final',
    'w_true_final',
    'tracking_rmse_m',
    'max_tracking_error_m',
)


@dataclass
class Series:
    """A time series: t (n,) and values (n, k)."""

    t: np.ndarray
    v: np.ndarray

    @classmethod
    def from_rows(cls, rows: list, width: int) -> 'Series':
        if not rows:
            return cls(np.zeros(0), np.zeros((0, width)))
        a = np.asarray(rows, dtype=float)
        return cls(a[:, 0].copy(), a[:, 1:].copy())

    def __len__(self) -> int:
        return len(self.t)

    def until(self, t_end: float) -> 'Series':
        """Return the samples at or before t_end."""
        keep = self.t <= t_end
        return Series(self.t[keep], self.v[keep])


@dataclass
class RunRecord:
    """Everything a run's report needs (each Series' first column is time in s)."""

    scenario: str
    wall_time_s: float
    odom: Series  # x, y, psi, x_dot, y_dot, psi_dot (measured)
    reference: Series  # x_ref, y_ref, psi_ref
    thrust: Series  # u1..u4 commanded
    residual: Series  # xi_eq (3), norm, threshold
    command: Series  # hold, afd_active, t0, a, f, duration
    isolation: Series  # afd_t0, decision, r1..r3, thruster, w1..w4, valid
    w_hat: Series  # w1..w4 in force from each FDD command on (stamped by the step it answers)
    truth: Optional[Series] = None  # x1, x2, w (4), d (3), current (2); None without the simulator
    # injected faults (topics.FAULT_EVENTS_LAYOUT): w1..w4, ramp_s, source; None: none recorded
    injections: Optional[Series] = None
    c3: float = float('nan')
    mass_matrix_diag: tuple = (1.0, 1.0, 1.0)
    extra: dict = field(default_factory=dict)

    def until(self, t_end: float) -> 'RunRecord':
        """Return the record of the run up to t_end, s (a run cut at --duration)."""
        cut = {
            f.name: getattr(self, f.name).until(t_end)
            for f in fields(self)
            if isinstance(getattr(self, f.name), Series)
        }
        return replace(self, **cut)


DECISIONS = ('fault', 'disturbance', 'invalid')
"""
An AFD phase's decision in summary.json and Table 2; 'invalid' (with its reason) when it could not
decide.
"""


def afd_phases(rec: RunRecord) -> list[dict]:
    """
    Return the AFD phases of a run, in the summary.json form.

    One phase per hold (detection to release), and one more for each phase that a latched
    sequential-test alarm starts at a release within the hold (the supervisor goes from the
    release into the new hold in one command; rec.extra['phase_detects'], the phases' detection
    times from its statuses, says when): the injections from its detection on are its own.
    An invalid window is repeated by the supervisor
    within the same hold, so a phase may hold several injections (`tries`): its t_start, t_end, r
    and decision are those of the last one. `decision` is 'fault' or 'disturbance' from a valid
    isolation result, and 'invalid' otherwise, with `reason`: the isolator found the window
    invalid, or no result or no injection was recorded for the phase. A hold from the controller's
    safe state on (rec.extra['safe_state']: the supervisor then holds for good) without an
    injection is the end of the mission, summary.json's `safe_state`, not a phase; so is one that
    starts while the operator paused the mission (rec.extra['pauses']: (t, paused) at each change
    of the supervisor's status).
    """
    phases: list[dict] = []
    cmd = rec.command
    if len(cmd) == 0:
        return phases
    ended = min(
        (d['t'] for d in rec.extra.get('safe_state', []) if d.get('action') in ('hold', 'zero')),
        default=math.inf,
    )
    pauses = rec.extra.get('pauses', [])
    c_hold, c_active = FddCommand.column('hold'), FddCommand.column('afd_active')
    c_t0, c_duration = FddCommand.column('afd_t0_s'), FddCommand.column('afd_duration_s')
    hold = cmd.v[:, c_hold] > 0.5
    onsets = np.flatnonzero(hold & ~np.concatenate(([False], hold[:-1])))
    releases = np.flatnonzero(~hold & np.concatenate(([False], hold[:-1])))
    detects = rec.extra.get('phase_detects') or []
    for i in onsets:
        t_detect = float(cmd.t[i])
        later = releases[releases > i]
        stop = int(later[0]) if len(later) else len(cmd)
        active = [j for j in range(i, stop) if cmd.v[j, c_active] > 0.5]
        if not active and (t_detect >= ended - 1e-9 or _paused_at(pauses, t_detect)):
            continue  # the supervisor's hold at the end of the mission (safe state), or a pause
        starts: list[tuple[float, float]] = []
        for j in active:
            if not starts or not math.isclose(cmd.v[j, c_t0], starts[-1][0], abs_tol=1e-6):
                starts.append((float(cmd.v[j, c_t0]), float(cmd.v[j, c_duration])))
        t_stop = float(cmd.t[stop]) if stop < len(cmd) else math.inf
        # a phase a latched sequential-test alarm started within this hold (its status says when)
        inner = [t for t in detects if t_detect + 1e-6 < t < t_stop]
        for k, t_phase in enumerate([t_detect, *inner]):
            t_next = inner[k] if k < len(inner) else math.inf
            mine = [st for st in starts if t_phase - 1e-6 <= st[0] < t_next] if inner else starts
            phases.append(_phase_entry(rec, t_phase, mine))
    return phases


def _phase_entry(rec: RunRecord, t_detect: float, starts: list[tuple[float, float]]) -> dict:
    """Return one summary.json phase: detected at t_detect (s), its injections (t0, duration)."""
    t_start, duration = starts[-1] if starts else (None, None)
    result, t_result = _isolation_for(rec, t_start), t_detect
    if result is not None:
        t_result = result.stamp
    valid = result is not None and result.valid
    if t_start is None:
        reason = 'no AFD injection recorded for this detection'
    elif result is None:
        reason = f'no isolation result recorded for the injection from t0 = {t_start:.3f} s'
    elif not valid:
        reason = (
            'the isolator found the window invalid (too few samples or a gap without samples; '
            'its log has the numbers)'
        )
    else:
        reason = ''
    return {
        't_detect': t_detect,
        't_start': t_start,
        't_end': (t_start + duration) if t_start is not None and duration is not None else None,
        'decision': result.decision if result is not None and valid else 'invalid',
        'r': None if result is None else list(result.r),
        'isolated_thruster': result.isolated_thruster if result is not None else None,
        'w_hat': _w_hat_after(rec, t_result),
        'reason': reason,
        'tries': max(len(starts), 1),
    }


def _isolation_for(rec: RunRecord, t_start: float | None) -> Isolation | None:
    """Return the first isolation result recorded for the injection from t_start (s), if any."""
    if t_start is None or not len(rec.isolation):
        return None
    t0 = rec.isolation.v[:, Isolation.column('afd_t0_s')]
    match = np.flatnonzero(np.isclose(t0, t_start, atol=1e-6))
    if not len(match):
        return None
    k = int(match[0])
    return Isolation.from_series_row(float(rec.isolation.t[k]), rec.isolation.v[k])


def _paused_at(pauses: list[tuple[float, bool]], t: float) -> bool:
    """Return whether the last change of `paused` at or before t (s) paused the mission."""
    state = False
    for t_change, paused in pauses:
        if t_change > t + 1e-9:
            break
        state = paused
    return state


FAULT_SOURCES = {
    0: 'scenario',
    1: 'parameter',
    2: 'sitl_engine_fail',
    3: 'sitl_engine_mul',
    4: 'sitl_emulate',
    5: 'sitl_shove',
}
"""FAULT_EVENTS_LAYOUT source codes (rov_scenario.fault_injection, rov_driver.sitl_events: 2..5,
events applied to ArduSub SITL) and their summary.json names."""


def injected_faults(rec: RunRecord) -> list[dict]:
    """
    Return the run's injected faults, in the summary.json form, in time order.

    One per event recorded on /rov/faults/injected (published by the simulator or the fault
    emulator as each fault takes effect): t (s, on the run's time), w (4), ramp_s (0 = abrupt),
    source: 'scenario' (w: the scenario's W once the fault is complete) or 'parameter' (w: the
    thruster_efficiency set; the simulator's W is the scenario's times it). An event received
    twice (a late joiner's transient-local history) is listed once.
    """
    s = rec.injections
    if s is None or len(s) == 0:
        return []
    unique = dict.fromkeys((float(t), *map(float, v)) for t, v in zip(s.t, s.v))
    rows = sorted(unique, key=lambda r: r[0])  # stable: events of one time in arrival order
    return [
        {
            't': t,
            'w': [w1, w2, w3, w4],
            'ramp_s': ramp,
            'source': FAULT_SOURCES.get(int(round(source)), f'unknown ({source:g})'),
        }
        for t, w1, w2, w3, w4, ramp, source in rows
    ]


def _w_hat_after(rec: RunRecord, t: float) -> list[float]:
    """Return the W_hat in force just after time t (the last published at or before t + 1 s)."""
    w = rec.w_hat
    if len(w) == 0:
        return [1.0, 1.0, 1.0, 1.0]
    idx = np.flatnonzero(w.t <= t + 1.0)
    row = w.v[idx[-1]] if len(idx) else w.v[0]
    return [float(x) for x in row]


def tracking_error(rec: RunRecord) -> Series:
    """
    Return the position error norm between the vehicle and the reference per time stamp.

    Position error norm between the vehicle (true state if known, else odometry) and the reference,
    one sample per time stamp: in lockstep the simulator re-publishes step 0 until the controller
    answers, and how often it does depends on start-up timing, not on the run.
    """
    src = rec.truth if rec.truth is not None and len(rec.truth) else rec.odom
    if len(src) == 0 or len(rec.reference) == 0:
        return Series(np.zeros(0), np.zeros((0, 3)))
    t, first = np.unique(src.t, return_index=True)
    v = src.v[first]
    ref_x = np.interp(t, rec.reference.t, rec.reference.v[:, 0])
    ref_y = np.interp(t, rec.reference.t, rec.reference.v[:, 1])
    ref_psi = np.interp(t, rec.reference.t, np.unwrap(rec.reference.v[:, 2]))
    ex, ey = v[:, 0] - ref_x, v[:, 1] - ref_y
    epsi = np.angle(np.exp(1j * (v[:, 2] - ref_psi)))
    return Series(t, np.column_stack([ex, ey, epsi]))


def build_summary(rec: RunRecord) -> dict:
    """
    summary.json: SUMMARY_KEYS, then `safe_state`, `sequential` and `plant_error` when they apply.

    `safe_state` if the mission ended in one; `plant_error` (the plant's factors) only with
    run_graph --plant-error; `sequential` (max_statistic_ns: the CUSUM's peak where an alarm
    counts, N s) only with sequential.test cusum. rec.extra['safe_state']: the controller's
    decisions (rov_control.safe_state.summarise).
    """
    err = tracking_error(rec)
    pos = np.hypot(err.v[:, 0], err.v[:, 1]) if len(err) else np.zeros(0)
    sim_t = float(max((s.t[-1] for s in (rec.odom, rec.thrust) if len(s)), default=0.0))
    w_true = None
    if rec.truth is not None and len(rec.truth):
        w_true = [float(x) for x in rec.truth.v[-1, 6:10]]
    summary = {
        'scenario': rec.scenario,
        'sim_time_s': sim_t,
        'wall_time_s': float(rec.wall_time_s),
        'afd_phases': afd_phases(rec),
        'injected_faults': injected_faults(rec),
        'w_hat_final': [float(x) for x in (rec.w_hat.v[-1] if len(rec.w_hat) else np.ones(4))],
        'w_true_final': w_true,
        'tracking_rmse_m': float(math.sqrt(np.mean(pos**2))) if len(pos) else None,
        'max_tracking_error_m': float(np.max(pos)) if len(pos) else None,
    }
    assert tuple(summary) == SUMMARY_KEYS
    safe = summarise(rec.extra.get('safe_state', []))
    if safe is not None:
        summary['safe_state'] = safe
    if rec.extra.get('sequential_peak_ns') is not None:  # only with sequential.test cusum, as the
        summary['sequential'] = {'max_statistic_ns': rec.extra['sequential_peak_ns']}  # loop's
    if rec.extra.get('plant_error'):  # only with run_graph --plant-error, as the closed loop's
        summary['plant_error'] = rec.extra['plant_error']
    return summary


def write_summary(rec: RunRecord, out: Path) -> dict:
    summary = build_summary(rec)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'summary.json').write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def write_timeseries(rec: RunRecord, out: Path) -> None:
    """timeseries.npz: the tracking error (t, e_x, e_y, e_psi) for post-run analysis."""
    err = tracking_error(rec)
    np.savez_compressed(out / 'timeseries.npz', tracking_t=err.t, tracking_error=err.v)


def write_table2(summary: dict, c3: float, out: Path) -> None:
    """Table 2 of the paper: r at f for each AFD phase, values above c3 marked."""
    rows = [(i + 1, p) for i, p in enumerate(summary['afd_phases'])]
    # r of an invalid phase is not a measurement of (15): shown, never marked above c3
    with open(out / 'table2.csv', 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                'phase',
                't_start_s',
                'decision',
                'r1',
                'r2',
                'r3',
                'r1_above_c3',
                'r2_above_c3',
                'r3_above_c3',
                'isolated_thruster',
                'reason',
            ]
        )
        for i, p in rows:
            r = p['r'] or [float('nan')] * 3
            decided = p['decision'] != 'invalid'
            w.writerow(
                [
                    i,
                    p['t_start'],
                    p['decision'],
                    *r,
                    *[int(decided and x > c3) for x in r],
                    p['isolated_thruster'] or '',
                    p.get('reason', ''),
                ]
            )
    lines = [
        f'# Table 2: DFT of r at f (c3 = {c3:g}; **bold** = above c3)',
        '',
        '| phase | t_start (s) | r1 | r2 | r3 | decision | isolated thruster |',
        '|---|---|---|---|---|---|---|',
    ]
    for i, p in rows:
        r = p['r'] or [float('nan')] * 3
        decided = p['decision'] != 'invalid'
        cells = [f'**{x:.4e}**' if decided and x > c3 else f'{x:.4e}' for x in r]
        t_start = '-' if p['t_start'] is None else f'{p["t_start"]:.2f}'
        decision = (
            p['decision'] if decided else f'invalid: {p.get("reason") or "no reason recorded"}'
        )
        lines.append(
            f'| {i} | {t_start} | {" | ".join(cells)} | {decision} | '
            f'{p["isolated_thruster"] or "-"} |'
        )
    (out / 'table2.md').write_text('\n'.join(lines) + '\n')


def health_changes(summary: dict) -> list[dict]:
    """
    Return the W_hat changes of a run from its summary: the faults the capability figure shows.

    One entry per AFD phase whose W_hat differs from the one before it (the healthy vehicle
    first), and one for w_hat_final if it differs from the last phase's: `t` (the end of the
    phase's injection, its detection without one; None for the final W_hat), `label`, `before`
    and `after` (4 each).
    """
    changes = []
    w = [1.0, 1.0, 1.0, 1.0]
    for i, p in enumerate(summary['afd_phases']):
        after = [float(x) for x in p['w_hat']]
        if after != w:
            t = p['t_end'] if p['t_end'] is not None else p['t_detect']
            thruster = p['isolated_thruster']
            what = f'thruster {thruster}' if thruster else p['decision']
            changes.append(
                {
                    't': t,
                    'label': f'phase {i + 1} ({what}), t = {t:.1f} s',
                    'before': w,
                    'after': after,
                }
            )
            w = after
    final = [float(x) for x in summary['w_hat_final']]
    if final != w:
        changes.append({'t': None, 'label': 'final W_hat', 'before': w, 'after': final})
    return changes


def write_capability_figure(summary: dict, out: Path, geometry=None) -> Path:
    """
    Write fig11_capability_xy.png: the (X, Y) slice at N = 0 of the attainable set per fault.

    One panel per W_hat change (`health_changes`; the healthy set alone if there is none), the
    set before the change dashed and after it filled (rov_control.capability, body frame, kN), the
    per-axis ratios to the healthy vehicle in the legend. geometry: a rov_model ThrusterGeometry
    (B_alpha, u_max); None: the bundled vehicle.yaml's, which run_graph's runs use.
    """
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from ros_param_file import params_for_node
    import rov_control
    from rov_control.capability import AttainableSet
    from rov_model.model import ThrusterGeometry

    if geometry is None:
        geometry = ThrusterGeometry.from_yaml()
    limits = geometry.bounds
    controller = Path(rov_control.__file__).with_name('config') / 'controller.yaml'
    tol = float(params_for_node(controller)['capability.rank_tolerance'])
    healthy = AttainableSet(geometry.matrix, (1.0,) * 4, limits, tol)
    changes = health_changes(summary) or [
        {'label': 'no fault identified', 'before': [1.0] * 4, 'after': [1.0] * 4}
    ]
    fig, axs = plt.subplots(
        1, len(changes), figsize=(4.2 * len(changes), 5.0), squeeze=False, sharex=True, sharey=True
    )
    for ax, change in zip(axs[0], changes):
        for key, style in (('before', {'ls': '--', 'color': '0.4'}), ('after', {'color': 'C3'})):
            a = AttainableSet(geometry.matrix, change[key], limits, tol)
            poly = a.slice_xy() / 1e3
            ratio = a.axis_limits()[:2] / healthy.axis_limits()[:2]
            text = ', '.join(f'{v:.2f}' for v in change[key])
            label = f'{key}: w = [{text}], X, Y to {100.0 * ratio.min():.0f} %'
            closed = np.vstack([poly, poly[:1]])
            ax.plot(closed[:, 0], closed[:, 1], label=label, **style)
            if key == 'after' and len(poly) >= 3:
                ax.fill(poly[:, 0], poly[:, 1], color='C3', alpha=0.15)
        ax.set_xlabel('X (kN)'), ax.set_ylabel('Y (kN)'), ax.set_aspect('equal', adjustable='box')
        ax.set_title(change['label'], fontsize=9)
        ax.legend(fontsize=7, loc='upper center', bbox_to_anchor=(0.5, -0.14))
        ax.grid(True, lw=0.3)
    fig.suptitle('Attainable body force at N = 0 before and after each fault', fontsize=10)
    fig.tight_layout()
    path = out / 'fig11_capability_xy.png'
    fig.savefig(path, dpi=110, bbox_inches='tight')  # the legends below the panels
    plt.close(fig)
    return path


class _Figures:
    """The figures of one run: where they go, the AFD starts they mark, the vehicle's samples."""

    def __init__(self, plt, rec: RunRecord, summary: dict, out: Path) -> None:
        self.plt, self.rec, self.out = plt, rec, out
        self.files: list[Path] = []
        self.starts = [p['t_start'] for p in summary['afd_phases'] if p['t_start'] is not None]
        self.vehicle = rec.truth if rec.truth is not None and len(rec.truth) else rec.odom

    def mark(self, ax) -> None:
        for t in self.starts:
            ax.axvline(t, color='k', ls='-.', lw=0.8)

    def save(self, fig, name: str) -> None:
        path = self.out / name
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        self.plt.close(fig)
        self.files.append(path)

    def trajectory(self) -> None:
        """Draw Fig. 5: the reference trajectory and the ROV position."""
        rec, vehicle, plt = self.rec, self.vehicle, self.plt
        fig, ax = plt.subplots(figsize=(6, 5))
        ax.plot(rec.reference.v[:, 0], rec.reference.v[:, 1], 'r:', label='reference')
        ax.plot(vehicle.v[:, 0], vehicle.v[:, 1], 'k-', lw=1, label='ROV')
        if len(vehicle):
            ax.plot(vehicle.v[0, 0], vehicle.v[0, 1], 'ko', mfc='none')
        ax.set_xlabel('x (m)'), ax.set_ylabel('y (m)'), ax.axis('equal'), ax.legend()
        ax.set_title('Fig. 5: reference trajectory and ROV position')
        self.save(fig, 'fig5_trajectory.png')

    def residual(self) -> None:
        """Draw Fig. 6: the detection residual, its threshold, the fault estimate."""
        rec, plt = self.rec, self.plt
        fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        norm, threshold = Residual.column('norm_Xi_xi_eq'), Residual.column('threshold')
        v = rec.residual.v
        axs[0].plot(rec.residual.t, v[:, norm], 'k', lw=0.8, label=r'$\|\Xi\xi_{eq}\|$')
        axs[0].plot(rec.residual.t, v[:, threshold], 'b', lw=0.8, label='threshold (10)')
        axs[0].set_ylabel('N'), axs[0].legend(), self.mark(axs[0])
        m = np.asarray(rec.mass_matrix_diag)
        for k, (c, lab) in enumerate(zip('kbr', ('$T_x$ (N)', '$T_y$ (N)', '$M_z$ (N m)'))):
            axs[1].plot(rec.residual.t, rec.residual.v[:, k] * m[k], c, lw=0.8, label=lab)
        axs[1].set_ylabel(r'$\Xi\xi_{eq}$'), axs[1].set_xlabel('t (s)'), axs[1].legend()
        self.mark(axs[1])
        axs[0].set_title('Fig. 6: detection residual and adaptive threshold; fault estimation')
        self.save(fig, 'fig6_residual.png')

    def thrusters(self) -> None:
        """Draw Fig. 7: the control inputs."""
        rec, plt = self.rec, self.plt
        fig, ax = plt.subplots(figsize=(8, 4))
        for k in range(4):
            ax.plot(rec.thrust.t, rec.thrust.v[:, k], lw=0.7, label=f'$u_{k + 1}$')
        ax.set_xlabel('t (s)'), ax.set_ylabel('N'), ax.legend(ncol=4), self.mark(ax)
        ax.set_title('Fig. 7: control inputs')
        self.save(fig, 'fig7_thrusters.png')

    def references(self) -> None:
        """Draw Fig. 8: the reference (with the FDD stops) and the ROV state."""
        rec, vehicle, plt = self.rec, self.vehicle, self.plt
        fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for k, lab in enumerate(('x (m)', 'y (m)', r'$\psi$ (rad)')):
            ref = np.unwrap(rec.reference.v[:, k]) if k == 2 else rec.reference.v[:, k]
            st = np.unwrap(vehicle.v[:, k]) if k == 2 else vehicle.v[:, k]
            axs[k].plot(rec.reference.t, ref, 'r:', label='reference')
            axs[k].plot(vehicle.t, st, 'k', lw=0.8, label='state')
            axs[k].set_ylabel(lab), self.mark(axs[k])
        axs[0].legend(), axs[2].set_xlabel('t (s)')
        axs[0].set_title('Fig. 8: actual reference (with FDD stops) and ROV state')
        self.save(fig, 'fig8_references.png')

    def tracking_errors(self) -> None:
        """Draw Fig. 9: the tracking errors."""
        rec, plt = self.rec, self.plt
        err = tracking_error(rec)
        fig, axs = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
        for k, lab in enumerate(('$e_x$ (m)', '$e_y$ (m)', r'$e_\psi$ (rad)')):
            axs[k].plot(err.t, err.v[:, k], 'k', lw=0.7)
            axs[k].set_ylabel(lab), self.mark(axs[k])
        axs[2].set_xlabel('t (s)'), axs[0].set_title('Fig. 9: tracking errors')
        self.save(fig, 'fig9_tracking_errors.png')

    def health(self) -> None:
        """Draw Fig. 10: the actuator health and its estimate."""
        rec, vehicle, plt = self.rec, self.vehicle, self.plt
        fig, axs = plt.subplots(4, 1, figsize=(8, 7), sharex=True)
        for k in range(4):
            if rec.truth is not None and len(rec.truth):
                axs[k].plot(rec.truth.t, rec.truth.v[:, 6 + k], 'k', lw=1, label='true')
            if len(rec.w_hat):
                t_end = max(vehicle.t[-1] if len(vehicle) else rec.w_hat.t[-1], rec.w_hat.t[-1])
                axs[k].step(
                    np.append(rec.w_hat.t, t_end),
                    np.append(rec.w_hat.v[:, k], rec.w_hat.v[-1, k]),
                    'r--',
                    where='post',
                    label='estimate',
                )
            axs[k].set_ylabel(f'$w_{k + 1}$'), axs[k].set_ylim(-0.05, 1.1), self.mark(axs[k])
        axs[0].legend(), axs[3].set_xlabel('t (s)')
        axs[0].set_title('Fig. 10: actuator health and its estimation')
        self.save(fig, 'fig10_health.png')


def write_figures(
    rec: RunRecord, summary: dict, out: Path, vehicle_file: Optional[str] = None
) -> list[Path]:
    """
    Write the paper's Figs. 5-10 and the capability figure as PNG files; return their paths.

    vehicle_file: the run's vehicle parameter file (its B_alpha and u_max for the capability
    figure); None: the bundled vehicle.yaml.
    """
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figures = _Figures(plt, rec, summary, out)
    for draw in (
        figures.trajectory,
        figures.residual,
        figures.thrusters,
        figures.references,
        figures.tracking_errors,
        figures.health,
    ):
        draw()
    files = figures.files
    from rov_model.model import ThrusterGeometry

    geometry = ThrusterGeometry.from_yaml(vehicle_file) if vehicle_file else None
    files.append(write_capability_figure(summary, out, geometry))
    return files
