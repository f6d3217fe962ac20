"""
The three FDD nodes in-process (one executor).

Driven by a stand-in for the simulator and controller.
"""

import math
import time

import numpy as np
import pytest
from rov_fdd.detector_node import DetectorNode
from rov_fdd.isolator_node import IsolatorNode
from rov_fdd.supervisor_node import SupervisorNode
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.records import msg_rows, record_qos, rows_msgs
from rov_msgs_py.topics import (
    CONTROL_RECORD,
    CONTROL_RECORD_LAYOUT,
    FDD_COMMAND,
    FDD_COMMAND_LAYOUT,
    ISOLATION,
    ISOLATION_LAYOUT,
    LEGACY_RESIDUAL_LAYOUT,
    ODOM,
    RESIDUAL,
    RESIDUAL_LAYOUT,
    RESIDUAL_RECORD,
    RESIDUAL_RECORD_LAYOUT,
    STATUS,
    W_HAT,
    WRENCH_CMD,
)

DT = 0.005


def wrench(t, tau):
    m = msg.WrenchStamped()
    m.header.stamp = convert.sec_to_stamp(t)
    m.header.frame_id = 'world'
    m.wrench.force.x, m.wrench.force.y, m.wrench.torque.z = (float(v) for v in tau)
    return m


class Driver:
    def __init__(self, context, node, spin_until):
        self.node = node
        self.d = ros.create_node('fdd_driver', context=context)
        self.ex = ros.executors.SingleThreadedExecutor(context=context)
        self.ex.add_node(node)
        self.ex.add_node(self.d)
        self.spin_until = spin_until
        self.got = {}

    def pub(self, msg_type, topic, q=qos.COMMAND_QOS):
        return self.d.create_publisher(msg_type, topic, q)

    def sub(self, msg_type, topic, q=qos.COMMAND_QOS, name=None):
        store = self.got.setdefault(name or topic, [])
        self.d.create_subscription(msg_type, topic, store.append, q)
        return store

    def connected(self, *pubs):
        assert self.spin_until(
            self.ex, lambda: all(p.get_subscription_count() >= 1 for p in pubs), timeout=10.0
        )

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.d.destroy_node()


def test_detector_node_pairs_by_stamp_and_reports_bad_input_as_nan(context, spin_until):
    node = DetectorNode(context=context, cli_args=['--ros-args', '-p', 'detection.warmup_s:=0.1'])
    dr = Driver(context, node, spin_until)
    residuals = dr.sub(msg.Float64MultiArray, RESIDUAL)
    odom = dr.pub(msg.Odometry, ODOM, qos.sensor_qos(True))
    wr = dr.pub(msg.WrenchStamped, WRENCH_CMD)
    dr.connected(odom, wr)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t0 = node.get_clock().now().nanoseconds * 1e-9
    n = 60
    for k in range(n):
        t = t0 + k * DT
        x2 = [0.0, math.nan, 0.0] if k == 40 else [0.0, 0.0, 0.0]
        # wrench first for odd k: pairing must not depend on the arrival order
        if k % 2:
            wr.publish(wrench(t, [3000.0, 0.0, 0.0]))
            odom.publish(convert.state_to_odometry(t, [1.0, 2.0, 0.3], x2))
        else:
            odom.publish(convert.state_to_odometry(t, [1.0, 2.0, 0.3], x2))
            wr.publish(wrench(t, [3000.0, 0.0, 0.0]))
        assert spin_until(
            dr.ex, lambda: len(residuals) >= k + 1, timeout=5.0
        )  # lockstep: one step at a time
    odom.publish(convert.state_to_odometry(t0 + n * DT, [1.0, 2.0, 0.3], [0.0, 0.0, 0.0]))
    wr.publish(wrench(t0 + n * DT, [0.0, 0.0, 0.0]))
    assert spin_until(dr.ex, lambda: len(residuals) >= n + 1, timeout=10.0)
    values = [convert.array_values(m, len(RESIDUAL_LAYOUT)) for m in residuals]
    assert residuals[0].layout.dim[0].label == ','.join(RESIDUAL_LAYOUT)
    stamps = [v[-1] for v in values]
    assert stamps == pytest.approx([t0 + k * DT for k in range(n + 1)], abs=1e-6)
    # the sample's heading and rates ride along; u is NaN without the thrust input (paper)
    u = slice(RESIDUAL_LAYOUT.index('u1'), RESIDUAL_LAYOUT.index('u4') + 1)
    assert all(np.all(np.isfinite(v[:u.start])) for i, v in enumerate(values) if i != 40)
    assert all(np.all(np.isnan(v[u])) for v in values) and not node.thrust_input
    assert values[39][5] == pytest.approx(0.3) and list(values[39][6:9]) == [0.0, 0.0, 0.0]
    assert np.all(np.isnan(values[40][:5]))
    # an unmodelled 3000 N force: the residual rises towards it and crosses c1 + c2 ||tau_c||
    assert values[39][3] > 0.0 and values[39][4] == pytest.approx(300.0 + 3000.0 / 15.0, rel=1e-6)
    assert node.invalid_samples == 1
    dr.close()


