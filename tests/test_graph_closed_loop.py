"""
The node graph and the closed loop give the same diagnosis (issue 23).

The campaign measures the closed loop (rov_eval.closed_loop), which wires the nodes' step objects
without middleware; the vehicle runs the graph. On the paper scenario (the stored summary.json of
the lockstep graph) and on two scenarios with faults and a disturbance run through run_graph in
lockstep, both must take the same decisions at the same times with the same W_hat. The graph's
stamps are whole nanoseconds and its W_hat differs from the closed loop's in the 13th digit
(paper: w_hat_2 0.3940448990738762 against 0.39404489907395435), hence the tolerances.
"""

import json
from pathlib import Path

from graph_runs import run_graph_lockstep
import pytest
from rov_eval.closed_loop import run
from rov_scenario.scenario import SCENARIO_DIR
import yaml

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
STORED_SUMMARY = ROOT / 'tests' / 'data' / 'paper_summary.json'
T_TOL_S = 1e-6
W_TOL = 1e-9


def decisions(summary: dict) -> list[tuple]:
    return [(p['decision'], p['isolated_thruster']) for p in summary['afd_phases']]


def assert_same_diagnosis(graph: dict, loop: dict) -> None:
    assert decisions(graph) == decisions(loop)
    for g, c in zip(graph['afd_phases'], loop['afd_phases']):
        assert abs(g['t_detect'] - c['t_detect']) < T_TOL_S
        assert abs(g['t_end'] - c['t_end']) < T_TOL_S
        assert max(abs(a - b) for a, b in zip(g['w_hat'], c['w_hat'])) < W_TOL
    assert max(abs(a - b) for a, b in zip(graph['w_hat_final'], loop['w_hat_final'])) < W_TOL


def graph_summary(tmp_path: Path, scenario: Path, *options: str) -> dict:
    run_graph_lockstep(scenario, tmp_path / 'out', '--no-mcap', *options, expect='lockstep')
    return json.loads((tmp_path / 'out' / 'summary.json').read_text())


def test_the_paper_scenario_same_diagnosis_as_the_stored_graph_run():
    assert_same_diagnosis(json.loads(STORED_SUMMARY.read_text()), run('paper', 0))


def test_a_step_force_then_a_fault_same_diagnosis(tmp_path):
    doc = yaml.safe_load((SCENARIO_DIR / 'step_sinusoid.yaml').read_text())
    doc.update(name='step_fault', duration_s=90.0)
    # the step force in [30, 50] s, large enough for (10): 1200 N along x (the bundled 400 N: not)
    doc['disturbances'] = [dict(doc['disturbances'][0], force=[1200.0, 0.0, 0.0])]
    doc['faults'] = [{'thruster': 4, 't': 70.0, 'kind': 'abrupt', 'w': 0.5}]
    path = tmp_path / 'step_fault.yaml'
    path.write_text(yaml.safe_dump(doc))
    graph = graph_summary(tmp_path, path)
    loop = run(doc, 0)
    assert decisions(loop) == [('disturbance', None), ('fault', 4)]
    assert_same_diagnosis(graph, loop)


def test_the_pool_mission_at_25_hz_same_diagnosis(tmp_path):
    path = SCENARIO_DIR / 'pool_fault.yaml'
    graph = graph_summary(tmp_path, path, '--vehicle', 'bluerov2_heavy', '--odom-rate', '25')
    loop = run('pool_fault', 0, vehicle='bluerov2_heavy', odom_rate=25.0)
    assert decisions(loop) == [('disturbance', None), ('fault', 2), ('disturbance', None)]
    assert_same_diagnosis(graph, loop)
