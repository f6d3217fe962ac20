"""rov_msgs_py.convert and rov_msgs_py.qos."""

import copy
import math

import numpy as np
import pytest
from rov_msgs_py import convert, msg, qos, ros


@pytest.mark.parametrize('yaw', [0.0, 0.3, -1.2, math.pi - 1e-9, -math.pi + 1e-9, 2.5])
def test_yaw_quaternion_round_trip(yaw):
    q = convert.yaw_to_quaternion(yaw)
    assert isinstance(q, msg.Quaternion)
    assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0)
    assert math.isclose(convert.quaternion_to_yaw(q), yaw, abs_tol=1e-12)


def test_yaw_wraps_into_pi():
    assert math.isclose(
        convert.quaternion_to_yaw(convert.yaw_to_quaternion(3 * math.pi / 2)), -math.pi / 2
    )


@pytest.mark.parametrize('t', [0.0, 1.5, 12345.000000001, 0.999999999, 1.9999999996])
def test_stamp_round_trip(t):
    s = convert.sec_to_stamp(t)
    assert isinstance(s, msg.Time) and 0 <= s.nanosec < 1_000_000_000
    assert abs(convert.stamp_to_sec(s) - t) <= 1e-9 * max(1.0, t) + 5e-10


def test_odometry_round_trip_and_frames():
    rng = np.random.default_rng(1)
    for _ in range(50):
        t = float(rng.uniform(0, 1000))
        x1 = np.array([rng.normal(), rng.normal(), rng.uniform(-math.pi, math.pi)])
        x2 = rng.normal(size=3)
        m = convert.state_to_odometry(t, x1, x2)
        assert isinstance(m, msg.Odometry)
        assert m.header.frame_id == 'world' and m.child_frame_id == 'base_link'
        t2, y1, y2 = convert.odometry_to_state(m)
        assert abs(t2 - t) < 1e-8
        np.testing.assert_allclose(y1, x1, atol=1e-12)
        np.testing.assert_allclose(y2, x2, atol=1e-12)


def test_twist_is_in_body_frame():
    # heading +90 deg, moving along world +y at 1 m/s = body surge +1 m/s
    m = convert.state_to_odometry(0.0, [0.0, 0.0, math.pi / 2], [0.0, 1.0, 0.2])
    assert math.isclose(m.twist.twist.linear.x, 1.0, abs_tol=1e-12)
    assert math.isclose(m.twist.twist.linear.y, 0.0, abs_tol=1e-12)
    assert m.twist.twist.angular.z == 0.2


def test_array_msg_and_values():
    m = convert.array_msg(np.array([1, 2.5, 3]), labels=('a', 'b', 'c'))
    assert isinstance(m, msg.Float64MultiArray)
    assert m.layout.dim[0].label == 'a,b,c' and m.layout.dim[0].size == 3
    assert list(m.data) == [1.0, 2.5, 3.0]
    v = convert.array_values(m, expected_len=3)
    assert isinstance(v, np.ndarray) and v.dtype == float and list(v) == [1.0, 2.5, 3.0]
    with pytest.raises(ValueError, match='expected 4') as exc:
        convert.array_values(m, expected_len=4)
    assert '3' in str(exc.value)
    with pytest.raises(ValueError):
        convert.array_msg([1.0, 2.0], labels=['only_one'])
    assert len(convert.array_msg([]).data) == 0


def test_qos_profiles():
    assert qos.ODOM_QOS.reliability == ros.ReliabilityPolicy.BEST_EFFORT
    assert qos.ODOM_QOS.durability == ros.DurabilityPolicy.VOLATILE and qos.ODOM_QOS.depth == 5
    assert qos.ODOM_QOS == ros.qos_profile_sensor_data
    assert qos.sensor_qos(lockstep=True).reliability == ros.ReliabilityPolicy.RELIABLE
    assert (
        qos.COMMAND_QOS.reliability == ros.ReliabilityPolicy.RELIABLE
        and qos.COMMAND_QOS.depth == 10
    )
    assert (
        qos.LATCHED_QOS.durability == ros.DurabilityPolicy.TRANSIENT_LOCAL
        and qos.LATCHED_QOS.depth == 1
    )
    assert (
        qos.CLOCK_QOS.reliability == ros.ReliabilityPolicy.BEST_EFFORT and qos.CLOCK_QOS.depth == 1
    )


def test_record_stream_sends_the_ring_then_batches_then_the_rest_at_the_end():
    from rov_msgs_py.records import RECORD_BATCH_ROWS, RecordStream

    rs = RecordStream(3)
    assert rs.add((0,), False, False) == [] and rs.add((1,), False, False) == []
    assert rs.add((2,), True, False) == [[(0,), (1,), (2,)]]  # the ring at the first active row
    sent = [rs.add((k,), True, False) for k in range(3, 3 + RECORD_BATCH_ROWS)]
    assert sent[:-1] == [[]] * (RECORD_BATCH_ROWS - 1) and sent[-1] == [
        [(k,) for k in range(3, 3 + RECORD_BATCH_ROWS)]
    ]
    assert rs.add((100,), True, True) == [[(100,)]]  # live: at once
    assert rs.add((101,), True, False) == []
    assert rs.add((102,), False, False) == [[(101,)]] and not rs.recording  # the rest at the end
    assert rs.rows_sent == 3 + RECORD_BATCH_ROWS + 2


def test_array_publisher_builds_the_layout_once_and_checks_the_length():
    from rov_msgs_py.convert import array_values, ArrayPublisher

    class Sink:
        topic_name = '/x'

        def __init__(self):
            self.sent = []

        def publish(self, m):
            # as a real publisher: the message is serialized (or copied) before publish returns
            self.sent.append(copy.deepcopy(m))

    sink = Sink()
    pub = ArrayPublisher(sink, ('a', 'b'))
    pub.publish([1, 2.5])
    pub.publish((3.0, 4.0))
    assert [array_values(m, 2).tolist() for m in sink.sent] == [[1.0, 2.5], [3.0, 4.0]]
    assert sink.sent[0].layout.dim[0].label == 'a,b' and sink.sent[0].layout.dim[0].size == 2
    assert pub.topic_name == '/x'
    with pytest.raises(ValueError, match='3 values for a layout of 2'):
        pub.publish([1.0, 2.0, 3.0])