def test_detector_node_rejects_stale_odometry(context, spin_until):
    node = DetectorNode(context=context)
    dr = Driver(context, node, spin_until)
    residuals = dr.sub(msg.Float64MultiArray, RESIDUAL)
    odom = dr.pub(msg.Odometry, ODOM, qos.sensor_qos(True))
    wr = dr.pub(msg.WrenchStamped, WRENCH_CMD)
    dr.connected(odom, wr)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t = node.get_clock().now().nanoseconds * 1e-9 - 5.0
    odom.publish(convert.state_to_odometry(t, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]))
    wr.publish(wrench(t, [0.0, 0.0, 0.0]))
    assert spin_until(dr.ex, lambda: len(residuals) >= 1, timeout=10.0)
    v = convert.array_values(residuals[0], len(RESIDUAL_LAYOUT))
    assert np.all(np.isnan(v[:5])) and v[-1] == pytest.approx(t, abs=1e-6)
    assert node.invalid_samples == 1
    dr.close()


def test_supervisor_node_commands_w_hat_status_and_deferral(context, spin_until):
    params = [
        '--ros-args',
        '-p',
        'supervisor.settle_s:=0.05',
        '-p',
        'afd.duration_s:=0.1',
        '-p',
        'supervisor.persistence_s:=0.0',
        '-p',
        'supervisor.identify_hold_s:=0.02',
        '-p',
        'detection.warmup_s:=0.0',
    ]
    node = SupervisorNode(context=context, cli_args=params)
    dr = Driver(context, node, spin_until)
    # late joiners: the start-up command and the initial W_hat are latched
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    w_hat = dr.sub(msg.Float64MultiArray, W_HAT, qos.LATCHED_QOS)
    status = dr.sub(msg.DiagnosticArray, STATUS)
    assert spin_until(dr.ex, lambda: commands and w_hat, timeout=10.0)
    startup = convert.array_values(commands[0], len(FDD_COMMAND_LAYOUT))
    assert startup[0] == -1.0 and startup[1] == 0.0 and list(startup[-4:]) == [1.0, 1.0, 1.0, 1.0]
    assert list(w_hat[-1].data) == [1.0, 1.0, 1.0, 1.0]
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    iso = dr.pub(msg.Float64MultiArray, ISOLATION)
    dr.connected(res, iso)
    commands.clear()

    def residual(t, norm, valid=True):
        xi = [0.0, 0.0, 0.0] if valid else [math.nan] * 3
        res.publish(
            convert.array_msg(xi + [norm if valid else math.nan, 400.0, t], LEGACY_RESIDUAL_LAYOUT)
        )

    k = 0
    while node.supervisor.phase.value != 'deciding' and k < 200:
        residual(k * DT, 900.0 if k >= 10 else 100.0)
        k += 1
        assert spin_until(
            dr.ex,
            lambda: (
                node.supervisor._last_t is not None
                and node.supervisor._last_t >= (k - 1) * DT - 1e-9
            ),
            timeout=5.0,
        )
    assert node.supervisor.phase.value == 'deciding'
    answered = k - 1  # the sample that ended the injection is deferred with the decision
    residual(k * DT, 900.0)
    k += 1
    assert spin_until(dr.ex, lambda: len(node.supervisor._pending) == 2, timeout=5.0)
    t0 = node.supervisor.current_t0
    assert spin_until(dr.ex, lambda: len(commands) >= answered, timeout=5.0)
    time.sleep(0.05)
    dr.ex.spin_once(timeout_sec=0.05)
    assert len(commands) == answered
    # the isolation result releases the deferred samples: fault on thruster 3
    iso.publish(
        convert.array_msg(
            [k * DT, t0, 1.0, 1e-3, 2e-3, 3e-3, 3.0, 1.0, 1.0, 0.7, 1.0, 1.0], ISOLATION_LAYOUT
        )
    )
    assert spin_until(dr.ex, lambda: len(commands) >= k, timeout=5.0)
    values = [convert.array_values(c, len(FDD_COMMAND_LAYOUT)) for c in commands]
    assert [v[0] for v in values] == pytest.approx([i * DT for i in range(k)], abs=1e-9)
    # the commands carry the W_hat in force: the new one from the first command the decision
    # released
    w_col = FDD_COMMAND_LAYOUT.index('w1')
    assert all(list(v[w_col:w_col + 4]) == [1.0, 1.0, 1.0, 1.0] for v in values[:answered])
    assert all(list(v[w_col:w_col + 4]) == [1.0, 1.0, 0.7, 1.0] for v in values[answered:])
    assert spin_until(dr.ex, lambda: list(w_hat[-1].data) == [1.0, 1.0, 0.7, 1.0], timeout=5.0)
    assert node.supervisor.phases[0].isolated_thruster == 3
    # status carries phase, decision, r, isolated thruster
    assert spin_until(
        dr.ex,
        lambda: any(
            kv.key == 'decision' and kv.value == 'fault'
            for s in status
            for kv in s.status[0].values
        ),
        timeout=5.0,
    )
    last = {kv.key: kv.value for kv in status[-1].status[0].values}
    assert {'phase', 'decision', 'r1', 'r2', 'r3', 'isolated_thruster'} <= set(last)
    # the thruster once isolated; 'none' in the statuses before the decision
    assert last['isolated_thruster'] == '3'
    first = {kv.key: kv.value for kv in status[0].status[0].values}
    assert first['decision'] == 'None' and first['isolated_thruster'] == 'none'
    # an invalid residual: WARN, no detection
    residual(k * DT, 0.0, valid=False)
    assert spin_until(
        dr.ex, lambda: status[-1].status[0].level == msg.DiagnosticStatus.WARN, timeout=5.0
    )
    assert len(node.supervisor.phases) == 1
    dr.close()


