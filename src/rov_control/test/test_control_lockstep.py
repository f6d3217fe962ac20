"""
rov_control.lockstep.LockstepSchedule without middleware.

The orders of arrival rclpy's executor produces (command before odometry, odometry before command,
commands running ahead, duplicates, timeouts, overruns).
"""

import pytest
from rov_control.lockstep import LockstepSchedule
from rov_msgs_py.codecs import FddCommand

DT = 0.005
W = (1.0, 1.0, 1.0, 1.0)


def cmd(stamp, hold=False):
    return FddCommand(stamp, hold, False, 0.0, 0.0, 0.0, 0.0, W)


def steps(ready):
    """(t, stamp of the command in force) of each released step."""
    return [(r.t, None if r.command is None else r.command.stamp) for r in ready]


def t(k):
    return round(k * DT, 9)


@pytest.fixture
def sched():
    return LockstepSchedule(lag=1, wait=True, timeout_s=1.0)


def test_before_any_command_steps_run_at_once_without_a_command(sched):
    assert steps(sched.on_odometry(t(0), 's0', now=0.0)) == [(t(0), None)]
    assert steps(sched.on_odometry(t(1), 's1', now=0.0)) == [(t(1), None)]
    assert not sched.waiting


def test_command_before_odometry_then_odometry_before_command(sched):
    assert sched.on_command(cmd(-1.0)) == []  # start-up command, nothing waits
    assert steps(sched.on_odometry(t(0), 's0', now=0.0)) == [(t(0), -1.0)]
    # odom_1 before the answer to step 0: it waits
    assert sched.on_odometry(t(1), 's1', now=0.0) == [] and sched.waiting
    assert sched.required_stamp == t(0)
    ready = sched.on_command(cmd(t(0), hold=True))
    assert steps(ready) == [(t(1), t(0))] and ready[0].sample == 's1' and ready[0].command.hold
    assert not sched.waiting and sched.in_force.stamp == t(0)
    # the answer to step 1 before odom_2: odom_2 runs at once with it
    assert sched.on_command(cmd(t(1))) == []
    assert steps(sched.on_odometry(t(2), 's2', now=0.0)) == [(t(2), t(1))]


def test_commands_running_ahead_stay_queued_until_their_step(sched):
    sched.on_command(cmd(-1.0))
    sched.on_odometry(t(0), 's0', now=0.0)
    for k in range(3):  # answers to steps 0, 1, 2 all arrive first
        sched.on_command(cmd(t(k)))
    assert steps(sched.on_odometry(t(1), 's1', now=0.0)) == [(t(1), t(0))]
    assert steps(sched.on_odometry(t(2), 's2', now=0.0)) == [(t(2), t(1))]
    assert steps(sched.on_odometry(t(3), 's3', now=0.0)) == [(t(3), t(2))]
    assert sched.newest_stamp == t(2)


def test_a_lag_of_two_applies_the_answer_to_step_k_minus_2():
    sched = LockstepSchedule(lag=2, wait=True, timeout_s=1.0)
    sched.on_command(cmd(-1.0))
    assert steps(sched.on_odometry(t(0), 0, now=0.0)) == [(t(0), -1.0)]
    assert steps(sched.on_odometry(t(1), 1, now=0.0)) == [
        (t(1), -1.0)
    ]  # fewer than L steps: no wait
    assert sched.on_odometry(t(2), 2, now=0.0) == []  # needs the answer to step 0
    # answers 0 and 1 at once: releases step 2 with the newest command answering a step <= t_0
    # (none yet: the start-up one stays in force)
    assert steps(sched.on_command(cmd(t(1)))) == [(t(2), -1.0)]
    assert steps(sched.on_odometry(t(3), 3, now=0.0)) == [(t(3), t(1))]


def test_a_re_published_sample_is_a_repeat_but_a_new_state_or_stamp_is_not(sched):
    assert not sched.is_repeat(0.0, [1.0, 2.0, 0.1], [0.0, 0.0, 0.0])
    assert sched.is_repeat(0.0, [1.0, 2.0, 0.1], [0.0, 0.0, 0.0])
    assert not sched.is_repeat(0.0, [1.0, 2.0, 0.2], [0.0, 0.0, 0.0])
    assert not sched.is_repeat(DT, [1.0, 2.0, 0.2], [0.0, 0.0, 0.0])


def test_a_missing_answer_times_out_on_the_wall_clock_with_the_last_command(sched):
    sched.on_command(cmd(-1.0))
    sched.on_odometry(t(0), 's0', now=10.0)
    assert sched.on_odometry(t(1), 's1', now=10.0) == []
    assert sched.poll(now=10.5) == [] and sched.waiting
    assert steps(sched.poll(now=11.0)) == [(t(1), -1.0)]
    assert sched.timeouts == 1 and not sched.waiting
    assert sched.poll(now=20.0) == []
    # a late answer is queued, not a second release of step 1
    assert sched.on_command(cmd(t(0))) == []
    assert sched.on_odometry(t(2), 's2', now=20.0) == []  # still needs the answer to step 1


