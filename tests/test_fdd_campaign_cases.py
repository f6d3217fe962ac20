"""
Issue 15: the campaign runs the diagnosis got wrong before its fixes.

Issue 15: runs of `scripts/campaign.py --runs 200 --seed 1` that the diagnosis got wrong before its
fixes, rerun in the closed loop (`rov_eval.closed_loop.run(scenario_dict, seed)`) and scored
against their truth.

Each scenario is the campaign's document (mission of the bundled `paper`, the run's events and
noise seed), cut to the time its diagnosis needs. What failed before is in each test's docstring.
"""

import copy

import pytest
from rov_eval import closed_loop
from rov_eval.scoring import score_run
from rov_scenario.scenario import load_scenario
from test_fdd_support import FDD

W_TOL = 0.05  # campaign.yaml scoring.w_tolerance
FAILED_MAX = 0.01  # campaign.yaml scoring.failure_w_hat_max


def mission(duration_s: float, **events) -> dict:
    sc = load_scenario('paper')
    doc = {
        'name': 'issue15',
        'duration_s': duration_s,
        'initial_state': {'x1': list(sc.initial_x1), 'x2': list(sc.initial_x2)},
        'current': {
            'nominal': [sc.nominal_current.vx, sc.nominal_current.vy],
            'actual': [sc.actual_current.vx, sc.actual_current.vy],
        },
        'noise': {'scale': sc.noise_scale},
        'reference': copy.deepcopy(sc.reference),
    }
    if 'changes' in events:
        doc['current']['changes'] = events.pop('changes')
    doc.update(events)
    return doc


def run_and_score(category: str, doc: dict, seed: int) -> tuple[dict, dict]:
    s = closed_loop.run(doc, seed)
    spec = {'id': 'issue15', 'category': category, 'seed': seed, 'scenario': doc}
    return s, score_run(spec, s, None, W_TOL, FAILED_MAX)


def test_run_3_total_failure_is_identified_as_zero_and_the_allocation_uses_three_thrusters():
    """
    failure: w2 = 0 at 15.9 s was reported at the w_min clamp 0.05.

    So was every failure run of the baseline.
    """
    s, score = run_and_score(
        'failure', mission(40.0, faults=[{'thruster': 2, 't': 15.89, 'kind': 'failure'}]), 30212171
    )
    assert score['correct'], score['reason']
    assert s['w_hat_final'] == [1.0, 0.0, 1.0, 1.0]
    assert s['tracking_rmse_m'] < 1.0  # the vehicle keeps tracking on the other three


def test_run_20_fault_inside_the_injection_repeats_the_phase():
    """
    fault_in_afd.

    w4 = 0.515 begins at 50.9 s, inside the injection of the step force's phase (49.2-59.2 s):
    W_hat moved only part of the way (0.594). Now the two halves of the window disagree, the
    injection is repeated and identifies it.
    """
    doc = mission(
        72.0,
        faults=[{'thruster': 4, 't': 50.858, 'kind': 'abrupt', 'w': 0.515}],
        disturbances=[
            {
                'kind': 'step',
                't_start': 39.302,
                't_end': 76.005,
                'force': [-206.285, -755.39, -0.946],
            }
        ],
    )
    s, score = run_and_score('fault_in_afd', doc, 916762164)
    assert score['correct'], score['reason']
    ph = s['afd_phases'][0]
    assert ph['tries'] == 2 and ph['isolated_thruster'] == 4


def test_run_54_fault_in_the_rearm_blackout_is_detected():
    """
    fault_in_rearm.

    w4 = 0.422 at 41.9 s, after the disturbance decision of a current change: the re-arm
    reference included the fault and it stayed +1300 N over the threshold, never detected.
    """
    doc = mission(
        78.0,
        faults=[{'thruster': 4, 't': 41.906, 'kind': 'abrupt', 'w': 0.422}],
        changes=[{'t_start': 17.978, 't_end': 77.578, 'value': [0.404, 0.294]}],
    )
    s, score = run_and_score('fault_in_rearm', doc, 978584173)
    assert score['correct'], score['reason']
    first, second = s['afd_phases'][:2]
    assert first['decision'] == 'disturbance' and second['isolated_thruster'] == 4
    released = s['phases_detail'][0]['t_resume']
    assert (
        second['t_detect']
        <= released + FDD['supervisor.rearm_max_s'] + FDD['supervisor.persistence_s'] + 0.01
    )


def test_run_754_a_fault_after_a_release_is_detected_on_its_step():
    """
    fault_in_rearm, `campaign --runs 1000 --seed 1`: w2 = 0.608 at 41.6 s in a step force.

    The step force (16.6-75.4 s) was decided 'disturbance'; the fault came 3.5 s after the release,
    inside the 10 s rearm_delay_s blackout. The rise was taken against the excess at the blackout's
    end, the fault already in it, so detection waited for rearm_max_s: 14.9 s late. The rise rule
    now runs from the release and sees the fault's step.
    """
    t_fault = 41.572
    doc = mission(
        66.0,
        disturbances=[
            {
                'kind': 'step',
                't_start': 16.649,
                't_end': 75.418,
                'force': [-295.255, -740.011, 74.368],
            }
        ],
        faults=[{'thruster': 2, 't': t_fault, 'kind': 'abrupt', 'w': 0.608}],
    )
    s, score = run_and_score('fault_in_rearm', doc, 93)
    assert score['correct'], score['reason']
    first, second = s['afd_phases'][:2]
    assert first['decision'] == 'disturbance' and s['phases_detail'][0]['t_resume'] < t_fault
    assert second['isolated_thruster'] == 2
    assert second['t_detect'] - t_fault <= 2.0


