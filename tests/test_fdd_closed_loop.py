"""
The FDD chain in the pure-Python closed loop on the paper's scenario.

Plant + controller, lockstep data flow.

The acceptance of issue 6 (the same criteria through the node graph is the scenario test's job).
"""

import numpy as np
import pytest
from rov_eval import closed_loop
from test_fdd_support import FDD

C3 = FDD['isolation.c3']


@pytest.fixture(scope='module')
def paper_runs():
    return {seed: closed_loop.run('paper', seed) for seed in (0, 1, 2)}


def decisions(summary):
    return [(ph['decision'], ph['isolated_thruster']) for ph in summary['afd_phases']]


@pytest.mark.slow
def test_paper_scenario_c1_c2_c3(paper_runs):
    s = paper_runs[0]
    phases = s['afd_phases']
    assert len(phases) == 3
    c1, c2, c3 = phases
    assert 30.0 <= c1['t_start'] <= 60.0 and 30.0 <= c1['t_detect'] <= 60.0
    assert c1['decision'] == 'disturbance' and c1['w_hat'] == [1.0, 1.0, 1.0, 1.0]
    assert c2['t_detect'] > 70.0 and c2['decision'] == 'fault' and c2['isolated_thruster'] == 3
    assert c2['w_hat'][2] == pytest.approx(0.7, abs=0.05)
    assert c3['t_detect'] > 110.0 and c3['decision'] == 'fault' and c3['isolated_thruster'] == 2
    assert c3['w_hat'][1] == pytest.approx(0.4, abs=0.05)
    for i in (0, 3):
        assert s['w_hat_final'][i] == pytest.approx(1.0, abs=0.05)
    # Table 2's pattern
    assert max(c1['r']) < C3
    assert max(c2['r']) > C3 and max(c3['r']) > C3
    assert max(c3['r']) > max(c2['r'])


@pytest.mark.slow
def test_same_decisions_for_three_seeds(paper_runs):
    ref = decisions(paper_runs[0])
    for seed in (1, 2):
        assert decisions(paper_runs[seed]) == ref
        np.testing.assert_allclose(
            paper_runs[seed]['w_hat_final'], paper_runs[0]['w_hat_final'], atol=0.02
        )


@pytest.mark.slow
def test_no_afd_phase_on_nominal():
    s = closed_loop.run('nominal', 0)
    assert s['afd_phases'] == []
    assert s['w_hat_final'] == [1.0, 1.0, 1.0, 1.0]


@pytest.mark.slow
def test_sequential_test_isolates_a_15_percent_loss_in_the_closed_loop():
    """sequential.test cusum: a loss of 15 % on thruster 2, which (10) saw 40 s late or never."""
    from rov_eval.distribution import base_document, Params

    doc = base_document(Params.load(), duration_s=80.0)
    doc['faults'] = [{'thruster': 2, 't': 40.0, 'kind': 'abrupt', 'w': 0.85}]
    p = closed_loop.overlaid_fdd_params()
    p['sequential.test'] = 'cusum'
    s = closed_loop.run(doc, 0, fdd_params=p)
    first = s['afd_phases'][0]
    assert 40.0 < first['t_detect'] < 45.0
    assert first['decision'] == 'fault' and first['isolated_thruster'] == 2
    assert abs(s['w_hat_final'][1] - 0.85) < 0.05 and s['w_hat_final'][0] == 1.0
    # the same scenario without a fault: no phase
    del doc['faults']
    assert closed_loop.run(doc, 0, fdd_params=p)['afd_phases'] == []
