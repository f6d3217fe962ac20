"""
Pairing by stamp (rov_fdd.node_common.StampSync), with the zero-order hold of the detector.

A real-time controller drops a late odometry sample without answering it, and its thrusters keep
the last command: the detector pairs such a sample with the last tau_c (detection.hold_s) instead
of leaving a gap that restarts its observer.
"""

import pytest
from rov_fdd.node_common import StampSync

DT = 0.005  # s; 200 Hz


def _feed(sync, events):
    """Feed (name, t, value) events; return the emitted (t, odom, wrench) in order."""
    out = []
    for name, t, value in events:
        for t_set, parts in sync.add(name, t, value):
            out.append((round(t_set, 6), parts['odom'], parts['wrench']))
    return out


def _held_sync(hold_s=0.5):
    return StampSync(('odom', 'wrench'), held=('wrench',), hold_s=hold_s)


def test_without_a_hold_an_unanswered_sample_is_dropped():
    sync = StampSync(('odom', 'wrench'))
    out = _feed(
        sync,
        [('odom', 1.0, 'x1'), ('wrench', 1.0, 'w1'), ('odom', 1.005, 'x2'), ('odom', 1.01, 'x3'),
         ('wrench', 1.01, 'w3')],
    )
    assert out == [(1.0, 'x1', 'w1'), (1.01, 'x3', 'w3')]
    assert (sync.dropped, sync.filled) == (1, 0)


def test_an_unanswered_sample_is_paired_with_the_wrench_in_force():
    sync = _held_sync()
    out = _feed(
        sync,
        [('odom', 1.0, 'x1'), ('wrench', 1.0, 'w1'), ('odom', 1.005, 'x2'), ('odom', 1.01, 'x3'),
         ('wrench', 1.01, 'w3')],
    )
    assert out == [(1.0, 'x1', 'w1'), (1.005, 'x2', 'w1'), (1.01, 'x3', 'w3')]
    assert (sync.dropped, sync.filled) == (0, 1)


def test_the_hold_lasts_hold_s_from_the_wrench_stamp_not_from_the_last_fill():
    sync = _held_sync(hold_s=0.02)
    events = [('odom', 1.0, 'x0'), ('wrench', 1.0, 'w0')]
    events += [('odom', 1.0 + k * DT, f'x{k}') for k in range(1, 8)]
    events += [('wrench', 1.0 + 7 * DT, 'w7')]
    out = _feed(sync, events)
    # 1.005 .. 1.02 are within 20 ms of the wrench at 1.0; 1.025 and 1.03 are not
    assert [t for t, _, _ in out] == [1.0, 1.005, 1.01, 1.015, 1.02, 1.035]
    assert all(w == 'w0' for t, _, w in out[1:5])
    assert (sync.filled, sync.dropped) == (4, 2)


def test_a_wrench_without_its_odometry_is_still_the_command_in_force():
    sync = _held_sync()
    out = _feed(
        sync,
        [('odom', 1.0, 'x1'), ('wrench', 1.0, 'w1'), ('wrench', 1.005, 'w2'),
         ('odom', 1.01, 'x3'), ('odom', 1.015, 'x4'), ('wrench', 1.015, 'w4')],
    )
    # the odometry of 1.005 was lost: nothing is emitted for it, but its wrench holds at 1.01
    assert out == [(1.0, 'x1', 'w1'), (1.01, 'x3', 'w2'), (1.015, 'x4', 'w4')]
    assert (sync.dropped, sync.filled) == (1, 1)


def test_a_lost_odometry_sample_is_never_filled():
    sync = StampSync(('odom', 'wrench'), held=('wrench',), hold_s=1.0)
    out = _feed(sync, [('wrench', 1.0, 'w1'), ('odom', 1.005, 'x2'), ('wrench', 1.005, 'w2')])
    assert out == [(1.005, 'x2', 'w2')]
    assert sync.dropped == 1


def test_a_new_time_base_forgets_the_wrench_in_force():
    sync = StampSync(('odom', 'wrench'), resync_s=5.0, held=('wrench',), hold_s=100.0)
    _feed(sync, [('odom', 100.0, 'x'), ('wrench', 100.0, 'w-old')])
    out = _feed(
        sync,
        [('odom', 1.0, 'a'), ('odom', 1.005, 'b'), ('wrench', 1.005, 'w-new')],
    )
    assert sync.resyncs == 1
    assert out == [(1.005, 'b', 'w-new')]  # 'a' is not paired with the old time base's wrench


def test_held_streams_must_be_paired_ones():
    with pytest.raises(ValueError, match='held streams'):
        StampSync(('odom', 'wrench'), held=('thrust',), hold_s=0.5)
    with pytest.raises(ValueError, match='held streams'):
        StampSync(('odom', 'wrench'), held=('odom', 'wrench'), hold_s=0.5)