@pytest.mark.slow
def test_run_105_current_change_ending_in_the_window_is_no_fault():
    """
    current: the change ends at 120.3 s, inside the isolation window of its phase.

    Decided 'fault' (not identified). Now the unidentified fault repeats the injection, which
    decides 'disturbance'.
    """
    doc = mission(130.0, changes=[{'t_start': 71.836, 't_end': 120.337, 'value': [0.258, 0.236]}])
    s, score = run_and_score('current', doc, 1142102743)
    assert score['correct'], score['reason']
    assert all(ph['decision'] != 'fault' for ph in s['afd_phases'])
    assert s['w_hat_final'] == [1.0, 1.0, 1.0, 1.0]


def test_run_15_an_undetected_small_fault_is_not_absorbed_into_the_next():
    """
    two_faults: w3 = 0.886 at 28.9 s stays under the threshold.

    At the phase of w1 = 0.736 (65.8 s) the single hypothesis absorbed it (w_hat1 = 0.816). The
    two-thruster fit now finds both.
    """
    doc = mission(
        88.0,
        faults=[
            {'thruster': 3, 't': 28.873, 'kind': 'abrupt', 'w': 0.886},
            {'thruster': 1, 't': 65.776, 'kind': 'abrupt', 'w': 0.736},
        ],
    )
    s, score = run_and_score('two_faults', doc, 1548098116)
    assert score['correct'], score['reason']
    assert s['w_hat_final'][0] == pytest.approx(0.736, abs=W_TOL)
    assert s['w_hat_final'][2] == pytest.approx(0.886, abs=W_TOL)


def test_no_detection_in_the_warm_up():
    """single: a fault at 1.0 s (in the 5 s warm-up) is detected only after it, identified."""
    doc = mission(30.0, faults=[{'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 0.3}])
    s, score = run_and_score('single', doc, 5)
    assert s['afd_phases'][0]['t_detect'] >= FDD['detection.warmup_s']
    assert score['correct'], score['reason']


def test_run_57_saturation_through_the_thruster_lag_is_no_new_fault():
    """
    Run 57 of the 200-run campaign: saturation through the lag is no new fault.

    Incipient (11-category mix): w3 ramps to 0.535 by 25.2 s and is identified (0.553). At 75.9 s
    three thrusters at u_max and an allocation switch of several kN reached the observer as tau_c
    at once, the thrusters delivered it 0.15 s later: the mismatch crossed (10) and a second phase
    named thruster 3 again without a new fault. The observer now takes tau_c through the lag.
    """
    doc = mission(
        80.0, faults=[{'thruster': 3, 't': 1.326, 'kind': 'ramp', 't_end': 25.158, 'w': 0.535}]
    )
    s, score = run_and_score('incipient', doc, 2126228053)
    assert score['correct'], score['reason']
    assert len(s['afd_phases']) == 1 and s['afd_phases'][0]['isolated_thruster'] == 3


def test_run_128_a_second_phase_naming_the_known_faulty_thruster_is_a_refinement():
    """
    Category fault_in_disturbance (1000 runs, seed 1): w4 = 0.209 at 41.0 s, in a current change.

    The first phase identifies w_hat4 = 0.19; the end of the current change (73.5 s) starts a
    second phase whose r is just over c3 (the W_hat off by 0.02): it names thruster 4 again and
    refines it to within 0.005. Scored 'a fault without one' before: it names a fault that is
    there.
    """
    doc = mission(
        95.0,
        changes=[{'t_start': 23.087, 't_end': 73.461, 'value': [0.181, 0.01]}],
        faults=[{'thruster': 4, 't': 40.985, 'kind': 'abrupt', 'w': 0.209}],
    )
    s, score = run_and_score('fault_in_disturbance', doc, 89)
    assert [ph['isolated_thruster'] for ph in s['afd_phases']] == [4, 4]
    assert score['correct'], score['reason']
    assert score['refinements'] == 1 and score['false_fault_decisions'] == 0
    assert score['entries'][1] == ['fault', 'right thruster']
    # naming a healthy thruster instead is still wrong
    wrong = copy.deepcopy(s)
    wrong['afd_phases'][1]['isolated_thruster'] = 1
    spec = {'id': 'issue15', 'category': 'fault_in_disturbance', 'seed': 89, 'scenario': doc}
    bad = score_run(spec, wrong, None, W_TOL, FAILED_MAX)
    assert not bad['correct'] and bad['false_fault_decisions'] == 1


@pytest.mark.slow
def test_run_943_an_unexplained_response_after_every_try_is_invalid_not_fault():
    """
    Category disturbance (1000-run campaign, seed 1): a 0.066 Hz sinusoidal force from 106.6 s.

    r stays over c3 in all three tries and no fault hypothesis explains the response. It was
    reported 'fault' with no thruster (a fault decision on a run without a fault); the report
    cannot tell a disturbance from several faults, so the phase is 'invalid' with the reason.
    """
    doc = mission(
        150.0,
        disturbances=[
            {
                'kind': 'sinusoid',
                't_start': 106.56,
                't_end': 140.471,
                'force': [478.277, -3.905, 127.269],
                'frequency_hz': 0.066,
                'phase_rad': 4.453,
            }
        ],
    )
    s, score = run_and_score('disturbance', doc, 68)
    assert all(ph['decision'] != 'fault' for ph in s['afd_phases'])
    assert any(
        ph['decision'] == 'invalid' and 'not identified' in ph['reason'] for ph in s['afd_phases']
    )
    assert score['correct'], score['reason']
    assert s['w_hat_final'] == [1.0, 1.0, 1.0, 1.0]
