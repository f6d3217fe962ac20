"""The SITL event applier (rov_driver.sitl_events) on the ArduSub scenarios and the stand-in."""

import math
import os
import time

import pytest
from ros_param_file import params_for_node, section
from rov_driver.sitl_events import (
    encoding_of,
    engine_fail_param,
    MAV_PARAM_TYPE_INT8,
    MAV_PARAM_TYPE_INT32,
    SitlEventApplier,
    SOURCE_EMULATE,
    SOURCE_ENGINE_FAIL,
    SOURCE_SHOVE,
    SOURCES,
)
from rov_model.model import ModelParameters, VEHICLE_PROFILES
from rov_scenario.scenario import load_scenario, scenario_from_dict

os.environ.setdefault('MAVLINK20', '1')
from ardusub_standin import StandIn  # noqa: E402,I100
from pymavlink import mavutil  # noqa: E402

PROFILE = VEHICLE_PROFILES['ardusub_sitl']
VEHICLE = ModelParameters.from_yaml(PROFILE)
MOTORS = section(params_for_node(PROFILE), 'sitl_frame')['motor']
BASE = {
    'name': 'x',
    'duration_s': 10.0,
    'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
}


def _applier(name_or_doc, encoding: str = 'index') -> SitlEventApplier:
    sc = load_scenario(name_or_doc) if isinstance(name_or_doc, str) else scenario_from_dict(
        {**BASE, **name_or_doc}
    )
    return SitlEventApplier(sc, MOTORS, VEHICLE.p1, VEHICLE.p6, encoding)


def _params(applied) -> dict[str, float]:
    return {p.name: p.value for p in applied.params}


def test_ardusub_fault_pushes_sitl_then_the_emulator_takes_the_partial_loss():
    app = _applier('ardusub_fault')
    assert app.due(39.99, 0.0) == []
    # SITL's Submarine has no SIM_TWIST (measured, SIM_Submarine.cpp): the moment is not applied
    [moment] = app.unsupported
    assert 'moment 0.3 N m' in moment and 'SIM_TWIST' in moment
    [push] = app.due(40.0, math.pi / 2)  # heading north: world -Y (south) is body backwards
    assert _params(push) == pytest.approx(
        {'SIM_SHOVE_X': -10.0 / VEHICLE.p1, 'SIM_SHOVE_Y': 0.0, 'SIM_SHOVE_TIME': 500.0},
        abs=1e-12,
    )
    assert [p.name for p in push.params][-1] == 'SIM_SHOVE_TIME'  # last: it starts the push
    assert push.efficiency is None and push.row == (40.0, 1.0, 1.0, 1.0, 1.0, 0.5, SOURCE_SHOVE)
    [loss] = app.due(70.02, 0.3)
    assert loss.params == () and loss.efficiency == (1.0, 1.0, 0.5, 1.0)
    assert loss.row == (70.02, 1.0, 1.0, 0.5, 1.0, 0.0, SOURCE_EMULATE)
    assert 'thruster_efficiency = [1.0, 1.0, 0.5, 1.0]' in loss.describe()
    assert app.due(1e3, 0.0) == [] and app.pending == [] and len(app.applied) == 2


def test_ardusub_failure_is_sim_engine_fail_on_sitls_0_based_output():
    app = _applier('ardusub_failure')
    [off] = app.due(50.0, 0.0)
    # thruster 4 of Fig. 2 is SITL motor 1 (front right): output index 0; FAIL before MUL
    assert [(p.name, p.value) for p in off.params] == [
        ('SIM_ENGINE_FAIL', 0.0),
        ('SIM_ENGINE_MUL', 0.0),
    ]
    assert off.row == (50.0, 1.0, 1.0, 1.0, 0.0, 0.0, SOURCE_ENGINE_FAIL)


