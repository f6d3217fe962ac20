"""
Intra-process delivery of the embedded runtime (rclpy_cyclonedds.intraprocess).

Samples between nodes of one Context bypass DDS but keep DDS/rclpy semantics (own copy per
subscription, no duplicates, QoS matching, history depth, transient local, raw bytes, counts,
order).
"""

import threading
import time

import pytest
from rov_msgs_py import msg, ros
from rov_msgs_py.serialization import serialize_message

pytestmark = pytest.mark.skipif(ros.BACKEND != 'dds', reason='embedded runtime internals')

RELIABLE = ros.QoSProfile(depth=10, reliability=ros.ReliabilityPolicy.RELIABLE)
BEST_EFFORT = ros.QoSProfile(depth=10, reliability=ros.ReliabilityPolicy.BEST_EFFORT)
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


def test_each_subscription_gets_its_own_copy_and_the_publisher_may_reuse_its_message(
    context, spin_until, spin_for
):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    first, second = [], []
    b.create_subscription(msg.Float64MultiArray, '/x', first.append, RELIABLE)
    b.create_subscription(msg.Float64MultiArray, '/x', second.append, RELIABLE)
    pub = a.create_publisher(msg.Float64MultiArray, '/x', RELIABLE)
    m = msg.Float64MultiArray(data=[1.0, 2.0])
    pub.publish(m)
    m.data = [9.0]  # reused after publish: the sample already sent must not change
    pub.publish(m)
    ex = _executor(context, a, b)
    assert spin_until(ex, lambda: len(first) == 2 and len(second) == 2)
    assert list(first[0].data) == [1.0, 2.0] and list(first[1].data) == [9.0]
    assert first[0] is not second[0]
    first[0].data = [5.0]
    assert list(second[0].data) == [1.0, 2.0]
    spin_for(ex, 0.2)
    assert len(first) == 2 and len(second) == 2  # no duplicate through DDS
    assert pub.get_subscription_count() == 2


def test_a_sample_reaches_local_and_other_context_subscribers_exactly_once(
    context, make_context, spin_until, spin_for
):
    other = make_context()
    a = ros.create_node('pub', context=context)
    local = ros.create_node('local', context=context)
    remote = ros.create_node('remote', context=other)
    got_local, got_remote = [], []
    local.create_subscription(msg.String, '/s', got_local.append, RELIABLE)
    remote.create_subscription(msg.String, '/s', got_remote.append, RELIABLE)
    pub = a.create_publisher(msg.String, '/s', RELIABLE)
    ex, ex_other = _executor(context, a, local), _executor(other, remote)
    assert spin_until(ex, lambda: pub.get_subscription_count() == 2, timeout=10.0)
    for i in range(3):
        pub.publish(msg.String(data=str(i)))
    assert spin_until(ex, lambda: len(got_local) == 3)
    assert spin_until(ex_other, lambda: len(got_remote) == 3)
    spin_for(ex, 0.2)
    spin_for(ex_other, 0.2)
    assert [m.data for m in got_local] == ['0', '1', '2']
    assert [m.data for m in got_remote] == ['0', '1', '2']


def test_requested_offered_rules_apply_locally(context, spin_until, spin_for):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    reliable_got, best_effort_got = [], []
    b.create_subscription(msg.String, '/q', reliable_got.append, RELIABLE)
    b.create_subscription(msg.String, '/q', best_effort_got.append, BEST_EFFORT)
    pub = a.create_publisher(msg.String, '/q', BEST_EFFORT)
    pub.publish(msg.String(data='x'))
    ex = _executor(context, a, b)
    assert spin_until(ex, lambda: len(best_effort_got) == 1)
    spin_for(ex, 0.2)
    assert reliable_got == []  # a reliable subscription does not match a best-effort publisher
    assert pub.get_subscription_count() == 1


def test_keep_last_depth_keeps_the_newest_samples(context, spin_until, spin_for):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    got = []
    b.create_subscription(msg.String, '/d', got.append, ros.QoSProfile(depth=2))
    pub = a.create_publisher(msg.String, '/d', 10)
    for i in range(5):
        pub.publish(msg.String(data=str(i)))
    ex = _executor(context, a, b)
    assert spin_until(ex, lambda: len(got) == 2)
    spin_for(ex, 0.1)
    assert [m.data for m in got] == ['3', '4']