def test_supervisor_node_sends_the_residual_record_only_around_a_phase(context, spin_until):
    """
    Nothing in the nominal phase.

    At the detection the ring buffer (every sample so far, the detecting one included), then
    one row per residual sample with the commanded AFD phase, until nominal again.
    """
    params = [
        '--ros-args',
        '-p',
        'supervisor.settle_s:=0.05',
        '-p',
        'afd.duration_s:=0.1',
        '-p',
        'supervisor.persistence_s:=0.0',
        '-p',
        'identification.preroll_s:=0.0',
        '-p',
        'detection.warmup_s:=0.0',
    ]
    node = SupervisorNode(context=context, cli_args=params)
    assert node.record.ring.maxlen == int(math.ceil((0.0 + 0.05 + 0.1 + 1.0) / DT)) + 1
    dr = Driver(context, node, spin_until)
    records = dr.sub(msg.Float64MultiArray, RESIDUAL_RECORD, record_qos(100))
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    iso = dr.pub(msg.Float64MultiArray, ISOLATION)
    dr.connected(res, iso)
    assert spin_until(dr.ex, lambda: node._record_pub.get_subscription_count() >= 1, timeout=10.0)

    def residual(k, norm):
        res.publish(
            convert.array_msg([1e-3 * k, 2e-3, 3e-3, norm, 400.0, k * DT], LEGACY_RESIDUAL_LAYOUT)
        )
        assert spin_until(
            dr.ex,
            lambda: (
                node.supervisor._last_t is not None
                and node.supervisor._last_t >= k * DT - 1e-9
                or node.supervisor.phase.value == 'deciding'
            ),
            timeout=5.0,
        )

    for k in range(10):
        residual(k, 100.0)
    assert node.record.rows_sent == 0 and not records
    k = 10
    while node.supervisor.phase.value != 'deciding':
        residual(k, 900.0)
        k += 1
    width = len(RESIDUAL_RECORD_LAYOUT)
    assert spin_until(dr.ex, lambda: sum(len(m.data) for m in records) == width * k, timeout=5.0)
    rows = [r for m in records for r in msg_rows(m, width)]
    assert len(records[0].data) == width * 11 and records[0].layout.dim[1].label == ','.join(
        RESIDUAL_RECORD_LAYOUT
    )
    assert [r[0] for r in rows] == pytest.approx([i * DT for i in range(k)], abs=1e-12)
    assert [r[1] for r in rows] == pytest.approx([1e-3 * i for i in range(k)])
    t0 = node.supervisor.current_t0
    active = [r for r in rows if r[4] == 1.0]
    assert active and all(r[5] == t0 and r[6] == pytest.approx(0.1) for r in active)
    assert all(list(r[7:11]) == [1.0, 1.0, 1.0, 1.0] for r in rows)  # the W_hat in force
    assert active[0][0] == pytest.approx(t0) and active[-1][0] < t0 + 0.1 - 1e-9
    # the result ends the phase (disturbance): no more rows once nominal
    iso.publish(
        convert.array_msg(
            [k * DT, t0, 0.0, 1e-5, 1e-5, 1e-5, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0], ISOLATION_LAYOUT
        )
    )
    assert spin_until(dr.ex, lambda: node.supervisor.phase.value == 'nominal', timeout=5.0)
    sent = node.record.rows_sent
    for j in range(k, k + 5):
        residual(j, 100.0)
    assert node.record.rows_sent == sent and not node.record.recording
    assert commands  # the lockstep commands are unchanged (published before the record rows)
    dr.close()


