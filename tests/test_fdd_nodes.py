"""The three FDD nodes in-process (one executor), driven by a stand-in for the simulator and controller."""
import math
import time

import numpy as np
import pytest

from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import (ALLOCATION, ALLOCATION_LAYOUT, FDD_COMMAND, FDD_COMMAND_LAYOUT, ISOLATION,
                                ISOLATION_LAYOUT, ODOM, RESIDUAL, RESIDUAL_LAYOUT, STATUS, W_HAT, WRENCH_CMD)

from rov_fdd.detector_node import DetectorNode
from rov_fdd.isolator_node import IsolatorNode
from rov_fdd.supervisor_node import COMMAND_LATCHED_QOS, SupervisorNode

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
        assert self.spin_until(self.ex, lambda: all(p.get_subscription_count() >= 1 for p in pubs), timeout=10.0)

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
        assert spin_until(dr.ex, lambda: len(residuals) >= k + 1, timeout=5.0)   # lockstep: one step at a time
    odom.publish(convert.state_to_odometry(t0 + n * DT, [1.0, 2.0, 0.3], [0.0, 0.0, 0.0]))
    wr.publish(wrench(t0 + n * DT, [0.0, 0.0, 0.0]))
    assert spin_until(dr.ex, lambda: len(residuals) >= n + 1, timeout=10.0)
    values = [convert.array_values(m, len(RESIDUAL_LAYOUT)) for m in residuals]
    assert residuals[0].layout.dim[0].label == ','.join(RESIDUAL_LAYOUT)
    stamps = [v[-1] for v in values]
    assert stamps == pytest.approx([t0 + k * DT for k in range(n + 1)], abs=1e-6)
    assert all(np.all(np.isfinite(v)) for i, v in enumerate(values) if i != 40)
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
    assert np.all(np.isnan(v[:5])) and v[5] == pytest.approx(t, abs=1e-6)
    assert node.invalid_samples == 1
    dr.close()


def test_supervisor_node_commands_w_hat_status_and_deferral(context, spin_until):
    params = ['--ros-args', '-p', 'supervisor.settle_s:=0.05', '-p', 'afd.duration_s:=0.1',
              '-p', 'supervisor.persistence_s:=0.0', '-p', 'supervisor.identify_hold_s:=0.02']
    node = SupervisorNode(context=context, cli_args=params)
    dr = Driver(context, node, spin_until)
    # late joiners: the start-up command and the initial W_hat are latched
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, COMMAND_LATCHED_QOS)
    w_hat = dr.sub(msg.Float64MultiArray, W_HAT, qos.LATCHED_QOS)
    status = dr.sub(msg.DiagnosticArray, STATUS)
    assert spin_until(dr.ex, lambda: commands and w_hat, timeout=10.0)
    startup = convert.array_values(commands[0], len(FDD_COMMAND_LAYOUT))
    assert startup[0] == -1.0 and startup[1] == 0.0
    assert list(w_hat[-1].data) == [1.0, 1.0, 1.0, 1.0]
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    iso = dr.pub(msg.Float64MultiArray, ISOLATION)
    dr.connected(res, iso)
    commands.clear()

    def residual(t, norm, valid=True):
        xi = [0.0, 0.0, 0.0] if valid else [math.nan] * 3
        res.publish(convert.array_msg(xi + [norm if valid else math.nan, 400.0, t], RESIDUAL_LAYOUT))

    k = 0
    while node.supervisor.phase.value != 'deciding' and k < 200:
        residual(k * DT, 900.0 if k >= 10 else 100.0)
        k += 1
        assert spin_until(dr.ex, lambda: node.supervisor._last_t is not None and
                          node.supervisor._last_t >= (k - 1) * DT - 1e-9, timeout=5.0)
    assert node.supervisor.phase.value == 'deciding'
    answered = k - 1            # the sample that ended the injection is deferred with the decision
    residual(k * DT, 900.0)
    k += 1
    assert spin_until(dr.ex, lambda: len(node.supervisor._pending) == 2, timeout=5.0)
    t0 = node.supervisor.current_t0
    assert spin_until(dr.ex, lambda: len(commands) >= answered, timeout=5.0)
    time.sleep(0.05)
    dr.ex.spin_once(timeout_sec=0.05)
    assert len(commands) == answered
    # the isolation result releases the deferred samples: fault on thruster 3
    iso.publish(convert.array_msg([k * DT, t0, 1.0, 1e-3, 2e-3, 3e-3, 3.0, 1.0, 1.0, 0.7, 1.0, 1.0], ISOLATION_LAYOUT))
    assert spin_until(dr.ex, lambda: len(commands) >= k, timeout=5.0)
    stamps = [convert.array_values(c, len(FDD_COMMAND_LAYOUT))[0] for c in commands]
    assert stamps == pytest.approx([i * DT for i in range(k)], abs=1e-9)
    assert spin_until(dr.ex, lambda: list(w_hat[-1].data) == [1.0, 1.0, 0.7, 1.0], timeout=5.0)
    assert node.supervisor.phases[0].isolated_thruster == 3
    # status carries phase, decision, r, isolated thruster
    assert spin_until(dr.ex, lambda: any(kv.key == 'decision' and kv.value == 'fault'
                                         for s in status for kv in s.status[0].values), timeout=5.0)
    last = {kv.key: kv.value for kv in status[-1].status[0].values}
    assert {'phase', 'decision', 'r1', 'r2', 'r3', 'isolated_thruster'} <= set(last)
    # an invalid residual: WARN, no detection
    residual(k * DT, 0.0, valid=False)
    assert spin_until(dr.ex, lambda: status[-1].status[0].level == msg.DiagnosticStatus.WARN, timeout=5.0)
    assert len(node.supervisor.phases) == 1
    dr.close()


