"""
Every autopilot parameter the ArduSub driver changes is confirmed by its PARAM_VALUE echo.

Pure (rov_driver.ardusub_params, rov_driver.ardusub_link without ROS): requests retried until
answered, at most param_attempts times, then a failure; the link step then sets no mode, does not
arm and keeps neutral PWM. Against the autopilot stand-in (tests/ardusub_standin.py, told to drop
PARAM_SETs): a lost PARAM_SET is sent again and confirmed; one the vehicle never takes is an
ERROR naming it, no arming, neutral; the restores on exit are confirmed (and retried) the same way.
"""

from types import SimpleNamespace

from ardusub_standin import AUTOPILOT, rigs
import pytest
from ros_param_file import params_for_node
import rov_driver
from rov_driver.ardusub_link import ArduSubLink
from rov_driver.ardusub_mavlink import MAV
from rov_driver.ardusub_params import Confirmations, ParamBook, ParamLedger, Retries
from rov_driver.ardusub_settings import DriverConfig
from rov_driver.sitl_events import ParamSet

CONFIG = rov_driver.__path__[0] + '/config/ardusub_driver.yaml'


def test_retries_send_at_most_attempts_times_retry_s_apart_then_give_up():
    r = Retries(attempts=3, retry_s=1.0)
    sent = [t for t in (0.0, 0.5, 1.0, 1.5, 2.0, 2.9, 3.0, 9.0) if r.due('X', t)]
    assert sent == [0.0, 1.0, 2.0]
    assert not r.exhausted('X', 2.9) and r.exhausted('X', 3.0)
    r.forget('X')  # answered: a later request has all its attempts again
    assert r.due('X', 10.0) and not r.exhausted('X', 20.0)
    with pytest.raises(ValueError, match='attempts'):
        Retries(0, 1.0)


def test_book_reads_sets_and_confirms_or_names_the_parameter_it_gave_up():
    book = ParamBook(ParamLedger({'SERVO1_FUNCTION': 62.0}, {'SERVO1_FUNCTION': 33.0}), 2, 1.0)
    assert book.due(0.0) == (['SERVO1_FUNCTION'], [])
    book.observe('SERVO1_FUNCTION', 33.0, MAV.MAV_PARAM_TYPE_INT16)
    assert book.due(0.1) == ([], [ParamSet('SERVO1_FUNCTION', 62.0, MAV.MAV_PARAM_TYPE_INT16)])
    assert book.due(0.5) == ([], [])  # not before request_retry_s
    assert len(book.due(1.1)[1]) == 1 and book.due(2.0) == ([], [])  # 2 attempts spent
    assert book.failure == ''  # the last attempt's retry_s has not run out
    book.due(2.2)
    assert book.failure == (
        'SERVO1_FUNCTION = 62 not confirmed after 2 PARAM_SETs (the autopilot says 33)'
    )
    assert not book.applied() and book.due(9.0) == ([], [])  # given up until a new link
    book.start_link()
    assert book.failure == '' and book.due(10.0) == (['SERVO1_FUNCTION'], [])


def test_book_gives_up_a_parameter_that_is_never_answered():
    book = ParamBook(ParamLedger({'SERVO9_FUNCTION': 59.0}), 3, 0.5)
    for t in (0.0, 0.5, 1.0, 1.5):
        book.due(t)
    assert book.failure == 'no PARAM_VALUE for SERVO9_FUNCTION after 3 PARAM_REQUEST_READs'


def test_confirmations_keep_order_confirm_on_the_echoed_value_and_report_failures():
    c = Confirmations(2, 1.0)
    c.request(ParamSet('SIM_ENGINE_FAIL', 2.0, 1))
    c.request(ParamSet('SIM_ENGINE_MUL', 0.0, 9))
    assert [p.name for p in c.due(0.0)] == ['SIM_ENGINE_FAIL', 'SIM_ENGINE_MUL']
    assert not c.observe('SIM_ENGINE_MUL', 1.0)  # an echo of the old value confirms nothing
    assert c.observe('SIM_ENGINE_MUL', 0.0) and c.confirmed == ['SIM_ENGINE_MUL']
    assert [p.name for p in c.due(1.0)] == ['SIM_ENGINE_FAIL']
    assert c.failed(1.5) == [] and c.failed(2.0) == [ParamSet('SIM_ENGINE_FAIL', 2.0, 1)]
    assert c.pending == {}


class Recorder:
    """A `Mav` that records what the link step sends."""

    def __init__(self):
        self.sent = []

    def __getattr__(self, name):
        return lambda *args: self.sent.append((name, args))

    def of(self, name):
        return [args for n, args in self.sent if n == name]


def message(kind, **fields):
    return SimpleNamespace(
        get_type=lambda: kind, get_srcSystem=lambda: 1, get_srcComponent=lambda: 1, **fields
    )


def heartbeat(armed=False, mode=19):
    flag = MAV.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0
    return message(
        'HEARTBEAT', autopilot=MAV.MAV_AUTOPILOT_ARDUPILOTMEGA, type=12, base_mode=flag,
        custom_mode=mode,
    )


def param_value(name, value):
    return message('PARAM_VALUE', param_id=name, param_value=value, param_type=4)


def link_step(attempts=2):
    values = dict(params_for_node(CONFIG), param_attempts=attempts, request_retry_s=1.0)
    logs = []
    link = ArduSubLink(DriverConfig.from_values(values), lambda lvl, text, key='': logs.append(
        (lvl, text)))
    link.opened()
    return link, logs