ISO_SETTLE, ISO_DURATION = 0.5, 2.5
ISO_PARAMS = [
    '--ros-args',
    '-p',
    f'afd.duration_s:={ISO_DURATION}',
    '-p',
    'isolation.window_s:=2.0',
    '-p',
    'identification.preroll_s:=0.5',
    '-p',
    f'supervisor.settle_s:={ISO_SETTLE}',
    '-p',
    'identification.skip_s:=0.25',
]


def test_isolator_node_decides_at_the_end_of_the_phase(context, spin_until):
    """
    Through the middleware.

    The two AFD records (as the controller and the supervisor send them) give one result at the
    end of the injection; before any record the node receives nothing.
    """
    node = IsolatorNode(context=context, cli_args=ISO_PARAMS)
    dr = Driver(context, node, spin_until)
    results = dr.sub(msg.Float64MultiArray, ISOLATION)
    ctl = dr.pub(msg.Float64MultiArray, CONTROL_RECORD, record_qos(100))
    res = dr.pub(msg.Float64MultiArray, RESIDUAL_RECORD, record_qos(100))
    dr.connected(ctl, res)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t0, duration = 0.5, ISO_DURATION
    rng = np.random.default_rng(0)
    n = int(round((t0 + duration) / DT)) + 1
    ctl_rows, res_rows = [], []
    for k in range(n):
        t = k * DT
        v = rng.normal(size=3) * 1e-4
        ctl_rows.append((t, 0.2, *v, *[100.0] * 4, *[0.0] * 4, 0.0, 0.0, 0.0))
        active = t0 - 1e-9 <= t < t0 + duration - 1e-9
        res_rows.append(
            (
                t,
                0.0,
                0.0,
                0.0,
                float(active),
                t0 if active else 0.0,
                duration if active else 0.0,
                1.0,
                1.0,
                1.0,
                1.0,
            )
        )
    # the first 10 rows as a ring buffer (one message), then one row per message
    for m in rows_msgs(ctl_rows[:10], CONTROL_RECORD_LAYOUT, chunk=4) + rows_msgs(
        res_rows[:10], RESIDUAL_RECORD_LAYOUT
    ):
        (
            ctl if len(m.layout.dim[1].label.split(',')) == len(CONTROL_RECORD_LAYOUT) else res
        ).publish(m)
    for k in range(10, n):
        ctl.publish(rows_msgs([ctl_rows[k]], CONTROL_RECORD_LAYOUT)[0])
        res.publish(rows_msgs([res_rows[k]], RESIDUAL_RECORD_LAYOUT)[0])
        assert spin_until(
            dr.ex,
            lambda: node.last_key is not None and node.last_key >= round(k * DT * 1e9) - 10,
            timeout=5.0,
        )
    assert spin_until(dr.ex, lambda: len(results) >= 1, timeout=20.0)
    assert node.samples == n and node.dropped == 0
    v = dict(zip(ISOLATION_LAYOUT, convert.array_values(results[0], len(ISOLATION_LAYOUT))))
    assert v['afd_t0_s'] == pytest.approx(t0) and v['stamp_s'] == pytest.approx(
        t0 + duration, abs=1e-6
    )
    assert v['valid'] == 1.0 and v['decision'] == 0.0 and v['isolated_thruster'] == 0.0
    assert max(v['r1'], v['r2'], v['r3']) < 1e-4
    dr.close()