def test_isolator_node_decides_at_the_end_of_the_phase(context, spin_until):
    params = ['--ros-args', '-p', 'afd.duration_s:=1.5', '-p', 'isolation.window_s:=1.0',
              '-p', 'identification.preroll_s:=0.5', '-p', 'supervisor.settle_s:=0.5']
    node = IsolatorNode(context=context, cli_args=params)
    dr = Driver(context, node, spin_until)
    results = dr.sub(msg.Float64MultiArray, ISOLATION)
    odom = dr.pub(msg.Odometry, ODOM, qos.sensor_qos(True))
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    alloc = dr.pub(msg.Float64MultiArray, ALLOCATION)
    wr = dr.pub(msg.WrenchStamped, WRENCH_CMD)
    cmd = dr.pub(msg.Float64MultiArray, FDD_COMMAND, COMMAND_LATCHED_QOS)
    dr.connected(odom, res, alloc, wr, cmd)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t0 = 0.5
    cmd.publish(convert.array_msg([t0, 1.0, 1.0, t0, 500.0, 0.5, 1.5], FDD_COMMAND_LAYOUT))
    dr.ex.spin_once(timeout_sec=0.1)
    rng = np.random.default_rng(0)
    n = int(round((t0 + 1.5) / DT)) + 1
    for k in range(n):
        t = k * DT
        v = rng.normal(size=3) * 1e-4
        odom.publish(convert.state_to_odometry(t, [0.0, 0.0, 0.2], v))
        res.publish(convert.array_msg([0.0, 0.0, 0.0, 10.0, 400.0, t], RESIDUAL_LAYOUT))
        alloc.publish(convert.array_msg([100.0] * 4 + [0.0] * 4 + [0.0] * 3 + [0.0, t], ALLOCATION_LAYOUT))
        wr.publish(wrench(t, [0.0, 0.0, 0.0]))
        assert spin_until(dr.ex, lambda: node.sync._last is not None and node.sync._last >= round(t * 1e9) - 10,
                          timeout=5.0)
    assert spin_until(dr.ex, lambda: len(results) >= 1, timeout=20.0)
    v = dict(zip(ISOLATION_LAYOUT, convert.array_values(results[0], len(ISOLATION_LAYOUT))))
    assert v['afd_t0_s'] == pytest.approx(t0) and v['stamp_s'] == pytest.approx(t0 + 1.5, abs=1e-6)
    assert v['valid'] == 1.0 and v['decision'] == 0.0 and v['isolated_thruster'] == 0.0
    assert max(v['r1'], v['r2'], v['r3']) < 1e-4
    dr.close()
