"""Scenario files: the bundled ones say what the paper says; bad files fail clearly."""

import math

import pytest
from rov_model.model import MarineCurrent
from rov_scenario.scenario import bundled_scenarios, load_scenario, ScenarioError
import yaml

ELLIPSE = {
    'type': 'ellipse',
    'center_x': 0.0,
    'center_y': 0.0,
    'semi_axis_x': 30.0,
    'semi_axis_y': 20.0,
    'period_s': 120.0,
    'heading': 'tangent',
    'ramp_s': 10.0,
}

BASE = {
    'name': 'x',
    'duration_s': 10.0,
    'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
}


def test_required_scenarios_are_bundled():
    assert {
        'paper',
        'nominal',
        'fault_only',
        'disturbance_only',
        'impulse',
        'incipient',
        'failure',
    } <= set(bundled_scenarios())


@pytest.mark.parametrize('name', bundled_scenarios())
def test_every_bundled_scenario_loads(name):
    sc = load_scenario(name)
    assert sc.name == name and sc.duration_s > 0.0


def test_paper_scenario_is_section_5():
    sc = load_scenario('paper')
    assert sc.duration_s == 150.0
    assert sc.nominal_current == MarineCurrent(0.2, 0.2) == sc.actual_current
    assert [(c.t_start, c.t_end, c.value) for c in sc.current_changes] == [
        (30.0, 60.0, MarineCurrent(0.3, 0.1))
    ]
    assert [(f.thruster, f.t, f.kind, f.w) for f in sc.faults] == [
        (3, 70.0, 'abrupt', 0.7),
        (2, 110.0, 'abrupt', 0.4),
    ]
    assert sc.disturbances == ()
    assert sc.reference == ELLIPSE
    assert sc.initial_x1 == (30.0, 0.0, math.pi / 2.0) and sc.initial_x2 == (0.0, 0.0, 0.0)
    assert sc.noise_scale == 1.0


def test_nominal_scenario_has_nothing_going_wrong():
    sc = load_scenario('nominal')
    assert (
        sc.duration_s == 150.0
        and sc.faults == ()
        and sc.disturbances == ()
        and sc.current_changes == ()
    )
    assert sc.actual_current == sc.nominal_current == MarineCurrent(0.2, 0.2)
    assert sc.reference == ELLIPSE and sc.initial_x1 == (30.0, 0.0, math.pi / 2.0)


def test_other_test_scenarios():
    assert [(f.thruster, f.t, f.w) for f in load_scenario('fault_only').faults] == [(3, 70.0, 0.7)]
    assert load_scenario('fault_only').current_changes == ()
    dist = load_scenario('disturbance_only')
    assert dist.faults == () and dist.current_changes[0].value == MarineCurrent(0.3, 0.1)
    assert load_scenario('impulse').disturbances[0].kind == 'impulse'
    ramp = load_scenario('incipient').faults[0]
    assert ramp.kind == 'ramp' and ramp.t_end > ramp.t
    assert load_scenario('failure').health_at(60.0)[3] == 0.0


def test_load_by_path(tmp_path):
    path = tmp_path / 'mine.yaml'
    path.write_text(yaml.safe_dump({**BASE, 'name': 'mine', 'noise': {'scale': 0.5}}))
    sc = load_scenario(str(path))
    assert sc.name == 'mine' and sc.noise_scale == 0.5 and sc.source == str(path)


def _bad(tmp_path, doc, text=None):
    path = tmp_path / 'bad.yaml'
    path.write_text(text if text is not None else yaml.safe_dump(doc))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert str(path) in str(err.value)
    return str(err.value)


@pytest.mark.parametrize(
    'patch, key, expected',
    [
        ({'colour': 'red'}, 'colour', 'unknown key'),
        ({'duration_s': -1.0}, 'duration_s', 'duration > 0'),
        ({'duration_s': '150'}, 'duration_s', 'duration > 0'),
        ({'duration_s': True}, 'duration_s', 'duration > 0'),
        ({'name': ''}, 'name', 'non-empty string'),
        (
            {'initial_state': {'x1': [0.0, 0.0], 'x2': [0.0, 0.0, 0.0]}},
            'initial_state.x1',
            'list of 3',
        ),
        (
            {'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0], 'x3': 1}},
            'initial_state.x3',
            'unknown',
        ),
        (
            {'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, math.nan, 0.0]}},
            'initial_state.x2[1]',
            'finite',
        ),
        ({'current': {'nominal': [0.2]}}, 'current.nominal', 'list of 2'),
        (
            {
                'current': {
                    'nominal': [0.2, 0.2],
                    'changes': [{'t_start': 5.0, 't_end': 4.0, 'value': [0.0, 0.0]}],
                }
            },
            'current.changes[0].t_end',
            'time > t_start',
        ),
        (
            {'current': {'nominal': [0.2, 0.2], 'changes': [{'t_start': 5.0, 't_end': 6.0}]}},
            'current.changes[0].value',
            'missing',
        ),
        (
            {'faults': [{'thruster': 5, 't': 1.0, 'kind': 'abrupt', 'w': 0.5}]},
            'faults[0].thruster',
            'integer 1..4',
        ),
        (
            {'faults': [{'thruster': 2.0, 't': 1.0, 'kind': 'abrupt', 'w': 0.5}]},
            'faults[0].thruster',
            'integer 1..4',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 1.5}]},
            'faults[0].w',
            'health in (0, 1]',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 0.0}]},
            'faults[0].w',
            'kind: failure',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'failure', 'w': 0.3}]},
            'faults[0].w',
            '0 (a failure',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'ramp', 'w': 0.3}]},
            'faults[0].t_end',
            'missing',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'sudden', 'w': 0.3}]},
            'faults[0].kind',
            'abrupt | ramp | failure',
        ),
        (
            {'faults': [{'thruster': 1, 't': 1.0, 'kind': 'abrupt', 'w': 0.3, 'extra': 1}]},
            'faults[0].extra',
            'unknown',
        ),
        ({'faults': {'thruster': 1}}, 'faults', 'a list'),
        (
            {
                'disturbances': [
                    {'kind': 'impulse', 't_start': 1.0, 'duration': 0.0, 'force': [1.0, 0.0, 0.0]}
                ]
            },
            'disturbances[0].duration',
            'duration > 0',
        ),
        (
            {'disturbances': [{'kind': 'step', 't_start': 1.0, 'force': [1.0, 0.0]}]},
            'disturbances[0].force',
            'list of 3',
        ),
        (
            {
                'disturbances': [
                    {'kind': 'sinusoid', 't_start': 1.0, 't_end': 2.0, 'force': [1.0, 0.0, 0.0]}
                ]
            },
            'disturbances[0].frequency_hz',
            'missing',
        ),
        (
            {
                'disturbances': [
                    {'kind': 'impulse', 't_start': 1.0, 't_end': 2.0, 'force': [1.0, 0.0, 0.0]}
                ]
            },
            'disturbances[0].t_end',
            'unknown',
        ),
        (
            {'disturbances': [{'kind': 'gust', 't_start': 1.0}]},
            'disturbances[0].kind',
            'impulse | step | sinusoid',
        ),
        ({'noise': 'loud'}, 'noise', 'true | false'),
        ({'noise': {'scale': -1.0}}, 'noise.scale', 'scale factor >= 0'),
        ({'reference': [1, 2]}, 'reference', 'a mapping'),
    ],
)
def test_bad_value_names_file_key_and_expected_form(tmp_path, patch, key, expected):
    message = _bad(tmp_path, {**BASE, **patch})
    assert f"'{key}'" in message and expected in message