def _synthetic_run(n, detections, settle, duration, lag=4, seed=1):
    """
    Return the per-step rows of a synthetic run with AFD phases at `detections`.

    Per step k: the controller's row, the supervisor's row, the command's hold and AFD fields, for
    AFD phases detected at the steps in `detections` (hold from detection to the end + 3 steps; a
    sinusoid on the velocities in the injection so that the phase is a fault and the identification
    runs).
    """
    rng = np.random.default_rng(seed)
    ctl, res, hold, afd = [], [], [], []
    phases = [
        (d, d + int(round(settle / DT)), d + int(round((settle + duration) / DT)))
        for d in detections
    ]
    for k in range(n):
        t = k * DT
        inj = next(((s, e) for _, s, e in phases if s <= k < e), None)
        held = any(d <= k <= e + 3 for d, _, e in phases)
        amp = 2e-3 if inj else 0.0
        v = rng.normal(size=3) * 1e-4 + amp * math.sin(2 * math.pi * 0.5 * t) * np.array(
            [1.0, 0.5, 0.2]
        )
        u_c = 200.0 + 50.0 * rng.normal(size=4)
        u_aux = (
            (500.0 * math.sin(2 * math.pi * 0.5 * t) * np.array([1.0, -1.0, 1.0, -1.0]))
            if inj
            else np.zeros(4)
        )
        tau = rng.normal(size=3) * 100.0
        xi = rng.normal(size=3) * 1e-3 + (amp * math.sin(2 * math.pi * 0.5 * t) if inj else 0.0)
        ctl.append((t, 0.3 + 0.01 * rng.normal(), *v, *u_c, *u_aux, *tau))
        active = inj is not None
        t0 = inj[0] * DT if active else 0.0
        res.append((t, *xi, float(active), t0, duration if active else 0.0, 1.0, 1.0, 1.0, 1.0))
        hold.append(held)
        afd.append((active, t0))
    return ctl, res, hold, afd


def _reference_results(values_args, ctl, res, afd, duration):
    """
    Return the isolator algorithm fed every sample.

    What the node did when it took the topics every step.
    """
    from rov_fdd.config import build_isolator, DEFAULT_FDD_FILE, load_fdd_params
    from rov_fdd.node_common import vehicle_model

    p = dict(load_fdd_params(DEFAULT_FDD_FILE))
    for a in values_args:
        name, value = a.split(':=')
        p[name] = float(value)
    vehicle, thrusters = vehicle_model('')
    iso = build_isolator(p, vehicle)
    out = []
    for c, r, (active, t0) in zip(ctl, res, afd):
        if active:
            iso.announce(t0, duration, np.ones(4))
        u = np.clip(np.array(c[5:9]) + np.array(c[9:13]), -thrusters.u_max, thrusters.u_max)
        result = iso.step(round(c[0] * 1e9) * 1e-9, c[2:5], c[1], u, c[13:16], r[1:4])
        if result is not None:
            out.append(result)
    return out


def _sent_records(ctl, res, hold, ring_ctl, ring_res, lag, batch=40):
    """
    Return the messages the controller and the supervisor send.

    Their ring buffer at the first held step, then batches of rows while held, the rest at the
    release (the controller L steps after the supervisor).
    """
    ctl_msgs, res_msgs = [], []
    for rows, msgs, ring_n, delay in (
        (ctl, ctl_msgs, ring_ctl, lag),
        (res, res_msgs, ring_res, 0),
    ):
        layout = CONTROL_RECORD_LAYOUT if rows is ctl else RESIDUAL_RECORD_LAYOUT
        recording, pending = False, []
        for k in range(len(rows)):
            held = hold[k - delay] if k >= delay else False
            if not held:
                if pending:
                    msgs.extend((k, m) for m in rows_msgs(pending, layout))
                    pending = []
                recording = False
                continue
            if not recording:
                recording = True
                msgs.extend(
                    (k, m) for m in rows_msgs(rows[max(0, k - ring_n + 1):k + 1], layout)
                )
                continue
            pending.append(rows[k])
            if len(pending) >= batch:
                msgs.extend((k, m) for m in rows_msgs(pending, layout))
                pending = []
    return ctl_msgs, res_msgs