def test_new_odometry_while_a_step_waits_drops_the_waiting_one_and_computes_the_new(sched):
    sched.on_command(cmd(-1.0))
    sched.on_odometry(t(0), 's0', now=0.0)
    sched.on_odometry(t(1), 's1', now=0.0)
    assert sched.waiting
    ready = sched.on_odometry(t(2), 's2', now=0.0)
    # the plant stepped without our answer: step 1 is dropped (its command would step the plant
    # once more), step 2 is computed at once: exactly one command per plant step
    assert [(r.t, r.sample) for r in ready] == [(t(2), 's2')]
    assert sched.overruns == 1 and not sched.waiting
    # the schedule goes on: step 3 waits for the answer to step 2 (lag 1), not to step 1
    assert sched.on_odometry(t(3), 's3', now=0.0) == [] and sched.waiting
    assert steps(sched.on_command(cmd(t(0)))) == []
    assert steps(sched.on_command(cmd(t(2)))) == [(t(3), t(2))]


def test_invalid_odometry_clears_the_steps_waited_for(sched):
    sched.on_command(cmd(-1.0))
    sched.on_odometry(t(0), 's0', now=0.0)
    sched.skip()  # no residual will answer step 0's successor
    assert steps(sched.on_odometry(t(2), 's2', now=0.0)) == [(t(2), -1.0)]


def test_without_waiting_steps_never_wait_but_commands_still_apply_at_their_step():
    sched = LockstepSchedule(lag=1, wait=False, timeout_s=1.0)
    sched.on_command(cmd(-1.0))
    sched.on_odometry(t(0), 's0', now=0.0)
    assert steps(sched.on_odometry(t(1), 's1', now=0.0)) == [(t(1), -1.0)]
    sched.on_command(cmd(t(0)))
    sched.on_command(cmd(t(1)))
    assert steps(sched.on_odometry(t(2), 's2', now=0.0)) == [(t(2), t(1))]


@pytest.mark.parametrize(
    'kwargs, match',
    [
        ({'lag': 0}, 'lag'),
        ({'lag': True}, 'lag'),
        ({'timeout_s': 0.0}, 'timeout'),
        ({'timeout_s': float('nan')}, 'timeout'),
    ],
)
def test_bad_settings_are_refused(kwargs, match):
    args = {'lag': 1, 'wait': True, 'timeout_s': 1.0, **kwargs}
    with pytest.raises(ValueError, match=match):
        LockstepSchedule(**args)


def test_stamp_order_drops_stale_odometry_and_resyncs_on_a_new_time_base():
    """
    Issue 14: only odometry newer than the newest is computed.

    a stamp over resync_s behind is a restarted vehicle: the schedule starts again (nothing
    waits, old commands dropped, W_hat kept).
    """
    from rov_msgs_py.stamp_order import NEW, RESYNC, STALE

    s = LockstepSchedule(lag=1, wait=True, timeout_s=1.0, resync_s=1.0)
    s.on_command(cmd(-1.0))
    assert s.check_stamp(100.0) == NEW
    s.on_odometry(100.0, 's0', now=0.0)
    s.on_command(cmd(200.0))  # a command of the old time base, running ahead
    assert s.check_stamp(100.0) == STALE and s.check_stamp(99.5) == STALE and s.stale == 2
    assert s.check_stamp(100.0 + DT) == NEW
    assert steps(s.on_odometry(100.0 + DT, 's1', now=0.0)) == [
        (100.0 + DT, -1.0)
    ]  # 200 s stays queued
    assert s.check_stamp(0.0) == RESYNC
    assert s.required_stamp is None and not s.waiting and s.newest_stamp == float('-inf')
    assert s.in_force.stamp == -1.0  # the command in force (its W_hat) stays
    assert steps(s.on_odometry(0.0, 'r0', now=0.0)) == [
        (0.0, -1.0)
    ]  # the queued 200 s one was dropped


def test_no_step_waits_while_the_fdd_link_is_unavailable():
    from rov_control.fdd_link import FddLink

    link = FddLink(timeout_s=1.0, now=0.0)
    s = LockstepSchedule(lag=1, wait=True, timeout_s=1.0, resync_s=1.0, link=link)
    s.on_command(cmd(-1.0))
    s.on_odometry(t(0), 's0', now=0.0)
    assert s.on_odometry(t(1), 's1', now=0.0) == [] and s.waiting  # waits for the answer to step 0
    assert steps(s.poll(now=1.0)) == [(t(1), -1.0)]
    assert link.on_step(now=1.5) and not link.available  # no command for 1.5 s
    assert steps(s.on_odometry(t(2), 's2', now=1.5)) == [(t(2), -1.0)]  # computed at once
    assert not link.on_command(now=1.6) or link.available  # the next command: available
    assert s.on_odometry(t(3), 's3', now=1.6) == [] and s.waiting  # waits again