def test_missing_required_key(tmp_path):
    doc = dict(BASE)
    del doc['duration_s']
    assert "missing required key 'duration_s'" in _bad(tmp_path, doc)


def test_overlapping_events_on_one_thruster(tmp_path):
    doc = {
        **BASE,
        'faults': [
            {'thruster': 1, 't': 1.0, 'kind': 'ramp', 't_end': 3.0, 'w': 0.5},
            {'thruster': 1, 't': 2.0, 'kind': 'abrupt', 'w': 0.2},
        ],
    }
    assert 'inside its ramp' in _bad(tmp_path, doc)


def test_not_a_mapping_and_malformed_yaml(tmp_path):
    assert 'a mapping' in _bad(tmp_path, None, text='- 1\n- 2\n')
    assert 'malformed YAML' in _bad(tmp_path, None, text='name: [unclosed\n')


def test_unknown_bundled_name_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match='no such bundled scenario.*paper'):
        load_scenario('papper')
    with pytest.raises(ScenarioError, match='cannot read'):
        load_scenario(str(tmp_path / 'none.yaml'))
    with pytest.raises(ScenarioError, match='bundled name'):
        load_scenario('')


def test_timing_faults_default_to_none_and_the_lossy_and_late_scenarios_set_them():
    assert (
        load_scenario('paper').timing.odometry.perfect
        and load_scenario('paper').timing.controller.perfect
    )
    lossy = load_scenario('paper_lossy')
    odo = lossy.timing.odometry
    assert (odo.dropout_rate, odo.burst_length_s, odo.jitter_s) == (
        0.2,
        0.05,
        0.002,
    ) and odo.burst_rate_hz > 0.0
    assert lossy.timing.controller.perfect
    late = load_scenario('paper_late')
    assert (
        late.timing.controller.command_delay_s > 0.0 and late.timing.odometry.dropout_rate == 0.0
    )
    paper = load_scenario('paper')
    for sc in (lossy, late):  # the paper's conditions C1-C3, unchanged
        assert (sc.faults, sc.current_changes, sc.reference, sc.duration_s) == (
            paper.faults,
            paper.current_changes,
            paper.reference,
            paper.duration_s,
        )


@pytest.mark.parametrize(
    'timing, key, expected',
    [
        (
            {'odometry': {'dropout_rate': 1.0}},
            'timing.odometry.dropout_rate',
            'probability in [0, 1)',
        ),
        (
            {'odometry': {'dropout_rate': -0.1}},
            'timing.odometry.dropout_rate',
            'probability in [0, 1)',
        ),
        ({'odometry': {'jitter_s': '2 ms'}}, 'timing.odometry.jitter_s', 'delay >= 0 s'),
        ({'odometry': {'latency_s': math.inf}}, 'timing.odometry.latency_s', 'delay >= 0 s'),
        ({'odometry': {'burst_rate_hz': 0.5}}, 'timing.odometry.burst_rate_hz', 'both > 0'),
        ({'odometry': {'reorder_rate': 0.1}}, 'timing.odometry.reorder_rate', 'both > 0'),
        ({'odometry': {'loss': 0.1}}, 'timing.odometry.loss', 'unknown key'),
        (
            {'controller': {'command_delay_s': -0.01}},
            'timing.controller.command_delay_s',
            'delay >= 0 s',
        ),
        ({'controller': {'delay': 0.01}}, 'timing.controller.delay', 'unknown key'),
        ({'network': {}}, 'timing.network', 'unknown key'),
        ([0.1], 'timing', 'a mapping'),
    ],
)
def test_bad_timing_faults_name_the_key(tmp_path, timing, key, expected):
    message = _bad(tmp_path, {**BASE, 'timing': timing})
    assert f"'{key}" in message and expected in message
