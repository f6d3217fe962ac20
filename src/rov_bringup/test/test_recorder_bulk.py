"""
The recorder's bulk decoding (rov_msgs_py.cdr_columns) gives the floats of per-message decoding.

Equality is bitwise (shape, dtype and bytes, so NaN, -0.0 and last-bit differences count): the
cdr_columns functions against deserialize_message on hand-made samples, and GraphRecorder.record()
against the per-message row building the recorder used before, fed the same byte stream.
"""

import collections
import functools
import math

import numpy as np
import pytest
from rov_msgs_py import cdr_columns, convert, topics
from rov_msgs_py.msg import (
    Clock,
    DiagnosticArray,
    DiagnosticStatus,
    Float64MultiArray,
    KeyValue,
    Odometry,
    PoseStamped,
    Time,
    WrenchStamped,
)
from rov_msgs_py.serialization import deserialize_message, serialize_message

DECODE_ARRAY = functools.partial(deserialize_message, msg_type=Float64MultiArray)
DECODE_ODOMETRY = functools.partial(deserialize_message, msg_type=Odometry)
DECODE_POSE = functools.partial(deserialize_message, msg_type=PoseStamped)
HAVE_BIG_ENDIAN = hasattr(Float64MultiArray, '_cdr_encode_be')
"""The embedded codec also writes big-endian CDR (rclpy's classes do not)."""


def assert_bits_equal(a, b, what=''):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype, (
        f'{what}: {a.shape} {a.dtype} vs {b.shape} {b.dtype}'
    )
    if a.tobytes() != b.tobytes():
        bits_a = np.frombuffer(a.tobytes(), dtype=np.uint8).reshape(a.size, a.itemsize)
        bits_b = np.frombuffer(b.tobytes(), dtype=np.uint8).reshape(b.size, b.itemsize)
        differ = np.flatnonzero(np.any(bits_a != bits_b, axis=1))
        pytest.fail(
            f'{what}: {len(differ)} of {a.size} values not bit-equal, first at flat index '
            f'{differ[0]}: '
            f'{a.ravel()[differ[0]]!r} vs {b.ravel()[differ[0]]!r}'
        )


def big_endian(msg) -> bytes:
    """Return the message's CDR bytes, big endian."""
    data = type(msg)._cdr_encode_be(msg)
    assert data[:2] == b'\x00\x00'
    return data


def array_sample(values, labels=None) -> bytes:
    return serialize_message(convert.array_msg(values, labels))


def odometry_sample(
    rng, frame_id='world', child_frame_id='base_link', quaternion=None
) -> Odometry:
    m = Odometry()
    m.header.stamp = Time(
        sec=int(rng.integers(-5, 2_000_000_000)), nanosec=int(rng.integers(0, 1_000_000_000))
    )
    m.header.frame_id = frame_id
    m.child_frame_id = child_frame_id
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = (
        float(v) for v in rng.normal(size=3)
    )
    q = (
        rng.normal(size=4) if quaternion is None else quaternion
    )  # not unit: yaw's formula still applies
    (
        m.pose.pose.orientation.x,
        m.pose.pose.orientation.y,
        m.pose.pose.orientation.z,
        m.pose.pose.orientation.w,
    ) = (float(v) for v in q)
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = (
        float(v) for v in rng.normal(size=3)
    )
    m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z = (
        float(v) for v in rng.normal(size=3)
    )
    return m


def pose_sample(rng, frame_id='world', quaternion=None) -> PoseStamped:
    m = PoseStamped()
    m.header.stamp = Time(
        sec=int(rng.integers(0, 200)), nanosec=int(rng.integers(0, 1_000_000_000))
    )
    m.header.frame_id = frame_id
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (
        float(v) for v in rng.normal(size=3)
    )
    q = rng.normal(size=4) if quaternion is None else quaternion
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = (
        float(v) for v in q
    )
    return m


def odometry_per_message(samples) -> np.ndarray:
    rows = []
    for s in samples:
        m = deserialize_message(s, Odometry)
        rows.append(
            [
                convert.stamp_to_sec(m.header.stamp),
                m.pose.pose.position.x,
                m.pose.pose.position.y,
                convert.quaternion_to_yaw(m.pose.pose.orientation),
                m.twist.twist.linear.x,
                m.twist.twist.linear.y,
                m.twist.twist.angular.z,
            ]
        )
    return np.array(rows, dtype=float).reshape(len(rows), 7)