@pytest.mark.parametrize('lead', [0, 300, -300])
def test_isolator_node_on_records_gives_the_results_of_an_isolator_fed_every_step(context, lead):
    """
    Three phases: the records sent only around them give bit-identical results.

    Three phases (the first from the start of the run, the second while the rings still overlap the
    first, the third after a gap longer than the record): the records sent only around the phases
    give bit-identical results, identification included, to the isolator fed every sample.
    """
    node = IsolatorNode(context=context, cli_args=ISO_PARAMS)
    settle, duration, n_rec = ISO_SETTLE, ISO_DURATION, node.record_samples
    assert (
        n_rec
        == node.isolator._buffer.maxlen
        == int(math.ceil((0.5 + settle + duration + 1.0) / DT)) + 1
    )
    n = 3800
    detections = [
        200,
        1400,
        0,
    ]  # 1.0 s (a record from the start), 7.0 s (3 s after the first: the rings
    #                                overlap what the isolator had), and one after a gap longer
    #                                than the record
    detections[2] = detections[1] + int(round((settle + duration) / DT)) + 3 + n_rec + 100
    ctl, res, hold, afd = _synthetic_run(n, detections, settle, duration)
    ref = _reference_results(ISO_PARAMS[2::2], ctl, res, afd, duration)
    assert len(ref) == 3 and all(
        r.decision == 'fault' and r.identification is not None for r in ref
    )
    assert all(np.all(np.isfinite(r.identification.fit)) for r in ref)  # the identification ran
    ctl_msgs, res_msgs = _sent_records(ctl, res, hold, ring_ctl=n_rec + 50, ring_res=n_rec, lag=4)
    # the controller's rows arrive `lead` steps before (or after) the supervisor's
    sequence = sorted(
        [(k - lead, 0, 'c', m) for k, m in ctl_msgs] + [(k, 1, 'r', m) for k, m in res_msgs],
        key=lambda x: (x[0], x[1]),
    )
    sequence = [(w, m) for _, _, w, m in sequence]
    for which, m in sequence:
        (node._on_control_record if which == 'c' else node._on_residual_record)(m)
    assert len(node.results) == 3
    for got, want in zip(node.results, ref):
        assert got.as_list() == want.as_list()
        assert np.array_equal(got.identification.fit, want.identification.fit)
        assert np.array_equal(got.identification.delta, want.identification.delta)
        assert got.reason == want.reason
    node.destroy_node()


def test_isolator_node_rejects_malformed_records(context):
    node = IsolatorNode(context=context, cli_args=ISO_PARAMS)
    node._on_control_record(msg.Float64MultiArray(data=[0.0] * (len(CONTROL_RECORD_LAYOUT) + 1)))
    node._on_residual_record(msg.Float64MultiArray(data=[0.0] * 3))
    assert node.samples == 0 and not node._ctl and not node._res
    node.destroy_node()


def test_detection_and_isolation_thresholds_are_tunable_at_run_time(context, spin_until):
    node = DetectorNode(context=context, cli_args=['--ros-args', '-p', 'detection.warmup_s:=0.1'])
    dr = Driver(context, node, spin_until)
    residuals = dr.sub(msg.Float64MultiArray, RESIDUAL)
    odom = dr.pub(msg.Odometry, ODOM, qos.sensor_qos(True))
    wr = dr.pub(msg.WrenchStamped, WRENCH_CMD)
    dr.connected(odom, wr)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t0 = node.get_clock().now().nanoseconds * 1e-9

    def sample(k):
        odom.publish(convert.state_to_odometry(t0 + k * DT, [1.0, 2.0, 0.3], [0.0, 0.0, 0.0]))
        wr.publish(wrench(t0 + k * DT, [3000.0, 0.0, 0.0]))
        assert spin_until(dr.ex, lambda: len(residuals) >= k + 1, timeout=5.0)
        return convert.array_values(residuals[k], len(RESIDUAL_LAYOUT))[4]

    assert sample(0) == pytest.approx(300.0 + 3000.0 / 15.0, rel=1e-6)
    result = node.set_parameters_atomically(
        [ros.Parameter('detection.c1', value=100.0), ros.Parameter('detection.c2', value=0.1)]
    )
    assert result.successful, result.reason
    assert sample(1) == pytest.approx(100.0 + 0.1 * 3000.0, rel=1e-6)
    (refused,) = node.set_parameters(
        [ros.Parameter('detection.c1', value=-5.0)]
    )  # outside its range
    assert not refused.successful and 'range' in refused.reason
    (refused,) = node.set_parameters([ros.Parameter('detection.warmup_s', value=1.0)])
    assert not refused.successful and 'read' in refused.reason.lower()
    assert node.detector.c1 == 100.0 and node.get_parameter('detection.c1').value == 100.0
    dr.close()
    iso = IsolatorNode(context=context)
    (result,) = iso.set_parameters([ros.Parameter('isolation.c3', value=1.0e-3)])
    assert result.successful and iso.isolator.c3 == 1.0e-3
    (refused,) = iso.set_parameters([ros.Parameter('afd.frequency_hz', value=0.4)])
    assert not refused.successful and iso.isolator.frequency_hz == 0.5
    iso.destroy_node()


