"""
Pure pieces of issue 14's node side.

Restart policy, stamp order, FDD link, link schedule, and a child started with die_with_parent
dying with its parent.
"""

import subprocess
import sys
import time

import pytest
from rov_bringup.restarts import RestartPolicy
from rov_control.fdd_link import FddLink
from rov_msgs_py.stamp_order import NEW, RESYNC, STALE, StampOrder
from rov_scenario.scenario import ControllerTiming, OdometryTiming
from rov_sim.link_schedule import LinkSchedule
from rov_sim.sensor_link import CommandLink, SensorLink


def test_restart_policy_restarts_a_crash_a_bounded_number_of_times():
    pol = RestartPolicy(max_restarts=2, backoff_s=0.5)
    d = pol.on_exit('detector_node', -9, 10.0)
    assert d.action == 'restart' and d.at == 10.5 and 'restart 1 of 2' in d.message
    assert pol.on_exit('detector_node', 1, 11.0).action == 'restart'
    d = pol.on_exit('detector_node', -9, 12.0)
    assert d.action == 'give_up' and 'giving up' in d.message
    assert pol.on_exit('controller_node', -9, 12.0).action == 'restart'  # counted per node
    assert pol.total == 3


def test_restart_policy_simulator_exit_0_completes_the_run():
    pol = RestartPolicy()
    assert pol.on_exit('sim_node', 0, 1.0).action == 'complete'
    assert pol.on_exit('sim_node', -9, 1.0).action == 'restart'
    assert (
        pol.on_exit('controller_node', 0, 1.0).action == 'restart'
    )  # a node that stops on its own crashed
    with pytest.raises(ValueError):
        RestartPolicy(max_restarts=-1)


def test_stamp_order_drops_late_samples_and_resynchronises_on_a_new_time_base():
    order = StampOrder(resync_s=1.0)
    assert [order.check(t) for t in (0.0, 0.005, 0.005, 0.0, 0.010)] == [
        NEW,
        NEW,
        STALE,
        STALE,
        NEW,
    ]
    assert order.stale == 2
    assert order.check(1000.0) == NEW
    assert order.check(999.5) == STALE
    assert order.check(0.0) == RESYNC and order.resyncs == 1  # a restarted simulator
    assert order.check(0.005) == NEW
    with pytest.raises(ValueError):
        StampOrder(0.0)


def test_fdd_link_unavailable_only_while_steps_go_unanswered():
    link = FddLink(timeout_s=2.0, now=0.0)
    assert not link.on_step(1.0) and link.available
    assert link.on_command(1.5) is False
    assert not link.on_step(3.4)  # 1.9 s since the last command
    assert link.on_step(3.6) and not link.available and link.outages == 1
    assert not link.on_step(10.0)  # reported once
    assert link.on_command(10.1) and link.available


def _schedule(**odometry):
    timing = OdometryTiming(
        **{
            **{
                'dropout_rate': 0.0,
                'burst_rate_hz': 0.0,
                'burst_length_s': 0.0,
                'latency_s': 0.0,
                'jitter_s': 0.0,
                'reorder_rate': 0.0,
                'reorder_delay_s': 0.0,
            },
            **odometry,
        }
    )
    ctl = ControllerTiming(command_delay_s=0.0, command_jitter_s=0.0)
    return LinkSchedule(SensorLink(timing, 3), CommandLink(ctl, 3), [0.0] * 4)


def test_link_schedule_perfect_is_the_plain_lockstep():
    s = _schedule()
    assert s.perfect
    for k in range(5):
        assert s.outputs(k * 0.005, k * 0.005, k) == [k] and s.expected == 1
        assert s.answered(k * 0.005, [float(k)] * 4)
        assert s.command(k * 0.005) == [float(k)] * 4


def test_link_schedule_lossy_never_waits_for_a_dropped_sample():
    s = _schedule(dropout_rate=0.5)
    delivered = expected = 0
    for k in range(400):
        out = s.outputs(k * 0.005, k * 0.005, k)
        delivered += len(out)
        expected += s.expected
        assert s.expected == len(out) <= 1  # no delay: a sample is out at its step or lost
        for _ in range(s.expected):
            s.answered(k * 0.005, [1.0] * 4)
        assert s.expected == 0
    assert 120 < delivered < 280 and expected == delivered


def test_link_schedule_counts_only_fresh_samples_as_answered():
    s = _schedule(reorder_rate=0.2, reorder_delay_s=0.012)
    answers = 0
    for k in range(1000):
        s.outputs(k * 0.005, k * 0.005, k)
        answers += s.expected
    assert s.stale > 0 and answers + s.stale == s.odometry.stats.delivered


def test_a_child_started_with_die_with_parent_dies_with_a_sigkilled_parent(tmp_path):
    pidfile = tmp_path / 'child.pid'
    code = (
        'import subprocess, sys, time\n'
        'from rov_bringup.restarts import die_with_parent\n'
        'c = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"], '
        'start_new_session=True, '
        'preexec_fn=die_with_parent())\n'
        f'open({str(pidfile)!r}, "w").write(str(c.pid))\n'
        'time.sleep(60)\n'
    )
    parent = subprocess.Popen([sys.executable, '-c', code])
    deadline = time.monotonic() + 30.0
    while not (pidfile.exists() and pidfile.read_text()) and time.monotonic() < deadline:
        time.sleep(0.05)
    child = int(pidfile.read_text())
    assert _alive(child)
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 10.0
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(child)


def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as fh:
            return fh.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False