def test_what_sitl_cannot_do_is_listed_or_refused():
    app = _applier(
        {
            'current': {'nominal': [0.0, 0.0], 'changes': [
                {'t_start': 1.0, 't_end': 2.0, 'value': [0.1, 0.0]}]},
            'disturbances': [{'kind': 'step', 't_start': 3.0, 'force': [1.0, 0.0, 0.0]}],
        }
    )
    assert app.events == [] and len(app.unsupported) == 2
    two = [
        {'thruster': 1, 't': 1.0, 'kind': 'failure'},
        {'thruster': 2, 't': 2.0, 'kind': 'abrupt', 'w': 0.5, 'sitl': 'engine_mul'},
    ]
    with pytest.raises(ValueError, match='SITL 4.5 fails one output'):
        _applier({'faults': two})


def test_every_sitl_source_has_a_summary_name():
    from rov_bringup.run_report import FAULT_SOURCES

    assert {k: FAULT_SOURCES[k] for k in SOURCES} == SOURCES


def test_the_param_sets_reach_the_stand_in_and_switch_its_output_off():
    standin = StandIn().start()
    link = mavutil.mavlink_connection(standin.url, source_system=255, source_component=190)
    try:
        app = _applier('ardusub_failure')
        sets = [p for a in app.due(60.0, 0.0) for p in a.params] + app.restore()
        off_at = len(standin.sim_sets)
        for p in sets[:2]:
            link.mav.param_set_send(1, 1, p.name.encode(), p.value, p.param_type)
        deadline = time.monotonic() + 5.0
        while len(standin.sim_sets) < off_at + 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert [(n, v) for _, n, v in standin.sim_sets] == [
            ('SIM_ENGINE_FAIL', 0.0),
            ('SIM_ENGINE_MUL', 0.0),
        ]
        assert standin.servo(1, time.monotonic()) == 1000  # no thrust in SITL
        assert standin.servo(2, time.monotonic()) == 1500
        for p in sets[2:]:
            link.mav.param_set_send(1, 1, p.name.encode(), p.value, p.param_type)
        while len(standin.sim_sets) < len(sets) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert standin.param('SIM_ENGINE_MUL') == 1.0
        assert standin.servo(1, time.monotonic()) == 1500
    finally:
        link.close()
        standin.stop()


SCENARIO = """
name: sitl_events_test
duration_s: 5.0
initial_state: {x1: [0.0, 0.0, 0.0], x2: [0.0, 0.0, 0.0]}
faults:
  - {thruster: 2, t: 0.2, kind: abrupt, w: 0.5}
  - {thruster: 4, t: 0.4, kind: failure}
disturbances:
  - {kind: impulse, t_start: 0.1, duration: 0.25, force: [2.0, 0.0, 0.0]}
"""


@pytest.fixture
def make(context, spin_until):
    from ardusub_standin import rigs

    yield from rigs(context, spin_until)


def test_the_driver_applies_the_events_from_its_first_odometry_and_undoes_them(make, tmp_path):
    from rov_msgs_py import msg, qos
    from rov_msgs_py.topics import FAULT_EVENTS

    path = tmp_path / 'events.yaml'
    path.write_text(SCENARIO)
    rig = make(f'sitl_scenario:={path}')
    rows = []
    rig.peer.create_subscription(
        msg.Float64MultiArray, FAULT_EVENTS, lambda m: rows.append(tuple(m.data)),
        qos.FAULT_EVENTS_QOS,
    )
    ap = rig.autopilot
    done = lambda: rig.running() and len(rows) == 3 and len(ap.sim_sets) == 5  # noqa: E731
    assert rig.wait(done, timeout=8.0), (rows, ap.sim_sets)
    names = [n for _, n, _ in ap.sim_sets]
    assert names == [
        'SIM_SHOVE_X', 'SIM_SHOVE_Y', 'SIM_SHOVE_TIME', 'SIM_ENGINE_FAIL', 'SIM_ENGINE_MUL',
    ]
    assert ap.param('SIM_ENGINE_FAIL') == 0.0 and ap.param('SIM_ENGINE_MUL') == 0.0
    assert [r[-1] for r in rows] == [SOURCE_SHOVE, SOURCE_EMULATE, SOURCE_ENGINE_FAIL]
    assert rows[-1][1:5] == (1.0, 0.5, 1.0, 0.0)
    # the emulated loss scales thruster 2's command before the thrust curve
    rig.send([0.0, 20.0, 0.0, 0.0])
    want, _ = rig.driver.pwm_map.pwm([0.0, 10.0, 0.0, 0.0])
    assert rig.wait(lambda: rig.driver._pwm == want, timeout=2.0), rig.driver._pwm
    rig.driver.destroy_node()
    rig.driver = None
    assert ap.param('SIM_ENGINE_MUL') == 1.0 and ap.param('SIM_SHOVE_X') == 0.0