def pose_per_message(samples) -> np.ndarray:
    rows = []
    for s in samples:
        m = deserialize_message(s, PoseStamped)
        rows.append(
            [
                convert.stamp_to_sec(m.header.stamp),
                m.pose.position.x,
                m.pose.position.y,
                convert.quaternion_to_yaw(m.pose.orientation),
            ]
        )
    return np.array(rows, dtype=float).reshape(len(rows), 4)


# --- cdr_columns against per-message decoding ---


def test_float64_multiarray_one_layout():
    rng = np.random.default_rng(0)
    values = rng.normal(size=(300, 6))
    values[3, 2] = float('nan')
    values[4] = [float('inf'), -float('inf'), -0.0, 5e-324, 1.7976931348623157e308, 0.0]
    samples = [array_sample(v, topics.LEGACY_RESIDUAL_LAYOUT) for v in values]
    out = cdr_columns.float64_multiarray_data(samples, DECODE_ARRAY)
    assert_bits_equal(out, np.array([list(DECODE_ARRAY(s).data) for s in samples]), 'data')
    assert_bits_equal(out, values, 'values')


def test_float64_multiarray_mixed_layouts_keep_the_order():
    rng = np.random.default_rng(1)
    samples, expected = [], []
    for i in range(200):
        kind = i % 5
        n = 6 if kind != 3 else 4
        v = rng.normal(size=n).tolist()
        if kind == 0:
            s = array_sample(v, topics.LEGACY_RESIDUAL_LAYOUT)
        elif kind == 1:
            s = array_sample(
                v, [f'label_{j}' * (i % 3 + 1) for j in range(n)]
            )  # other label lengths
        elif kind == 2:
            s = serialize_message(Float64MultiArray(data=v))  # no dims at all
        elif kind == 3:
            s = array_sample(v)  # another length
        else:
            m = convert.array_msg(v, topics.LEGACY_RESIDUAL_LAYOUT)
            s = big_endian(m) if HAVE_BIG_ENDIAN else serialize_message(m)
        samples.append(s)
        expected.append(v)
    with pytest.raises(ValueError):
        cdr_columns.float64_multiarray_data(samples, DECODE_ARRAY)
    six, index = cdr_columns.float64_multiarray_select(samples, DECODE_ARRAY, 6)
    assert index.tolist() == [i for i in range(200) if i % 5 != 3]
    assert_bits_equal(six, np.array([expected[i] for i in index.tolist()]), 'six')
    four, index = cdr_columns.float64_multiarray_select(samples, DECODE_ARRAY, 4)
    assert index.tolist() == list(range(3, 200, 5))
    assert_bits_equal(
        four, np.array([list(DECODE_ARRAY(samples[i]).data) for i in range(3, 200, 5)]), 'four'
    )
    none, index = cdr_columns.float64_multiarray_select(samples, DECODE_ARRAY, 7)
    assert none.shape == (0, 7) and index.shape == (0,)


def test_float64_multiarray_many_layouts_and_empty_data():
    """More layouts than bulk passes (the rest per message), empty data arrays, empty input."""
    samples = [array_sample([float(i), 2.0], [f'{"x" * i}', 'y']) for i in range(40)]
    out = cdr_columns.float64_multiarray_data(samples, DECODE_ARRAY)
    assert_bits_equal(out, np.array([[float(i), 2.0] for i in range(40)]), 'many layouts')
    empty_data = [array_sample([]), serialize_message(Float64MultiArray())]
    assert cdr_columns.float64_multiarray_data(empty_data, DECODE_ARRAY).shape == (2, 0)
    assert cdr_columns.float64_multiarray_data([], DECODE_ARRAY).shape == (0, 0)
    values, index = cdr_columns.float64_multiarray_select([], DECODE_ARRAY, 16)
    assert values.shape == (0, 16) and values.dtype == np.float64 and index.shape == (0,)


@pytest.mark.skipif(not HAVE_BIG_ENDIAN, reason='no big-endian encoder on this backend')
def test_float64_multiarray_big_endian_only():
    samples = [
        big_endian(convert.array_msg([1.5, float('nan'), -0.0], ['a', 'b', 'c'])) for _ in range(3)
    ]
    out = cdr_columns.float64_multiarray_data(samples, DECODE_ARRAY)
    assert_bits_equal(out, np.array([list(DECODE_ARRAY(s).data) for s in samples]), 'big endian')


