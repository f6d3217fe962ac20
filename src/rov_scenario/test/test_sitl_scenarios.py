"""The ArduSub SITL scenarios (issue 25) and the `sitl:` keys of faults and disturbances."""

import re

import pytest
from rov_scenario.scenario import load_scenario, scenario_from_dict, ScenarioError

BASE = {
    'name': 'x',
    'duration_s': 10.0,
    'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
}


def test_ardusub_fault_is_a_push_then_an_emulated_partial_loss():
    sc = load_scenario('ardusub_fault')
    [push] = sc.disturbances
    [fault] = sc.faults
    assert push.kind == 'impulse' and push.sitl == 'shove' and push.t_start < fault.t
    assert (fault.kind, fault.sitl) == ('abrupt', 'emulate') and 0.3 <= fault.w <= 0.7


def test_ardusub_failure_is_sitls_own_thruster_off():
    [fault] = load_scenario('ardusub_failure').faults
    assert (fault.kind, fault.w, fault.sitl) == ('failure', 0.0, 'engine_fail')


def test_a_scenario_without_sitl_keys_is_unchanged():
    sc = load_scenario('paper')
    assert all(f.sitl == '' for f in sc.faults)


@pytest.mark.parametrize(
    'fault, message',
    [
        (
            {'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 0.5, 'sitl': 'engine_fail'},
            "'faults[0].sitl': expected emulate or engine_mul for a partial fault",
        ),
        (
            {'thruster': 1, 't': 1.0, 'kind': 'failure', 'sitl': 'emulate'},
            "'faults[0].sitl': expected engine_fail for a failure (w = 0)",
        ),
        (
            {'thruster': 1, 't': 1.0, 'kind': 'ramp', 't_end': 2.0, 'w': 0.5,
             'sitl': 'engine_mul'},
            "'faults[0].sitl': expected emulate (engine_mul is an abrupt fault with w < 1)",
        ),
        (
            {'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 0.5, 'sitl': 'wind'},
            "'faults[0].sitl': expected one of engine_fail | emulate | engine_mul",
        ),
    ],
)
def test_a_sitl_method_that_cannot_apply_the_fault_is_refused(fault, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        scenario_from_dict({**BASE, 'faults': [fault]})


def test_only_an_impulse_can_be_a_sitl_shove():
    step = {'kind': 'step', 't_start': 1.0, 'force': [1.0, 0.0, 0.0], 'sitl': 'shove'}
    with pytest.raises(ScenarioError, match=r"unknown key 'disturbances\[0\].sitl'"):
        scenario_from_dict({**BASE, 'disturbances': [step]})
    push = {'kind': 'impulse', 't_start': 1.0, 'duration': 0.5, 'force': [1.0, 0, 0]}
    with pytest.raises(ScenarioError, match='expected one of shove'):
        scenario_from_dict({**BASE, 'disturbances': [{**push, 'sitl': 'twist'}]})
    [d] = scenario_from_dict({**BASE, 'disturbances': [{**push, 'sitl': 'shove'}]}).disturbances
    assert d.sitl == 'shove'
