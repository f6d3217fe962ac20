"""
The CUSUM and the steady settle of issue 27 in the node graph, as in the closed loop.

The supervisor node runs the sequential test on the residual's sample (the detector pairs the
controller's allocation into it) and the steady settle on its velocity (rov_fdd.sequential_step);
run_graph --params selects them as `closed_loop --params` does. On a small loss (w = 0.85, which
(10) alone does not see) with `sequential.test: cusum` and on a fault with `afd_timing.settle:
steady`, the graph in lockstep must take the closed loop's decisions at the same times with the
same W_hat (tolerances of tests/test_graph_closed_loop.py). Each scenario also shows that the
parameter changes the closed loop's result, so a graph that ignored it would fail.
"""

from pathlib import Path

import pytest
from rov_eval.closed_loop import overlaid_fdd_params, run
from rov_scenario.scenario import SCENARIO_DIR
from test_graph_closed_loop import assert_same_diagnosis, decisions, graph_summary
import yaml

pytestmark = pytest.mark.slow


def scenario(tmp_path: Path, name: str, duration_s: float, fault: dict) -> tuple[dict, Path]:
    doc = yaml.safe_load((SCENARIO_DIR / 'fault_only.yaml').read_text())
    doc.update(name=name, duration_s=duration_s, faults=[fault])
    doc['description'] = f'Ellipse, {fault}'
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(doc))
    return doc, path


def params_file(tmp_path: Path, section: str, key: str, value: str) -> Path:
    path = tmp_path / f'{key}.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {section: {key: value}}}}))
    return path


def test_a_small_loss_with_the_cusum_same_diagnosis(tmp_path):
    fault = {'thruster': 2, 't': 40.0, 'kind': 'abrupt', 'w': 0.85}
    doc, path = scenario(tmp_path, 'small_loss', 70.0, fault)
    params = params_file(tmp_path, 'sequential', 'test', 'cusum')
    loop = run(doc, 0, overlaid_fdd_params(params))
    assert run(doc, 0)['afd_phases'] == []  # (10) alone does not see a 15 % loss
    assert decisions(loop) == [('fault', 2)]
    assert 40.0 < loop['afd_phases'][0]['t_detect'] < 43.0
    graph = graph_summary(tmp_path, path, '--params', str(params))
    assert_same_diagnosis(graph, loop)
    threshold = overlaid_fdd_params(params)['sequential.threshold_ns']
    assert graph['sequential']['max_statistic_ns'] > threshold  # the alarm's peak, as the loop's
    assert loop['sequential']['max_statistic_ns'] > threshold


def test_a_fault_with_the_steady_settle_same_diagnosis(tmp_path):
    fault = {'thruster': 3, 't': 30.0, 'kind': 'abrupt', 'w': 0.7}
    doc, path = scenario(tmp_path, 'steady_settle', 50.0, fault)
    params = params_file(tmp_path, 'afd_timing', 'settle', 'steady')
    loop = run(doc, 0, overlaid_fdd_params(params))
    paper = run(doc, 0)
    assert decisions(loop) == decisions(paper) == [('fault', 3)]
    settle = [
        p['t_start'] - p['t_detect'] for p in (loop['afd_phases'][0], paper['afd_phases'][0])
    ]
    p = overlaid_fdd_params()
    assert (
        settle[0]
        < p['afd_timing.min_settle_s'] + 1.0
        < settle[1]
        == pytest.approx(p['supervisor.settle_s'], abs=0.01)
    )
    graph = graph_summary(tmp_path, path, '--params', str(params))
    assert_same_diagnosis(graph, loop)
    assert graph['afd_phases'][0]['t_start'] == pytest.approx(
        loop['afd_phases'][0]['t_start'], abs=1e-6
    )


def test_a_phase_a_latched_alarm_starts_at_a_release_is_a_phase_of_its_own(tmp_path):
    """
    A phase started at a release by a latched alarm is reported as the closed loop has it.

    pool_fault on bluerov2_heavy at 25 Hz with the CUSUM: an alarm latched during the fault's phase
    starts a third phase at its release, within the same hold of the command stream; the graph's
    report (rov_bringup.run_report, from the supervisor's status) has it as the closed loop does.
    """
    params = params_file(tmp_path, 'sequential', 'test', 'cusum')
    fdd = overlaid_fdd_params(params, 'bluerov2_heavy')
    loop = run('pool_fault', 0, fdd, vehicle='bluerov2_heavy', odom_rate=25.0)
    assert decisions(loop) == [('disturbance', None), ('fault', 2), ('disturbance', None)]
    third = loop['afd_phases'][2]  # detected before the release that started its hold
    assert third['t_detect'] < third['t_start'] - fdd['supervisor.settle_s'] + 1e-6
    graph = graph_summary(
        tmp_path,
        SCENARIO_DIR / 'pool_fault.yaml',
        '--vehicle',
        'bluerov2_heavy',
        '--odom-rate',
        '25',
        '--params',
        str(params),
    )
    assert_same_diagnosis(graph, loop)
    assert [p['t_start'] for p in graph['afd_phases']] == pytest.approx(
        [p['t_start'] for p in loop['afd_phases']], abs=1e-6
    )