def test_ardusub_engine_mul_is_sitls_own_partial_fault_on_its_output():
    app = _applier('ardusub_engine_mul')
    [fault] = app.due(60.0, 0.0)
    # thruster 2 of Fig. 2 is SITL motor 3: output index 2
    assert [(p.name, p.value) for p in fault.params] == [
        ('SIM_ENGINE_FAIL', 2.0),
        ('SIM_ENGINE_MUL', 0.5),
    ]
    assert fault.efficiency is None and fault.row[1:] == (1.0, 0.5, 1.0, 1.0, 0.0, 3.0)


def test_sim_engine_fail_is_an_index_in_4_5_and_a_bitmask_from_4_6():
    # ArduSub 4.5: AP_Int8 output index; ArduPilot 4.6+ (the 4.7.0-dev SITL measured): AP_Int32
    # mask, bit n - 1 fails output n, so 4.5's index 0 would fail nothing there
    assert encoding_of(MAV_PARAM_TYPE_INT8) == 'index'
    assert encoding_of(MAV_PARAM_TYPE_INT32) == 'mask'
    assert engine_fail_param(4, 'index').value == 3.0
    assert engine_fail_param(4, 'mask').value == 8.0
    assert engine_fail_param(1, 'mask').param_type == MAV_PARAM_TYPE_INT32
    with pytest.raises(ValueError, match='index | mask'):
        engine_fail_param(1, 'bits')
    [off] = _applier('ardusub_failure', 'mask').due(50.0, 0.0)  # thruster 4 = SITL motor 1
    assert [(p.name, p.value) for p in off.params] == [
        ('SIM_ENGINE_FAIL', 1.0),
        ('SIM_ENGINE_MUL', 0.0),
    ]
    [mul] = _applier('ardusub_engine_mul', 'mask').due(60.0, 0.0)  # thruster 2 = SITL motor 3
    assert _params(mul)['SIM_ENGINE_FAIL'] == 4.0


FAILURE_ONLY = """
name: sitl_mask_test
duration_s: 5.0
initial_state: {x1: [0.0, 0.0, 0.0], x2: [0.0, 0.0, 0.0]}
faults:
  - {thruster: 4, t: 0.3, kind: failure}
"""


@pytest.mark.parametrize('engine_fail', ['index', 'mask'])
def test_the_driver_reads_sim_engine_fail_and_fails_the_right_output(make, tmp_path, engine_fail):
    path = tmp_path / 'mask.yaml'
    path.write_text(FAILURE_ONLY)
    rig = make(f'sitl_scenario:={path}', engine_fail=engine_fail)
    ap = rig.autopilot
    assert rig.wait(lambda: rig.running() and len(ap.sim_sets) == 2, timeout=8.0), ap.sim_sets
    want = 1.0 if engine_fail == 'mask' else 0.0  # SITL motor 1 (thruster 4)
    assert ap.param('SIM_ENGINE_FAIL') == want
    rig.send([5.0, 5.0, 5.0, 5.0])
    assert rig.wait(lambda: ap.servo(2, time.monotonic()) not in (0, 1500), timeout=2.0)
    now = time.monotonic()
    assert ap.servo(1, now) == 1000  # (pwm - 1000) * 0 + 1000: no thrust in SITL
    assert ap.servo(2, now) != 1000 and ap.servo(3, now) != 1000 and ap.servo(4, now) != 1000
