"""
Scoring a campaign run's decisions against its truth (the scenario's `faults`).

Matching AFD phases to faults, per run, phases in time order:

* a fault is *pending* from its onset `t` (a ramp: its start) until a phase isolates it;
* a thruster is *misestimated* when one of its faults was isolated but the W_hat in force before
  the phase is off its true w by more than scoring.w_tolerance (an identification during a ramp, or
  of a fault that began inside the injection): naming it again is a correction, not a false alarm;
* a phase's truth is **fault** when a fault is pending or a thruster misestimated at the end of its
  injection (`t_end`; a phase cut off by the end of the run: the end of the run), otherwise **no
  fault**;
* a thruster is *known faulty* when one of its faults was isolated and is still there (w < 1);
  a phase that names it again (say, triggered by the end of a current change, r just over c3 from
  a W_hat off by 0.015) refines its W_hat: it names a fault that is there, not a healthy thruster.
  Its truth is **fault**, its decision right thruster, and the run counts it in `refinements`
  (issue 15's runs 128, 417, 525, 764 and 777 had been scored 'a fault without one' for this);
* its decision is **right thruster** (a 'fault' decision naming a pending fault's thruster: that
  fault is isolated and stops pending; or naming a misestimated or known faulty thruster),
  **wrong thruster**
  (naming another one), **disturbance**, or **invalid** (no decision: the isolation could not
  decide, timed out, or the run ended first); the identification estimates all four healths, so a
  'fault' phase also isolates another pending fault when its new W_hat moves that thruster's
  estimate to within w_tolerance of the truth;
* a fault that no phase ever covered is one more **fault / not detected** entry; a run without any
  fault and without any AFD phase is one **no fault / not detected** entry (the quiet, correct
  case).

The confusion matrix counts these entries: rows truth (fault, no fault), columns decision.

A run is **correct** when, by its end:

* fault categories (single, incipient, failure, two_faults, three_faults, fault_in_disturbance,
  fault_in_afd, fault_in_rearm): every fault was isolated to its thruster, no phase named a wrong
  thruster or decided 'fault' without a pending fault, and |w_hat_i - w_i| <= scoring.w_tolerance
  on all four thrusters; a failed thruster (w = 0) needs w_hat_i <= scoring.failure_w_hat_max (the
  identification's w_min clamp of 0.05 is a 95 % loss, not a reported failure);
* no-fault categories (fault_free, current, disturbance, sensor_timing): no 'fault' decision at all
  (an AFD phase deciding 'disturbance' or invalid is fine) and |w_hat_i - 1| <= w_tolerance.

A run that raised or whose result lacks the final W_hat is **invalid**: it counts in no rate.
Delays, per isolated fault: detection = t_detect - t (only for a phase detected after the onset:
a fault during an AFD phase is not "detected"), diagnosis = t_end of the isolating phase - t.
"""

from __future__ import annotations

import math

import numpy as np
from rov_eval.distribution import FAULT_CATEGORIES, MODEL_ERROR

TRUTH = ('fault', 'no fault')
DECISIONS = ('right thruster', 'wrong thruster', 'disturbance', 'invalid', 'not detected')


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def health_at(faults: list[dict], t: float) -> list[float]:
    """
    Return the true diag(W) at time t from the (time-sorted) fault list.

    As rov_scenario.scenario computes it.
    """
    w = [1.0] * 4
    for f in faults:
        i = f['thruster'] - 1
        if t < f['t'] - 1e-9:
            continue
        if f['kind'] == 'ramp' and t < f['t_end'] - 1e-9:
            w[i] = w[i] + (f['w'] - w[i]) * (t - f['t']) / (f['t_end'] - f['t'])
        else:
            w[i] = f['w']
    return w


