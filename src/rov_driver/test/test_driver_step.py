"""The vehicle driver's step without ROS: navigation gate, thruster mapping, watchdog, rules."""

import math

import pytest
from ros_param_file import params_for_node
from rov_driver.driver_settings import build, check_topics, DEFAULT_DRIVER_FILE
from rov_driver.driver_step import DriverStep, ERROR, OK, WARN
from rov_driver.vehicle_driver import NavSample

V = params_for_node(DEFAULT_DRIVER_FILE)
TIMEOUT = V['command_timeout_s']
IDENTITY = (0.0, 0.0, 0.0, 1.0)


class Sent:
    def __init__(self) -> None:
        self.logs: list[tuple[str, str]] = []
        self.forced = 0

    def diagnostics(self) -> None:
        self.forced += 1

    def log(self, level: str, text: str) -> None:
        self.logs.append((level, text))


def make(**over):
    sent = Sent()
    step = DriverStep(*build(dict(V, **over)), 1.0, sent, '/rov/thrusters/cmd')
    return step, sent


def nav(t, q=IDENTITY, x=1.0):
    return NavSample(t, (x, 2.0, 0.0), q, (0.5, 0.0, 0.0), (0.0, 0.0, 0.1))


def test_a_sample_is_converted_or_rejected_with_its_reason():
    step, sent = make()
    state = step.on_nav(nav(10.0), now=10.0, wall=0.0)
    assert state is not None and (state.x, state.y, state.u, state.r) == (1.0, 2.0, 0.5, 0.1)
    assert step.on_nav(nav(10.0), now=10.0, wall=0.1) is None  # not newer
    assert step.on_nav(nav(11.0, q=(0.0, 0.0, 0.0, 2.0)), now=11.0, wall=0.2) is None
    assert step.on_nav('no pose', now=11.0, wall=0.3) is None
    assert step.odom_forwarded == 1 and step.rejected_odometry == 2
    assert step.rejected_quaternions == 1
    assert len([lv for lv, _ in sent.logs if lv == 'warn']) == 1  # throttled


def test_commands_map_to_channels_and_a_bad_one_keeps_the_last_output():
    step, sent = make()
    out = step.on_command([0.0, 0.0, 0.0, 0.0], wall=0.0)
    assert out is not None and out.tolist() == [0.0] * V['channel_count']
    assert sent.forced == 1  # the first command: WARN 'no command yet' -> OK at once
    assert step.on_command([1.0, math.nan, 0.0, 0.0], wall=0.01) is None
    assert step.rejected_commands == 1 and step.outputs_published == 1
    assert step.command_report()[0] == OK


def test_the_watchdog_gives_neutral_until_commands_return():
    step, sent = make()
    out = step.on_tick(wall=0.0)
    assert out is not None and step.command_report()[0] == WARN  # no command yet
    step.on_command([100.0, 0.0, 0.0, 0.0], wall=1.0)
    assert step.on_tick(wall=1.0 + TIMEOUT / 2) is None
    assert step.on_tick(wall=1.0 + 2 * TIMEOUT).tolist() == step.thruster_map.neutral().tolist()
    assert step.neutral and step.command_report()[0] == ERROR
    assert any(lv == 'error' for lv, _ in sent.logs)
    step.on_command([100.0, 0.0, 0.0, 0.0], wall=5.0)
    assert not step.neutral
    assert ('info', 'thruster commands returned: watchdog cleared') in sent.logs


def test_navigation_report_follows_the_input():
    step, _ = make()
    assert step.nav_report(stale=True)[0] == WARN
    assert step.nav_report(stale=False)[:2] == (OK, 'forwarding')


def test_topic_rules():
    check_topics(V)
    with pytest.raises(ValueError, match='nav_odom_topic'):
        check_topics(dict(V, nav_odom_topic=''))
    with pytest.raises(ValueError, match='contract topic'):
        check_topics(dict(V, thruster_output_topic='/rov/odom'))