def test_the_link_step_arms_only_once_every_parameter_is_confirmed():
    link, _ = link_step()
    mav = Recorder()
    link.handle(heartbeat(), 0.0, 0.0)
    link.keep_up(mav, 0.0)
    reads = [args[2].decode() for args in mav.of('param_request_read_send')]
    assert sorted(reads) == sorted(link.ledger.targets)
    for name in reads:
        link.handle(param_value(name, 3.0 if name == 'RC_OVERRIDE_TIME' else 33.0), 0.1, 0.1)
    link.keep_up(mav, 0.1)
    sets = {args[2].decode(): args[3] for args in mav.of('param_set_send')}
    assert sets == link.ledger.targets
    assert not mav.of('command_long_send')[2:]  # the two SET_MESSAGE_INTERVALs only
    for name, value in sets.items():
        link.handle(param_value(name, value), 0.2, 0.2)
    assert link.session.params_applied
    link.keep_up(mav, 0.2)
    assert mav.of('command_long_send')[-1][2] == MAV.MAV_CMD_DO_SET_MODE


def test_the_link_step_neither_sets_the_mode_nor_arms_when_a_set_is_not_confirmed():
    link, logs = link_step(attempts=2)
    mav = Recorder()
    link.handle(heartbeat(), 0.0, 0.0)
    link.keep_up(mav, 0.0)
    for name in link.ledger.targets:
        link.handle(param_value(name, 3.0 if name == 'RC_OVERRIDE_TIME' else 33.0), 0.1, 0.1)
    for t in (0.1, 1.1, 2.1, 3.1, 4.1):  # heartbeats keep the link live; no echo of SERVO1
        link.handle(heartbeat(), t, t)
        for name, value in link.ledger.targets.items():
            if name != 'SERVO1_FUNCTION':
                link.handle(param_value(name, value), t, t)
        link.keep_up(mav, t)
    servo1 = [a for a in mav.of('param_set_send') if a[2] == b'SERVO1_FUNCTION']
    assert len(servo1) == 2
    commands = [a[2] for a in mav.of('command_long_send')]
    assert MAV.MAV_CMD_DO_SET_MODE not in commands
    assert MAV.MAV_CMD_COMPONENT_ARM_DISARM not in commands
    level, reason = link.session.status(4.1)
    assert level == 'error' and 'SERVO1_FUNCTION = 62 not confirmed' in reason
    assert [t for lvl, t in logs if lvl == 'error' and 'SERVO1_FUNCTION' in t]
    assert link.commanded_pwm(4.1) == link.pwm_map.neutral()


# ---------------------------------------------------------------------- against the stand-in
@pytest.fixture
def make(context, spin_until):
    yield from rigs(context, spin_until)


def test_a_lost_param_set_is_sent_again_and_confirmed(make):
    rig = make()
    ap = rig.autopilot
    ap.ignore_param_set('SERVO1_FUNCTION', times=1)
    assert rig.wait(rig.running, timeout=8.0), (rig.level(), ap.events)
    assert ap.sets_of('SERVO1_FUNCTION') == [62.0, 62.0]
    assert ('param ignored', 'SERVO1_FUNCTION', 62.0) in ap.events
    assert ap.param('SERVO1_FUNCTION') == 62 and ap.armed


def test_a_param_set_never_taken_is_an_error_naming_it_no_arming_neutral(make):
    rig = make('param_attempts:=3')
    ap = rig.autopilot
    ap.ignore_param_set('SERVO3_FUNCTION')
    assert rig.wait(lambda: 'not confirmed' in rig.level()[1], timeout=8.0), rig.level()
    assert rig.level()[0] == 'error' and 'SERVO3_FUNCTION = 64' in rig.level()[1]
    assert rig.wait(lambda: 'not confirmed' in rig.status.get(AUTOPILOT, (0, ''))[1], 3.0)
    assert len(ap.sets_of('SERVO3_FUNCTION')) == 3
    rig.send([20.0, 20.0, 20.0, 20.0])
    rig.spin(0.5)
    assert not ap.armed and not any(e[0] == 'arm' for e in ap.events)
    assert rig.odom == [] and all(v == 1500 for v in ap.rc_overrides[-1][11:15])
    assert len(ap.sets_of('SERVO3_FUNCTION')) == 3  # given up: no more PARAM_SETs
    # exit: the parameters it did change are restored, each confirmed
    rig.driver.destroy_node()
    rig.driver = None
    assert [ap.param(f'SERVO{n}_FUNCTION') for n in range(1, 5)] == [33, 34, 35, 36]
    assert ap.param('RC_OVERRIDE_TIME') == 3.0


def test_restores_on_exit_are_confirmed_and_sent_again_when_lost(make):
    rig = make()
    ap = rig.autopilot
    assert rig.wait(rig.running, timeout=8.0)
    ap.ignore_param_set('SERVO2_FUNCTION', times=1)  # the first restore is lost
    ap.ignore_param_set('SERVO4_FUNCTION')  # this one is never taken
    restored = rig.driver.counts['parameters restored']
    rig.driver.destroy_node()
    counts, rig.driver = rig.driver.counts, None
    assert ap.sets_of('SERVO2_FUNCTION')[-2:] == [34.0, 34.0] and ap.param('SERVO2_FUNCTION') == 34
    assert len(ap.sets_of('SERVO4_FUNCTION')) == 1 + 5  # the set-up's, then param_attempts
    assert ap.param('SERVO4_FUNCTION') == 65  # still passed through: reported, not hidden
    assert [ap.param(f'SERVO{n}_FUNCTION') for n in (1, 3)] == [33, 35]
    assert counts['parameters restored'] - restored == 4  # SERVO1..3 and RC_OVERRIDE_TIME