def score_run(
    spec: dict, result: dict, fault_free: dict | None, w_tolerance: float, failure_w_hat_max: float
) -> dict:
    """
    One run's score (JSON-ready).

    `result` is closed_loop.run's summary (or summary.json), or {'error': message};
    `fault_free` the same for its fault-free twin (None: not run).
    """
    doc = spec['scenario']
    sim_end = float(doc['duration_s'])
    faults = _true_faults(doc, sim_end)
    out = {
        'id': spec['id'],
        'category': spec['category'],
        'seed': spec['seed'],
        'sim_time_s': sim_end,
        'correct': None,
        'reason': '',
        'entries': [],
        'faults': [],
        'false_fault_decisions': 0,
        'refinements': 0,
        'phases': 0,
        'tracking_rmse_m': None,
        'fault_free_rmse_m': None,
        'rmse_excess_m': None,
    }
    if (
        'error' in result
        or result.get('w_hat_final') is None
        or result.get('w_true_final') is None
    ):
        out['reason'] = 'invalid run: ' + str(
            result.get('error', 'no final W_hat or W in the result')
        )
        return out
    out['sim_time_s'] = float(result.get('sim_time_s', sim_end))
    phases = result.get('afd_phases', [])
    out['phases'] = len(phases)
    pending = [dict(f, covered=False, isolated_by=None) for f in faults]
    problems: list[str] = []
    _score_phases(phases, faults, pending, out, problems, w_tolerance)
    w_hat = [float(x) for x in result['w_hat_final']]
    w_true = [float(x) for x in result['w_true_final']]
    _score_faults(pending, phases, result, w_hat, w_true, out, problems)
    if not faults and not phases:
        out['entries'].append(['no fault', 'not detected'])
    problems += _final_health_problems(faults, w_hat, w_true, w_tolerance, failure_w_hat_max)
    if spec['category'] not in FAULT_CATEGORIES and any(
        ph.get('decision') == 'fault' for ph in phases
    ):
        problems.append('a fault decision on a run without a fault')
    out['correct'] = not problems
    out['reason'] = '; '.join(dict.fromkeys(problems))
    rmse = result.get('tracking_rmse_m')
    out['tracking_rmse_m'] = rmse if _finite(rmse) else None
    if (
        fault_free is not None
        and 'error' not in fault_free
        and _finite(fault_free.get('tracking_rmse_m'))
    ):
        out['fault_free_rmse_m'] = float(fault_free['tracking_rmse_m'])
        if out['tracking_rmse_m'] is not None:
            out['rmse_excess_m'] = out['tracking_rmse_m'] - out['fault_free_rmse_m']
    return out


def _true_faults(doc: dict, sim_end: float) -> list[dict]:
    """Return the scenario's faults that begin before its end, in time order."""
    return sorted(
        (
            {
                'thruster': int(f['thruster']),
                't': float(f['t']),
                'kind': f['kind'],
                'w': 0.0 if f['kind'] == 'failure' else float(f['w']),
                't_end': f.get('t_end'),
            }
            for f in doc.get('faults', [])
            if float(f['t']) < sim_end
        ),
        key=lambda f: f['t'],
    )


def _score_phases(
    phases: list, faults: list, pending: list, out: dict, problems: list, w_tolerance: float
) -> None:
    """Score each AFD phase in time order (an entry each); mark the faults it isolates."""
    w_hat_before = [1.0] * 4
    for k, ph in enumerate(phases):
        t_end = ph.get('t_end')
        t_ref = float(t_end) if _finite(t_end) else out['sim_time_s']
        present = [f for f in pending if f['isolated_by'] is None and f['t'] <= t_ref + 1e-9]
        for f in present:
            f['covered'] = True
        w_now = health_at(faults, t_ref)
        misestimated = {
            f['thruster']
            for f in pending
            if f['isolated_by'] is not None
            and abs(w_hat_before[f['thruster'] - 1] - w_now[f['thruster'] - 1]) > w_tolerance
        }
        # a thruster isolated before whose fault is still there (w < 1): a phase that names it
        # again refines its W_hat; it names a fault that is there, not a healthy thruster
        known = {
            f['thruster']
            for f in pending
            if f['isolated_by'] is not None and w_now[f['thruster'] - 1] < 1.0
        }
        column, refinement = _phase_column(k, ph, present, misestimated, known, out, problems)
        truth = 'fault' if present or misestimated or refinement else 'no fault'
        out['entries'].append([truth, column])
        if isinstance(ph.get('w_hat'), list) and len(ph['w_hat']) == 4:
            w_new = [float(x) for x in ph['w_hat']]
            if ph.get('decision') == 'fault':
                for f in present:
                    i = f['thruster'] - 1
                    if (
                        f['isolated_by'] is None
                        and abs(w_new[i] - w_hat_before[i]) > 1e-9
                        and abs(w_new[i] - w_now[i]) <= w_tolerance
                    ):
                        f['isolated_by'] = k
            w_hat_before = w_new