def test_last_value_reader():
    n = len(topics.TRUTH_LAYOUT)
    last = cdr_columns.Float64MultiArrayLastValue(n, DECODE_ARRAY)
    rng = np.random.default_rng(2)
    for i in range(50):
        v = rng.normal(size=n).tolist()
        assert last(array_sample(v, topics.TRUTH_LAYOUT if i % 2 else None)) == v[-1]
    assert last(array_sample([1.0, 2.0])) is None
    if HAVE_BIG_ENDIAN:
        assert (
            last(big_endian(convert.array_msg([float(i) for i in range(n)], topics.TRUTH_LAYOUT)))
            == n - 1.0
        )
    assert math.isnan(last(array_sample([0.0] * (n - 1) + [float('nan')], topics.TRUTH_LAYOUT)))
    assert last(array_sample([])) is None


def test_leading_stamp():
    for sec, nanosec in ((0, 0), (12, 345_000_000), (1_700_000_000, 999_999_999), (-3, 5)):
        stamp = Time(sec=sec, nanosec=nanosec)
        expected = convert.stamp_to_sec(stamp)
        clock = Clock(clock=stamp)
        assert cdr_columns.leading_stamp(serialize_message(clock)) == expected
        if HAVE_BIG_ENDIAN:
            assert cdr_columns.leading_stamp(big_endian(clock)) == expected
        odom = Odometry()
        odom.header.stamp = stamp
        assert cdr_columns.leading_stamp(serialize_message(odom)) == expected
    assert (
        cdr_columns.leading_stamp(b'\x00\x07\x00\x00' + bytes(8)) is None
    )  # XCDR2: not read in place


def test_odometry_columns():
    rng = np.random.default_rng(3)
    msgs = [odometry_sample(rng) for _ in range(2000)]
    msgs[5] = odometry_sample(rng, quaternion=[float('nan'), 0.0, 0.1, 1.0])
    msgs[6] = odometry_sample(rng, quaternion=[0.0, 0.0, 0.0, 0.0])
    msgs[7] = odometry_sample(rng, quaternion=[0.0, 0.0, -0.0, -1.0])
    msgs[8] = convert.state_to_odometry(12.5, [1.0, 2.0, math.pi], [0.1, 0.2, 0.3])
    msgs[9] = odometry_sample(rng, frame_id='odom', child_frame_id='base_link_long_name')
    msgs[10] = odometry_sample(rng, frame_id='', child_frame_id='')
    samples = [serialize_message(m) for m in msgs]
    if HAVE_BIG_ENDIAN:
        samples[11] = big_endian(msgs[11])
    out = cdr_columns.odometry_columns(samples, DECODE_ODOMETRY)
    assert out.shape == (2000, len(cdr_columns.ODOMETRY_COLUMNS))
    assert_bits_equal(out, odometry_per_message(samples), 'odometry')
    assert cdr_columns.odometry_columns([], DECODE_ODOMETRY).shape == (0, 7)


def test_pose_stamped_columns():
    rng = np.random.default_rng(4)
    msgs = [pose_sample(rng, frame_id='world' if i % 7 else 'map') for i in range(1000)]
    msgs[3] = pose_sample(rng, quaternion=[0.0, 0.0, float('nan'), float('nan')])
    samples = [serialize_message(m) for m in msgs]
    if HAVE_BIG_ENDIAN:
        samples[4] = big_endian(msgs[4])
    out = cdr_columns.pose_stamped_columns(samples, DECODE_POSE)
    assert_bits_equal(out, pose_per_message(samples), 'pose')
    assert cdr_columns.pose_stamped_columns([], DECODE_POSE).shape == (0, 4)


def test_yaw_is_math_atan2_not_only_close():
    """Bit-equal to convert.quaternion_to_yaw where np.arctan2 (SIMD) may round otherwise."""
    rng = np.random.default_rng(5)
    msgs = [pose_sample(rng) for _ in range(5000)]
    out = cdr_columns.pose_stamped_columns([serialize_message(m) for m in msgs], DECODE_POSE)
    assert out[:, 3].tolist() == [convert.quaternion_to_yaw(m.pose.orientation) for m in msgs]