def test_supervisor_node_stale_residual_is_error_until_the_next_one(context, spin_until):
    """
    No residual for stale_timeout_s of wall time: status ERROR; the next residual clears it.

    The next status says OK; clearing publishes none of its own, so that the statuses of a run do
    not depend on the wall clock beyond the ERROR itself (tests/test_graph_layouts.py).

    A busy host stalled a per-node rclpy paper run for 0.65 s: the status said 'detection
    stopped' for the rest of the run, while detection went on.
    """
    from rov_fdd.supervisor_node import STALE_RESIDUAL

    params = ['--ros-args', '-p', 'stale_timeout_s:=0.3', '-p', 'detection.warmup_s:=0.0']
    node = SupervisorNode(context=context, cli_args=params)
    dr = Driver(context, node, spin_until)
    status = dr.sub(msg.DiagnosticArray, STATUS)
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    dr.connected(res)
    assert spin_until(dr.ex, lambda: commands, timeout=10.0)  # started (W_hat restored)

    def residual(k):
        res.publish(
            convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, k * DT], LEGACY_RESIDUAL_LAYOUT)
        )

    for k in range(5):
        residual(k)
    assert spin_until(dr.ex, lambda: node.supervisor._last_t == pytest.approx(4 * DT), timeout=5.0)
    assert node.step.problem == ''
    assert spin_until(
        dr.ex,
        lambda: status and status[-1].status[0].level == msg.DiagnosticStatus.ERROR,
        timeout=5.0,
    )
    assert status[-1].status[0].message == STALE_RESIDUAL
    errors = len(status)
    for k in range(5, 300):  # the next status (status_period_s = 1 s of residual time) says OK
        residual(k)
    assert spin_until(dr.ex, lambda: len(status) > errors, timeout=5.0)
    assert status[errors].status[0].level == msg.DiagnosticStatus.OK
    assert status[errors].status[0].message == 'phase nominal'
    assert spin_until(
        dr.ex, lambda: node.supervisor._last_t == pytest.approx(299 * DT), timeout=5.0
    )
    assert all(s.status[0].level == msg.DiagnosticStatus.OK for s in status[errors:])
    dr.close()


def test_isolator_node_pairs_wall_clock_stamps_one_float_step_apart(context):
    """On a vehicle's wall clock, one sample's rows in the two records may be 238 ns apart."""
    from rov_fdd.node_common import stamp_key

    node = IsolatorNode(context=context, cli_args=ISO_PARAMS)
    t = 1798193538.0579934  # the controller's row of one sample on ArduSub SITL
    t_res = math.nextafter(t, math.inf)  # the supervisor's row of it (1798193538.0579937)
    assert 0 < stamp_key(t_res) - stamp_key(t) <= 300  # one float64 step: no longer equal keys
    ctl_w, res_w = len(CONTROL_RECORD_LAYOUT), len(RESIDUAL_RECORD_LAYOUT)
    node._queue(node._ctl, [(t, *[0.0] * (ctl_w - 1)), (t + 0.02, *[0.0] * (ctl_w - 1))])
    node._queue(node._res, [(t_res, *[0.0] * (res_w - 1)), (t + 0.021, *[0.0] * (res_w - 1))])
    node._pair()
    assert node.samples == 1  # the first sample paired; 1 ms apart are two samples: never paired
    assert node.dropped == 1 and len(node._res) == 1
    node.destroy_node()