def _phase_column(
    k: int, ph: dict, present: list, misestimated: set, known: set, out: dict, problems: list
) -> tuple[str, bool]:
    """Return the decision column of phase k and whether it refines a known fault's W_hat."""
    decision, thruster = ph.get('decision'), ph.get('isolated_thruster')
    refinement = False
    if decision == 'fault' and thruster is not None:
        match = next((f for f in present if f['thruster'] == thruster), None)
        if match is not None:
            match['isolated_by'] = k
            column = 'right thruster'
        elif thruster in misestimated:
            column = 'right thruster'
        elif thruster in known:
            column, refinement = 'right thruster', True
            out['refinements'] += 1
        else:
            column = 'wrong thruster'
            if present or misestimated:
                on = sorted({f['thruster'] for f in present} | misestimated)
                problems.append(
                    f'phase {k + 1} isolated thruster {thruster}, the fault is on '
                    f'{" or ".join(map(str, on))}'
                )
            else:
                out['false_fault_decisions'] += 1
                problems.append(
                    f'phase {k + 1} (t_detect {ph["t_detect"]:.1f} s) decided a fault on '
                    'thruster '
                    f'{thruster} without one'
                )
    elif decision == 'disturbance':
        column = 'disturbance'
    else:
        column = 'invalid'
        if (
            decision == 'fault'
        ):  # a fault decision the identification could not turn into a W_hat
            if not present and not misestimated:
                out['false_fault_decisions'] += 1
                problems.append(f'phase {k + 1} decided a fault without one (not identified)')
    return column, refinement


def _score_faults(
    pending: list,
    phases: list,
    result: dict,
    w_hat: list,
    w_true: list,
    out: dict,
    problems: list,
) -> None:
    """One record per fault: isolated or not, its W_hat error, its delays and its bound."""
    bounds = (
        {
            (int(b['thruster']), round(float(b['t']), 9)): b['bound_s']
            for b in result['detection_bounds']
        }
        if isinstance(result.get('detection_bounds'), list)
        else None  # not computed (a graph run)
    )
    for f in pending:
        i = f['thruster'] - 1
        rec = {
            'thruster': f['thruster'],
            't': f['t'],
            'kind': f['kind'],
            'w': f['w'],
            'w_hat_final': w_hat[i],
            'abs_w_error': abs(w_hat[i] - w_true[i]),
            'isolated': f['isolated_by'] is not None,
            'detection_delay_s': None,
            'diagnosis_delay_s': None,
        }
        if bounds is not None:  # rov_eval.detection_bound; None: never over (10) in the run
            rec['detection_bound_s'] = bounds.get((f['thruster'], round(f['t'], 9)))
        if f['isolated_by'] is not None:
            ph = phases[f['isolated_by']]
            if ph['t_detect'] >= f['t'] - 1e-9:
                rec['detection_delay_s'] = float(ph['t_detect']) - f['t']
            if _finite(ph.get('t_end')):
                rec['diagnosis_delay_s'] = float(ph['t_end']) - f['t']
        elif f['covered']:
            problems.append(
                f'fault on thruster {f["thruster"]} at {f["t"]:.1f} s covered by a phase but '
                'never '
                f'isolated'
            )
        else:
            out['entries'].append(['fault', 'not detected'])
            problems.append(f'fault on thruster {f["thruster"]} at {f["t"]:.1f} s never detected')
        out['faults'].append(rec)


def _final_health_problems(
    faults: list, w_hat: list, w_true: list, w_tolerance: float, failure_w_hat_max: float
) -> list[str]:
    """Return what is wrong with the final W_hat against the true W."""
    problems = []
    failed = {f['thruster'] - 1 for f in faults if f['kind'] == 'failure'}
    for i in range(4):
        if i in failed and w_true[i] == 0.0:
            if w_hat[i] > failure_w_hat_max:
                problems.append(f'thruster {i + 1} failed (w = 0), W_hat reports {w_hat[i]:.3f}')
        elif abs(w_hat[i] - w_true[i]) > w_tolerance:
            problems.append(
                f'|w_hat - w| = {abs(w_hat[i] - w_true[i]):.3f} on thruster {i + 1} '
                f'(w_hat {w_hat[i]:.3f}, w {w_true[i]:.3f})'
            )
    return problems


def confusion(scores: list[dict]) -> dict[str, dict[str, int]]:
    """{truth: {decision: count}} over the entries of these runs (invalid runs have none)."""
    m = {t: dict.fromkeys(DECISIONS, 0) for t in TRUTH}
    for s in scores:
        for truth, decision in s['entries']:
            m[truth][decision] += 1
    return m