# --- GraphRecorder.record() against the per-message rows it built before ---


class PerMessageRows:
    """The recorder's previous per-message decoding and row building (the reference)."""

    def __init__(self):
        self.rows = {
            k: []
            for k in (
                'odom',
                'reference',
                'thrust',
                'residual',
                'command',
                'isolation',
                'w_hat',
                'truth',
            )
        }
        self.sim_time = 0.0
        self.time_origin = None
        self.handlers = {
            topics.CLOCK: (Clock, self._on_clock),
            topics.ODOM: (Odometry, self._on_odom),
            topics.THRUSTER_CMD: (Float64MultiArray, self._on_thrust),
            topics.RESIDUAL: (Float64MultiArray, self._on_residual),
            topics.SIM_TRUTH: (Float64MultiArray, self._on_truth),
            topics.REFERENCE: (PoseStamped, self._on_reference),
            topics.FDD_COMMAND: (Float64MultiArray, self._on_command),
            topics.ISOLATION: (Float64MultiArray, self._on_isolation),
        }

    def feed(self, topic, data):
        if topic in self.handlers:
            msg_type, handler = self.handlers[topic]
            handler(deserialize_message(data, msg_type))

    def _advance(self, t):
        if self.time_origin is None:
            self.time_origin = 0.0 if t < 1e6 else t
        self.sim_time = max(self.sim_time, t)

    def _on_clock(self, msg):
        self._advance(convert.stamp_to_sec(msg.clock))

    def _on_odom(self, msg):
        t, x1, x2 = convert.odometry_to_state(msg)
        self._advance(t)
        self.rows['odom'].append([t, *x1, *x2])

    def _on_thrust(self, msg):
        self.rows['thrust'].append([self.sim_time, *msg.data])

    def _on_residual(self, msg):
        d = list(msg.data)
        if len(d) == len(topics.RESIDUAL_LAYOUT):
            self.rows['residual'].append([d[-1], *d[:-1]])

    def _on_truth(self, msg):
        d = list(msg.data)
        if len(d) == len(topics.TRUTH_LAYOUT):
            self.rows['truth'].append([d[-1], *d[:-1]])
            self._advance(d[-1])

    def _on_reference(self, msg):
        self.rows['reference'].append(
            [
                convert.stamp_to_sec(msg.header.stamp),
                msg.pose.position.x,
                msg.pose.position.y,
                convert.quaternion_to_yaw(msg.pose.orientation),
            ]
        )

    def _on_command(self, msg):
        d = list(msg.data)
        if len(d) == len(topics.FDD_COMMAND_LAYOUT):
            self.rows['command'].append(d)
            self.rows['w_hat'].append([d[0], *d[7:11]])

    def _on_isolation(self, msg):
        d = list(msg.data)
        if len(d) == len(topics.ISOLATION_LAYOUT):
            self.rows['isolation'].append(d)

    def record(self, scenario, wall_time_s, c3, mass_diag):
        from rov_bringup.run_report import RunRecord, Series

        t0 = self.time_origin or 0.0

        def series(key, width, shift_columns=()):
            out = Series.from_rows(self.rows[key], width)
            out.t -= t0
            for c in shift_columns:
                out.v[:, c] -= t0
            return out

        n_cmd, n_iso = len(topics.FDD_COMMAND_LAYOUT) - 1, len(topics.ISOLATION_LAYOUT) - 1
        return RunRecord(
            scenario=scenario,
            wall_time_s=wall_time_s,
            odom=series('odom', 6),
            reference=series('reference', 3),
            thrust=series('thrust', 4),
            residual=series('residual', len(topics.RESIDUAL_LAYOUT) - 1),
            command=series('command', n_cmd, shift_columns=(2,)),
            isolation=series('isolation', n_iso, shift_columns=(0,)),
            w_hat=series('w_hat', 4),
            truth=series('truth', len(topics.TRUTH_LAYOUT) - 1) if self.rows['truth'] else None,
            c3=c3,
            mass_matrix_diag=tuple(mass_diag),
        )


def status_sample(phase: str) -> bytes:
    values = [
        KeyValue(key='phase', value=phase),
        KeyValue(key='decision', value='fault'),
        KeyValue(key='r1', value='0.1'),
    ]
    status = DiagnosticStatus(name=topics.SUPERVISOR_STATUS, message=phase, values=values)
    return serialize_message(DiagnosticArray(status=[status]))


