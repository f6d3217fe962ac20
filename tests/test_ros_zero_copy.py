"""
In-process delivery without encoding (issue 16).

A subscription of the same Context gets its own deep copy of the published message
(rclpy_cyclonedds.msgdef.copy_message), no CDR round trip; bytes are made only for raw
subscriptions, transient-local history and DDS readers, and DDS is
written only while a reader of another Context or process is matched.
"""

import pytest
from rov_msgs_py import msg, ros
from rov_msgs_py.serialization import serialize_message

pytestmark = pytest.mark.skipif(ros.BACKEND != 'dds', reason='embedded runtime internals')

RELIABLE = ros.QoSProfile(depth=10, reliability=ros.ReliabilityPolicy.RELIABLE)
LATCHED = ros.QoSProfile(
    depth=2,
    reliability=ros.ReliabilityPolicy.RELIABLE,
    durability=ros.DurabilityPolicy.TRANSIENT_LOCAL,
)


def _executor(context, *nodes):
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for n in nodes:
        ex.add_node(n)
    return ex


def _odometry(x):
    m = msg.Odometry()
    m.header.frame_id = 'world'
    m.pose.pose.position.x = x
    m.pose.covariance[0] = x
    return m


def test_a_callback_changing_its_message_does_not_change_another_subscriptions(
    context, spin_until
):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    seen = []

    def vandal(m):
        m.pose.pose.position.x = -1.0
        m.pose.covariance[0] = -1.0
        m.header.frame_id = 'changed'
        seen.append(('vandal', m))

    b.create_subscription(msg.Odometry, '/o', vandal, RELIABLE)
    b.create_subscription(msg.Odometry, '/o', lambda m: seen.append(('reader', m)), RELIABLE)
    pub = a.create_publisher(msg.Odometry, '/o', RELIABLE)
    sent = _odometry(2.5)
    pub.publish(sent)
    sent.pose.pose.position.x = 7.0  # the publisher reuses its message
    ex = _executor(context, a, b)
    assert spin_until(ex, lambda: len(seen) == 2)
    assert [who for who, _ in seen] == ['vandal', 'reader']  # the vandal ran first
    reader = seen[1][1]
    assert reader.pose.pose.position.x == 2.5 and reader.pose.covariance[0] == 2.5
    assert reader.header.frame_id == 'world'
    assert reader == _odometry(2.5) and reader is not sent


def test_no_dds_write_without_a_remote_reader_and_one_per_publish_with_one(
    context, make_context, spin_until, monkeypatch
):
    from rclpy_cyclonedds import node as runtime_node

    writes = []
    real_write = runtime_node.ddspy_write
    monkeypatch.setattr(
        runtime_node, 'ddspy_write', lambda ref, data: writes.append(data) or real_write(ref, data)
    )
    a = ros.create_node('pub', context=context)
    local = ros.create_node('local', context=context)
    got_local, got_remote, raw = [], [], []
    local.create_subscription(msg.Odometry, '/o', got_local.append, RELIABLE)
    local.create_subscription(msg.Odometry, '/o', raw.append, RELIABLE, raw=True)
    pub = a.create_publisher(msg.Odometry, '/o', RELIABLE)
    ex = _executor(context, a, local)
    pub.publish(_odometry(1.0))
    assert spin_until(ex, lambda: len(got_local) == 1 and len(raw) == 1)
    assert writes == []  # every reader is local
    assert raw == [serialize_message(_odometry(1.0))]
    other = make_context()
    remote = ros.create_node('remote', context=other)
    remote.create_subscription(msg.Odometry, '/o', got_remote.append, RELIABLE)
    ex_other = _executor(other, remote)
    assert spin_until(ex, lambda: pub.get_subscription_count() == 3, timeout=10.0)
    pub.publish(_odometry(2.0))
    assert spin_until(ex_other, lambda: len(got_remote) == 1)
    assert spin_until(ex, lambda: len(got_local) == 2)
    assert got_remote[0] == _odometry(2.0) and got_local[1] == _odometry(2.0)
    assert writes == [serialize_message(_odometry(2.0))]  # encoded once for DDS and raw
    remote.destroy_node()
    assert spin_until(ex, lambda: pub.get_subscription_count() == 2, timeout=10.0)
    pub.publish(_odometry(3.0))
    assert spin_until(ex, lambda: len(got_local) == 3)
    assert len(writes) == 1


def test_a_transient_local_sample_reaches_a_remote_reader_that_joins_later(
    context, make_context, spin_until
):
    a = ros.create_node('pub', context=context)
    pub = a.create_publisher(msg.String, '/latched', LATCHED)
    for text in ('a', 'b', 'c'):
        pub.publish(msg.String(data=text))
    other = make_context()
    late = ros.create_node('late', context=other)
    got = []
    late.create_subscription(msg.String, '/latched', got.append, LATCHED)
    ex_other = _executor(other, late)
    assert spin_until(ex_other, lambda: len(got) == 2, timeout=10.0)
    assert [m.data for m in got] == ['b', 'c']  # depth 2, through DDS


def test_the_copy_holds_what_a_cdr_round_trip_gives():
    import numpy as np
    from rclpy_cyclonedds.msgdef import copy_message
    from rov_msgs_py.serialization import deserialize_message

    m = msg.WrenchStamped()
    m.wrench.force.x = np.float64(0.1) * 3  # a float subclass, as numpy arithmetic gives
    m.header.frame_id = 'world'
    via_cdr = deserialize_message(serialize_message(m), msg.WrenchStamped)
    copied = copy_message(m)
    assert copied.wrench.force.x.__class__ is via_cdr.wrench.force.x.__class__ is float
    assert copied == via_cdr and copied.wrench is not m.wrench


def test_a_subscription_after_a_raw_one_still_gets_a_copy_not_a_decode(context, spin_until):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    raw, got = [], []
    b.create_subscription(msg.Odometry, '/o', raw.append, RELIABLE, raw=True)  # matched first
    b.create_subscription(msg.Odometry, '/o', got.append, RELIABLE)
    pub = a.create_publisher(msg.Odometry, '/o', RELIABLE)
    decodes = []
    real_decode = pub._decode
    pub._decode = lambda data: decodes.append(data) or real_decode(data)
    pub.publish(_odometry(4.0))
    assert spin_until(_executor(context, a, b), lambda: len(raw) == 1 and len(got) == 1)
    assert got[0] == _odometry(4.0) and decodes == []
    pub.publish(serialize_message(_odometry(5.0)))  # published as bytes: decoded once
    assert spin_until(_executor(context, a, b), lambda: len(got) == 2)
    assert got[1] == _odometry(5.0) and len(decodes) == 1