def test_transient_local_late_joiner_gets_the_kept_samples_and_a_volatile_one_does_not(
    context, spin_until, spin_for
):
    a = ros.create_node('pub', context=context)
    pub = a.create_publisher(msg.String, '/latched', LATCHED)
    for i in range(3):
        pub.publish(msg.String(data=str(i)))
    b = ros.create_node('late', context=context)
    latched, volatile = [], []
    b.create_subscription(msg.String, '/latched', latched.append, LATCHED)
    b.create_subscription(msg.String, '/latched', volatile.append, RELIABLE)
    ex = _executor(context, a, b)
    assert spin_until(ex, lambda: len(latched) == 2)
    spin_for(ex, 0.1)
    assert [m.data for m in latched] == ['1', '2']  # the publisher's depth is 2
    assert volatile == []


def test_a_transient_local_subscription_does_not_match_a_volatile_publisher(context, spin_for):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    got = []
    b.create_subscription(msg.String, '/v', got.append, LATCHED)
    pub = a.create_publisher(msg.String, '/v', RELIABLE)
    pub.publish(msg.String(data='x'))
    spin_for(_executor(context, a, b), 0.2)
    assert got == [] and pub.get_subscription_count() == 0


def test_raw_subscription_gets_the_cdr_bytes_locally_and_from_another_context(
    context, make_context, spin_until
):
    other = make_context()
    a = ros.create_node('pub', context=context)
    local = ros.create_node('local', context=context)
    remote = ros.create_node('remote', context=other)
    got_local, got_remote = [], []
    local.create_subscription(msg.Float64MultiArray, '/raw', got_local.append, RELIABLE, raw=True)
    remote.create_subscription(
        msg.Float64MultiArray, '/raw', got_remote.append, RELIABLE, raw=True
    )
    pub = a.create_publisher(msg.Float64MultiArray, '/raw', RELIABLE)
    ex, ex_other = _executor(context, a, local), _executor(other, remote)
    assert spin_until(ex, lambda: pub.get_subscription_count() == 2, timeout=10.0)
    m = msg.Float64MultiArray(data=[0.5, -1.25])
    pub.publish(m)
    assert spin_until(ex, lambda: got_local) and spin_until(ex_other, lambda: got_remote)
    assert bytes(got_local[0]) == serialize_message(m) == bytes(got_remote[0])


def test_publisher_count_of_a_subscription_includes_local_publishers(context):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    sub = b.create_subscription(msg.String, '/c', lambda m: None, RELIABLE)
    assert sub.get_publisher_count() == 0
    pub = a.create_publisher(msg.String, '/c', RELIABLE)
    assert sub.get_publisher_count() == 1
    a.destroy_publisher(pub)
    assert sub.get_publisher_count() == 0


def test_samples_wait_for_a_node_added_later_and_destroyed_subscriptions_get_nothing(
    context, spin_until, spin_for
):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    got, dropped = [], []
    b.create_subscription(msg.String, '/w', got.append, RELIABLE)
    gone = b.create_subscription(msg.String, '/w', dropped.append, RELIABLE)
    pub = a.create_publisher(msg.String, '/w', RELIABLE)
    pub.publish(msg.String(data='early'))
    b.destroy_subscription(gone)
    ex = _executor(context, a)
    spin_for(ex, 0.1)
    assert got == []
    ex.add_node(b)
    assert spin_until(ex, lambda: got)
    assert got[0].data == 'early' and dropped == []


def test_publish_from_another_thread_wakes_a_blocked_spin(context):
    a = ros.create_node('pub', context=context)
    b = ros.create_node('sub', context=context)
    got = []
    b.create_subscription(msg.String, '/t', got.append, RELIABLE)
    pub = a.create_publisher(msg.String, '/t', RELIABLE)
    ex = _executor(context, b)
    timer = threading.Timer(0.2, lambda: pub.publish(msg.String(data='late')))
    timer.start()
    t0 = time.monotonic()
    ex.spin_once(timeout_sec=5.0)
    timer.join()
    assert [m.data for m in got] == ['late']
    assert time.monotonic() - t0 < 2.0