def graph_stream(steps: int, origin: float, seed: int = 0) -> list[tuple[str, bytes]]:
    """
    Return (topic, CDR bytes) in the order a graph run delivers them.

    (topic, CDR bytes) in the order a graph run delivers them, with the odd ones the recorder must
    handle: residuals, commands and isolation results of another length, big-endian samples,
    another label, epoch stamps when origin > 0.
    """
    rng = np.random.default_rng(seed)
    out = []
    for k in range(steps):
        t = origin + 0.005 * k
        if k % 10 == 0:
            out.append((topics.CLOCK, serialize_message(Clock(clock=convert.sec_to_stamp(t)))))
        truth = convert.array_msg(
            rng.normal(size=len(topics.TRUTH_LAYOUT) - 1).tolist() + [t], topics.TRUTH_LAYOUT
        )
        out.append(
            (
                topics.SIM_TRUTH,
                big_endian(truth) if HAVE_BIG_ENDIAN and k == 7 else serialize_message(truth),
            )
        )
        odom = convert.state_to_odometry(t, rng.normal(size=3) * [5, 5, 3], rng.normal(size=3))
        out.append(
            (
                topics.ODOM,
                big_endian(odom) if HAVE_BIG_ENDIAN and k == 3 else serialize_message(odom),
            )
        )
        thrust = rng.normal(size=4) * 100
        if k == 11:
            thrust[1] = float('nan')
        out.append((topics.THRUSTER_CMD, array_sample(thrust, ('u1', 'u2', 'u3', 'u4'))))
        out.append((topics.WRENCH_CMD, serialize_message(WrenchStamped())))
        residual = rng.normal(size=len(topics.RESIDUAL_LAYOUT) - 1).tolist() + [t]
        if k % 17 == 5:
            out.append((topics.RESIDUAL, array_sample(residual[:-2])))  # another length: left out
        elif k % 13 == 4:
            out.append((topics.RESIDUAL, array_sample(residual)))  # no labels
        else:
            out.append((topics.RESIDUAL, array_sample(residual, topics.RESIDUAL_LAYOUT)))
        ref = pose_sample(rng)
        ref.header.stamp = convert.sec_to_stamp(t)
        out.append(
            (
                topics.REFERENCE,
                big_endian(ref) if HAVE_BIG_ENDIAN and k == 9 else serialize_message(ref),
            )
        )
        command = [
            t,
            float(k % 50 > 30),
            float(k % 50 > 35),
            t - 0.1,
            500.0,
            0.5,
            10.0,
            *rng.uniform(0.3, 1.0, size=4),
        ]
        out.append(
            (
                topics.FDD_COMMAND,
                array_sample(
                    command if k % 23 != 2 else command[:3],
                    topics.FDD_COMMAND_LAYOUT if k % 23 != 2 else None,
                ),
            )
        )
        out.append(
            (
                topics.ALLOCATION,
                array_sample(
                    rng.normal(size=len(topics.ALLOCATION_LAYOUT)), topics.ALLOCATION_LAYOUT
                ),
            )
        )
        if k % 40 == 0:
            out.append(
                (
                    topics.W_HAT,
                    array_sample(rng.uniform(0.3, 1.0, size=4), ('w1', 'w2', 'w3', 'w4')),
                )
            )
        if k % 25 == 0:
            out.append(
                (
                    topics.STATUS,
                    status_sample(('nominal', 'detected', 'deciding', 'nominal')[k // 25 % 4]),
                )
            )
        if k % 60 == 59:
            iso = [t, t - 1.0, 1.0, 0.1, 0.2, 0.3, 3.0, 1.0, 1.0, 0.7, 1.0, 1.0]
            out.append((topics.ISOLATION, array_sample(iso, topics.ISOLATION_LAYOUT)))
            out.append((topics.ISOLATION, array_sample(iso[:5])))  # another length: left out
    return out


def record_with(context, stream, record_truth=True):
    from rov_bringup.recorder import GraphRecorder

    recorder = GraphRecorder(None, record_truth=record_truth, context=context)
    try:
        callbacks = {sub.topic_name: sub.callback for sub in recorder.subscriptions}
        for topic, data in stream:
            if topic in callbacks:
                callbacks[topic](data)
        return recorder, recorder.record('test', 1.0, 0.5, (1.0, 2.0, 3.0))
    finally:
        recorder.destroy_node()


def assert_records_bit_equal(new, old):
    for name in (
        'odom',
        'reference',
        'thrust',
        'residual',
        'command',
        'isolation',
        'w_hat',
        'truth',
    ):
        a, b = getattr(new, name), getattr(old, name)
        if b is None:
            assert a is None, name
            continue
        assert_bits_equal(a.t, b.t, f'{name}.t')
        assert_bits_equal(a.v, b.v, f'{name}.v')
    assert (new.scenario, new.wall_time_s, new.c3, new.mass_matrix_diag) == (
        old.scenario,
        old.wall_time_s,
        old.c3,
        old.mass_matrix_diag,
    )


@pytest.mark.parametrize('origin', [0.0, 1_700_000_000.25])
def test_record_bit_equal_to_per_message_rows(context, origin):
    stream = graph_stream(400, origin)
    recorder, new = record_with(context, stream)
    reference = PerMessageRows()
    for topic, data in stream:
        reference.feed(topic, data)
    old = reference.record('test', 1.0, 0.5, (1.0, 2.0, 3.0))
    assert_records_bit_equal(new, old)
    assert (
        len(new.residual) < 400 and len(new.command) < 400 and len(new.isolation) == 6
    )  # filters applied
    assert (
        recorder.sim_time == reference.sim_time and recorder.time_origin == reference.time_origin
    )
    assert recorder.samples == len(stream) and recorder.clock_seen
    sent = collections.Counter(topic for topic, _ in stream)
    assert {t: n for t, n in recorder.counts.items() if n} == sent  # every sample, per topic
    assert [line.split('FDD phase ')[1].split('  ')[0] for line in recorder.status_log] == [
        '- -> nominal'
    ] + ['nominal -> detected', 'detected -> deciding', 'deciding -> nominal'] * 4
    assert 'decision fault' in recorder.status_log[3]


def test_record_without_truth_and_empty(context):
    stream = graph_stream(50, 0.0, seed=1)
    _, new = record_with(context, stream, record_truth=False)
    reference = PerMessageRows()
    for topic, data in stream:
        if topic != topics.SIM_TRUTH:
            reference.feed(topic, data)
    assert new.truth is None
    assert_records_bit_equal(new, reference.record('test', 1.0, 0.5, (1.0, 2.0, 3.0)))
    _, empty = record_with(context, [])
    assert_records_bit_equal(empty, PerMessageRows().record('test', 1.0, 0.5, (1.0, 2.0, 3.0)))


@pytest.mark.parametrize(
    'decision, isolated, shown',
    [('disturbance', 'none', None), ('invalid', '0', None), ('fault', '3', 'thruster 3')],
)
def test_a_decision_line_names_a_thruster_only_when_one_was_isolated(
    context, decision, isolated, shown
):
    """Status isolated_thruster 'none' (or a stale '0'): the progress line names no thruster."""
    from rov_bringup.recorder import GraphRecorder

    def sample(phase):
        values = [
            KeyValue(key='phase', value=phase),
            KeyValue(key='decision', value=decision),
            KeyValue(key='isolated_thruster', value=isolated),
        ]
        status = DiagnosticStatus(name=topics.SUPERVISOR_STATUS, message=phase, values=values)
        return serialize_message(DiagnosticArray(status=[status]))

    # the controller's statuses share the topic and carry no phase: never a phase line
    controller = serialize_message(
        DiagnosticArray(status=[DiagnosticStatus(name='rov_control: odometry', message='fresh')])
    )
    recorder = GraphRecorder(None, context=context)
    try:
        callbacks = {sub.topic_name: sub.callback for sub in recorder.subscriptions}
        for phase in ('nominal', 'deciding', 'nominal'):
            callbacks[topics.STATUS](sample(phase))
            callbacks[topics.STATUS](controller)
    finally:
        recorder.destroy_node()
    assert len(recorder.status_log) == 3 and 'fresh' not in ''.join(recorder.status_log)
    line = recorder.status_log[-1]
    assert f'decision {decision}' in line and 'thruster 0' not in line
    assert (shown in line) if shown else ('thruster' not in line)