def _stats(values: list[float]) -> dict:
    if not values:
        return {'n': 0, 'median': None, 'p95': None}
    a = np.asarray(values, dtype=float)
    return {'n': len(values), 'median': float(np.median(a)), 'p95': float(np.percentile(a, 95))}


SEVERE_W_MAX = 0.8
"""1; the abrupt faults the detection-delay target of issue 15 is stated for: w <= 0.8 (a loss of
20 % or more). Not a tuning value: the issue's acceptance criterion."""
DELAY_TARGET_S = 2.0
"""s; issue 15's target for the p95 of their detection delay. Not a tuning value: the issue's
acceptance criterion; `late` counts the faults over it."""


def _severe_detected(f: dict) -> bool:
    """Tell whether f is a detected abrupt fault with w <= SEVERE_W_MAX (the target's faults)."""
    return f['detection_delay_s'] is not None and f['kind'] == 'abrupt' and f['w'] <= SEVERE_W_MAX


def late_faults(faults: list[dict]) -> dict:
    """
    Count the abrupt faults with w <= SEVERE_W_MAX detected later than DELAY_TARGET_S.

    'faults': those detected; 'late': detected later than the target; 'late_by_bound': of the
    late, those whose detection-delay bound of (9)-(10) (rov_eval.detection_bound) is over the
    target too, or who have none (never over (10) in the run): late whatever the supervisor does.
    None when a late fault's bound was not computed (graph runs).
    """
    severe = [f for f in faults if _severe_detected(f)]
    late = [f for f in severe if f['detection_delay_s'] > DELAY_TARGET_S]
    by_bound = None
    if all('detection_bound_s' in f for f in late):
        by_bound = sum(
            1
            for f in late
            if f['detection_bound_s'] is None or f['detection_bound_s'] > DELAY_TARGET_S
        )
    return {'faults': len(severe), 'late': len(late), 'late_by_bound': by_bound}


def aggregate(scores: list[dict]) -> dict:
    """
    Compute the campaign's metrics over these runs (one category, or all).

    detection_delay_abrupt_s: detection delays of the abrupt faults with w <= SEVERE_W_MAX only;
    abs_w_error_single: |w_hat - w| of the faults of single-fault runs (single, failure, and
    single on a plant with model error).
    """
    valid = [s for s in scores if s['correct'] is not None]
    faults = [f for s in valid for f in s['faults']]
    singles = ('single', 'failure', MODEL_ERROR + 'single')
    single = [f for s in valid if s['category'] in singles for f in s['faults']]
    hours = sum(s['sim_time_s'] for s in valid) / 3600.0
    return {
        'runs': len(scores),
        'invalid': len(scores) - len(valid),
        'correct': sum(1 for s in valid if s['correct']),
        'correct_rate': (sum(1 for s in valid if s['correct']) / len(valid)) if valid else None,
        'faults': len(faults),
        'isolated': sum(1 for f in faults if f['isolated']),
        'isolation_rate': (sum(1 for f in faults if f['isolated']) / len(faults))
        if faults
        else None,
        'abs_w_error': _stats([f['abs_w_error'] for f in faults]),
        'detection_delay_s': _stats(
            [f['detection_delay_s'] for f in faults if f['detection_delay_s'] is not None]
        ),
        'detection_delay_abrupt_s': _stats(
            [f['detection_delay_s'] for f in faults if _severe_detected(f)]
        ),
        'abs_w_error_single': _stats([f['abs_w_error'] for f in single]),
        'detection_bound_abrupt_s': _stats(
            [
                f['detection_bound_s']
                for f in faults
                if _severe_detected(f) and f.get('detection_bound_s') is not None
            ]
        ),
        'late_abrupt': late_faults(faults),
        'diagnosis_delay_s': _stats(
            [f['diagnosis_delay_s'] for f in faults if f['diagnosis_delay_s'] is not None]
        ),
        'sim_hours': hours,
        'false_fault_decisions': sum(s['false_fault_decisions'] for s in valid),
        'refinements': sum(s.get('refinements', 0) for s in valid),
        'false_alarms_per_hour': (sum(s['false_fault_decisions'] for s in valid) / hours)
        if hours > 0
        else None,
        'tracking_rmse_m': _stats(
            [s['tracking_rmse_m'] for s in valid if s['tracking_rmse_m'] is not None]
        ),
        'rmse_excess_m': _stats(
            [s['rmse_excess_m'] for s in valid if s['rmse_excess_m'] is not None]
        ),
        'confusion': confusion(valid),
    }
