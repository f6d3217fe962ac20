"""
Controller node in-process (one executor).

Safety on stale / NaN odometry, W_hat validation, lockstep wait for the supervisor, realtime timer,
topics and stamps.
"""

import math

import numpy as np
import pytest
from rov_control.controller_node import ControllerNode
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import (
    ALLOCATION,
    ALLOCATION_LAYOUT,
    FDD_COMMAND,
    FDD_COMMAND_LAYOUT,
    ODOM,
    REFERENCE,
    REFERENCE_PATH,
    THRUSTER_CMD,
    W_HAT,
    WRENCH_CMD,
)


class Harness:
    """The controller plus a driver node standing in for the simulator and the supervisor."""

    def __init__(self, context, spin_until, spin_for, *params):
        args = ['--ros-args']
        for p in params:
            args += ['-p', p]
        self.node = ControllerNode(context=context, cli_args=args)
        self.driver = ros.create_node('driver', context=context)
        self.thrust, self.wrench, self.alloc, self.ref = [], [], [], []
        d = self.driver
        d.create_subscription(
            msg.Float64MultiArray,
            THRUSTER_CMD,
            lambda m: self.thrust.append(list(m.data)),
            qos.COMMAND_QOS,
        )
        d.create_subscription(msg.WrenchStamped, WRENCH_CMD, self.wrench.append, qos.COMMAND_QOS)
        d.create_subscription(
            msg.Float64MultiArray,
            ALLOCATION,
            lambda m: self.alloc.append(list(m.data)),
            qos.COMMAND_QOS,
        )
        d.create_subscription(msg.PoseStamped, REFERENCE, self.ref.append, qos.COMMAND_QOS)
        self.odom = d.create_publisher(
            msg.Odometry, ODOM, qos.sensor_qos(lockstep=True)
        )  # as the simulator
        self.w_hat = d.create_publisher(msg.Float64MultiArray, W_HAT, qos.LATCHED_QOS)
        self.command = d.create_publisher(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
        self.ex = ros.executors.SingleThreadedExecutor(context=context)
        self.ex.add_node(self.node)
        self.ex.add_node(d)
        self.spin_until, self.spin_for = spin_until, spin_for
        # wait for discovery of the controller's subscriptions and publishers
        assert spin_until(
            self.ex,
            lambda: (
                self.odom.get_subscription_count() >= 1
                and self.command.get_subscription_count() >= 1
            ),
            timeout=10.0,
        )
        assert spin_until(
            self.ex, lambda: self.node._thrust_pub.get_subscription_count() >= 1, timeout=10.0
        )

    def now(self):
        return self.node.get_clock().now().nanoseconds * 1e-9

    def send_odom(self, t, x1, x2):
        self.odom.publish(convert.state_to_odometry(t, x1, x2))

    def wait_thrust(self, n, timeout=5.0):
        return self.spin_until(self.ex, lambda: len(self.thrust) >= n, timeout=timeout)

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.driver.destroy_node()


# Tests that stamp odometry t0 + k dt from one reading of the clock: their stamps fall behind
# the wall clock by the time the test spins (more than odom_timeout_s's 0.5 s on a busy host).
# Staleness is test_stale_odometry_gives_zero_thrust's subject, not theirs.
STAMPS_FROM_ONE_CLOCK_READING = 'odom_timeout_s:=30.0'


@pytest.fixture
def make(context, spin_until, spin_for):
    made = []

    def factory(*params):
        h = Harness(context, spin_until, spin_for, *params)
        made.append(h)
        return h

    yield factory
    for h in made:
        h.close()


def on_track(h, tau):
    s = h.node.core.reference.sample(tau)
    return s.pos.copy(), s.vel.copy()


def test_lockstep_step_publishes_thrust_wrench_reference_and_allocation(make):
    h = make('mode:=lockstep')
    t = h.now()
    x1, x2 = on_track(h, t)
    h.send_odom(t, x1, x2)
    assert h.wait_thrust(1)
    x1[0] += 0.2
    h.send_odom(t + 1e-5, x1, x2)  # a sample with the same stamp would be stale: dropped
    assert h.wait_thrust(2)
    assert h.spin_until(h.ex, lambda: len(h.wrench) == 2 and len(h.alloc) == 2 and h.ref)
    u = np.array(h.thrust[1])
    assert u.shape == (4,) and np.all(np.isfinite(u)) and np.any(np.abs(u) > 1.0)
    w = h.wrench[1]
    assert w.header.frame_id == 'world'
    assert convert.stamp_to_sec(w.header.stamp) == pytest.approx(
        t + 1e-5, abs=1e-6
    )  # stamp = odometry stamp (ns, epoch-scale float)
    # 0.2 m ahead in x: the backstepping demand is pulled back by M (lambda + k1 k2) 0.2 = 6000 *
    # 0.6 * 0.2 N (plus the tether's p4 0.2). The wrench is the attained tau_c (4); where the
    # ellipse's phase at this wall-clock stamp saturates the thrusters, demand = tau_c + the
    # unattained part in the allocation topic
    ux = ALLOCATION_LAYOUT.index('unattained_x')
    pull = (w.wrench.force.x + h.alloc[1][ux]) - (h.wrench[0].wrench.force.x + h.alloc[0][ux])
    assert pull == pytest.approx(
        -6000.0 * 0.6 * 0.2 + 2.0 * 0.2, abs=1.0
    )  # the reference moved 10 us on
    assert len(h.alloc[1]) == len(ALLOCATION_LAYOUT) and h.alloc[1][-1] == pytest.approx(
        t + 1e-5, abs=1e-6
    )
    np.testing.assert_allclose(h.alloc[1][:4], u)  # no AFD: u = u_c


def test_lockstep_answers_a_republished_step_once(make):
    h = make('mode:=lockstep')
    t = h.now()
    x1, x2 = on_track(h, t)
    h.send_odom(t, x1, x2)
    assert h.wait_thrust(1)
    h.send_odom(t, x1, x2)  # the simulator repeating step 0 until it hears the controller
    h.spin_for(h.ex, 0.2)
    assert len(h.thrust) == 1
    h.send_odom(t + 0.005, x1, x2)  # the next step is answered
    assert h.wait_thrust(2)


def test_nan_odometry_gives_zero_thrust_until_valid_odometry_returns(make):
    h = make('mode:=lockstep')
    t = h.now()
    x1, x2 = on_track(h, t)
    h.send_odom(t, x1 + [0.3, 0.0, 0.0], x2)
    assert h.wait_thrust(1) and any(abs(v) > 1.0 for v in h.thrust[-1])
    h.send_odom(t + 0.005, [math.nan, 0.0, 0.0], x2)
    assert h.wait_thrust(2)
    assert h.thrust[-1] == [0.0, 0.0, 0.0, 0.0]
    h.send_odom(t + 0.01, x1, [0.0, math.inf, 0.0])
    assert h.wait_thrust(3)
    assert h.thrust[-1] == [0.0, 0.0, 0.0, 0.0]
    h.send_odom(h.now(), x1 + [0.3, 0.0, 0.0], x2)
    assert h.wait_thrust(4)
    assert any(abs(v) > 1.0 for v in h.thrust[-1])
    assert h.node.zero_thrust_steps == 2


def test_stale_odometry_gives_zero_thrust(make):
    h = make('mode:=lockstep', 'odom_timeout_s:=0.5')
    t = h.now()
    x1, x2 = on_track(h, t)
    h.send_odom(t - 2.0, x1 + [0.3, 0.0, 0.0], x2)  # 2 s old
    assert h.wait_thrust(1)
    assert h.thrust[-1] == [0.0, 0.0, 0.0, 0.0]
    h.send_odom(h.now(), x1 + [0.3, 0.0, 0.0], x2)
    assert h.wait_thrust(2)
    assert any(abs(v) > 1.0 for v in h.thrust[-1])


def test_realtime_timer_zero_thrust_when_odometry_stops(make):
    h = make('mode:=realtime', 'odom_timeout_s:=0.3', 'realtime_rate_hz:=50.0')
    t = h.now()
    x1, x2 = h.node.core.reference.sample(0.0).pos, np.zeros(3)
    h.send_odom(t, x1 + [0.3, 0.0, 0.0], x2)
    assert h.spin_until(h.ex, lambda: any(any(abs(v) > 1.0 for v in u) for u in h.thrust))
    assert h.node.core.time_origin == pytest.approx(
        t, abs=1e-6
    )  # reference starts at the first odometry
    n = len(h.thrust)
    assert len(h.thrust) == n  # event-driven: one command per odometry sample
    h.spin_for(
        h.ex, 0.8
    )  # no new odometry: after 0.3 s the wall-clock watchdog commands zero thrust
    assert len(h.thrust) > n + 3
    assert h.thrust[-1] == [0.0, 0.0, 0.0, 0.0]
    h.send_odom(h.now(), x1 + [0.3, 0.0, 0.0], x2)
    assert h.spin_until(h.ex, lambda: any(abs(v) > 1.0 for v in h.thrust[-1]))


def command(stamp, hold=0.0, afd=0.0, t0=0.0, a=0.0, f=0.0, dur=0.0, w=(1.0, 1.0, 1.0, 1.0)):
    return convert.array_msg([stamp, hold, afd, t0, a, f, dur, *w], FDD_COMMAND_LAYOUT)


def test_a_command_with_an_invalid_w_hat_is_rejected_and_the_previous_kept(make):
    h = make('mode:=realtime')
    x1, x2 = on_track(h, 0.0)
    h.send_odom(h.now(), x1, x2)
    h.command.publish(command(0.0, w=(1.0, 0.5, 1.0, 1.0)))
    assert h.spin_until(
        h.ex, lambda: h.node.fdd_link.last_command > 0.0 and h.node.schedule.in_force is not None
    )
    h.send_odom(h.now(), x1, x2)  # the next step applies the latest command
    assert h.spin_until(h.ex, lambda: h.node.core.w_hat[1] == 0.5)
    for bad in ([-1e-12, 1.0, 1.0, 1.0], [1.0, 1.5, 1.0, 1.0], [1.0, -0.5, 1.0, 1.0]):
        before = h.node.rejected_w_hat
        h.command.publish(command(0.0, hold=1.0, w=bad))
        assert h.spin_until(h.ex, lambda: h.node.rejected_w_hat == before + 1)
        h.send_odom(h.now(), x1, x2)
        h.spin_for(h.ex, 0.05)
        np.testing.assert_allclose(h.node.core.w_hat, [1.0, 0.5, 1.0, 1.0])
        assert not h.node.core.held  # the whole command is rejected
    before = h.node.rejected_commands
    h.command.publish(
        convert.array_msg([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0])
    )  # one W_hat value short
    assert h.spin_until(h.ex, lambda: h.node.rejected_commands == before + 1)


def test_lockstep_waits_for_the_supervisor_answer_to_the_previous_step(make):
    h = make(
        'mode:=lockstep',
        'supervisor_timeout_s:=0.6',
        'supervisor_lag_steps:=1',
        STAMPS_FROM_ONE_CLOCK_READING,
    )
    t = h.now()
    dt = 0.005
    x1, x2 = on_track(h, 0.0)
    h.send_odom(t, x1, x2)  # step 0: no command ever seen, no wait
    assert h.wait_thrust(1)
    h.command.publish(command(t))  # supervisor answers step 0
    assert h.spin_until(h.ex, lambda: h.node.schedule.newest_stamp >= t - 1e-9)
    h.send_odom(t + dt, x1, x2)  # step 1: the answer to step 0 is there
    assert h.wait_thrust(2)
    h.send_odom(t + 2 * dt, x1, x2)  # step 2: waits for the answer to step 1
    h.spin_for(h.ex, 0.2)
    assert len(h.thrust) == 2
    h.command.publish(command(t + dt, hold=1.0))  # ... which also freezes the reference
    assert h.wait_thrust(3)
    assert h.node.core.held
    # AFD command: u_aux synthesized from the command fields, in the null space
    h.command.publish(
        command(t + 2 * dt, hold=1.0, afd=1.0, t0=t + 2 * dt, a=500.0, f=0.5, dur=10.0)
    )
    h.spin_for(h.ex, 0.05)
    h.send_odom(t + 3 * dt + 0.5, x1, x2)  # step 3, t - t0 = 0.505 s
    assert h.wait_thrust(4)
    assert h.spin_until(h.ex, lambda: len(h.alloc) >= 4)
    u_aux = np.array(h.alloc[-1][4:8])
    np.testing.assert_allclose(
        u_aux, 500.0 * np.array([1, -1, -1, 1]) * math.sin(2 * math.pi * 0.5 * 0.505), rtol=1e-6
    )
    # supervisor silent: proceeds after the timeout
    h.send_odom(t + 4 * dt + 0.5, x1, x2)
    h.spin_for(h.ex, 0.3)
    assert len(h.thrust) == 4
    assert h.wait_thrust(5, timeout=3.0)
    assert h.node.schedule.timeouts == 1
    h.command.publish(command(t + 4 * dt + 0.5, hold=0.0))
    assert h.spin_until(h.ex, lambda: h.node.schedule.newest_stamp >= t + 4 * dt + 0.5 - 1e-9)
    h.send_odom(t + 5 * dt + 0.5, x1, x2)
    assert h.wait_thrust(6)
    assert not h.node.core.held


def test_lockstep_lag_applies_the_answer_to_step_k_minus_l(make):
    """
    With supervisor_lag_steps = L, step k applies the command answering step k-L.

    With supervisor_lag_steps = L, step k applies the command answering step k-L, even when
    the supervisor has already answered later steps (the pipeline may run ahead).
    """
    h = make(
        'mode:=lockstep',
        'supervisor_lag_steps:=3',
        'supervisor_timeout_s:=0.6',
        STAMPS_FROM_ONE_CLOCK_READING,
    )
    t = h.now()
    dt = 0.005
    x1, x2 = on_track(h, 0.0)
    for k in range(3):  # steps 0..2: fewer than L steps, no wait
        h.send_odom(t + k * dt, x1, x2)
        assert h.wait_thrust(k + 1)
    h.command.publish(command(t))  # answer to step 0: no hold
    h.command.publish(command(t + dt, hold=1.0))  # answer to step 1: hold
    assert h.spin_until(h.ex, lambda: h.node.schedule.newest_stamp >= t + dt - 1e-9)
    h.send_odom(t + 3 * dt, x1, x2)  # step 3 applies the answer to step 0
    assert h.wait_thrust(4)
    assert not h.node.core.held
    h.send_odom(t + 4 * dt, x1, x2)  # step 4 applies the answer to step 1
    assert h.wait_thrust(5)
    assert h.node.core.held
    h.send_odom(t + 5 * dt, x1, x2)  # step 5 waits for the answer to step 2
    h.spin_for(h.ex, 0.2)
    assert len(h.thrust) == 5


def test_lockstep_w_hat_takes_effect_with_the_command_that_carries_it(make):
    """
    In lockstep a new W_hat is applied at the step that applies its command.

    In lockstep a new W_hat is applied at the step that applies the supervisor command carrying it
    (the step is deterministic), not when it arrives: not on /rov/fdd/w_hat, and not earlier when
    the command arrived ahead of its step.
    """
    h = make(
        'mode:=lockstep',
        'supervisor_lag_steps:=2',
        'supervisor_timeout_s:=0.6',
        STAMPS_FROM_ONE_CLOCK_READING,
    )
    t = h.now()
    dt = 0.005
    x1, x2 = on_track(h, 0.0)
    for k in range(2):
        h.send_odom(t + k * dt, x1, x2)
        assert h.wait_thrust(k + 1)
    h.w_hat.publish(
        convert.array_msg([1.0, 0.5, 1.0, 1.0])
    )  # the topic does not change the allocation
    h.command.publish(command(t))
    h.command.publish(command(t + dt, w=(1.0, 1.0, 0.7, 1.0)))  # answers step 1, ahead of step 3
    assert h.spin_until(h.ex, lambda: h.node.schedule.newest_stamp >= t + dt - 1e-9)
    h.spin_for(h.ex, 0.05)
    assert h.node.core.w_hat.tolist() == [1.0, 1.0, 1.0, 1.0]
    h.send_odom(t + 2 * dt, x1, x2)  # applies the answer to step 0
    assert h.wait_thrust(3)
    assert h.node.core.w_hat.tolist() == [1.0, 1.0, 1.0, 1.0]
    h.send_odom(t + 3 * dt, x1, x2)  # applies the answer to step 1, with its W_hat
    assert h.wait_thrust(4)
    assert h.node.core.w_hat.tolist() == pytest.approx([1.0, 1.0, 0.7, 1.0])


def test_reference_path_is_latched(make, context, spin_until):
    h = make('mode:=lockstep', 'path_points:=50')
    paths = []
    late = ros.create_node('late_joiner', context=context)
    late.create_subscription(msg.Path, REFERENCE_PATH, paths.append, qos.LATCHED_QOS)
    h.ex.add_node(late)
    assert spin_until(h.ex, lambda: paths, timeout=10.0)
    p = paths[0]
    assert p.header.frame_id == 'world' and len(p.poses) == 50
    xs = [ps.pose.position.x for ps in p.poses]
    assert max(xs) == pytest.approx(30.0, abs=0.1) and min(xs) == pytest.approx(-30.0, abs=0.1)
    late.destroy_node()


def test_bad_mode_is_a_clear_error(context):
    with pytest.raises(ValueError, match='mode'):
        ControllerNode(context=context, cli_args=['--ros-args', '-p', 'mode:=fast'])


def _scenario_arguments(name: str) -> list[str]:
    """
    Return the controller's reference.* / current_estimate.* arguments for a scenario.

    As run_graph gives them.
    """
    from rov_bringup.graph import controller_parameters, ros_argument
    from rov_scenario.scenario import load_scenario

    args = []
    for param, value in controller_parameters(load_scenario(name)).items():
        args += ['-p', ros_argument(param, value)]
    return args


def test_the_scenario_reference_and_nominal_current_come_as_parameters(context):
    from rov_scenario.scenario import load_scenario

    scenario = load_scenario('nominal')
    node = ControllerNode(
        context=context,
        cli_args=[
            '--ros-args',
            '-p',
            'reference.semi_axis_x:=5.0',
            *_scenario_arguments('nominal'),
        ],
    )
    try:
        base = node.core.reference.base
        assert base.semi_axis_x == scenario.reference['semi_axis_x'] != 5.0
        assert node.core.current_estimate.vx == scenario.nominal_current.vx
        assert not node.has_parameter('scenario')  # the controller never reads a scenario file
    finally:
        node.destroy_node()


def test_a_scenario_reference_key_the_controller_lacks_is_an_error():
    import dataclasses

    from rov_bringup.graph import controller_parameters
    from rov_scenario.scenario import load_scenario

    nominal = load_scenario('nominal')
    scenario = dataclasses.replace(nominal, reference={**nominal.reference, 'spiral_pitch': 1.0})
    with pytest.raises(ValueError, match='spiral_pitch'):
        controller_parameters(scenario)


def test_lockstep_with_the_simulator_node_tracks_the_ellipse(context, spin_until):
    from rov_sim.sim_node import SimNode

    sim = SimNode(
        context=context, cli_args=['--ros-args', '-p', 'scenario:=nominal', '-p', 'mode:=lockstep']
    )
    ctl = ControllerNode(
        context=context,
        cli_args=[
            '--ros-args',
            *_scenario_arguments('nominal'),
            '-p',
            'mode:=lockstep',
            '-p',
            'use_sim_time:=true',
        ],
    )
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim)
    ex.add_node(ctl)
    try:
        assert spin_until(ex, lambda: sim.plant.t >= 5.0, timeout=60.0)
        truth = sim.plant.truth()
        error = truth.x1 - ctl.core.reference.sample(truth.t).pos
        assert np.max(np.abs(error[:2])) < 0.05
        assert ctl.zero_thrust_steps == 0 and sim.rejected_commands == 0
        assert ctl.steps >= int(round(truth.t / 0.005))  # one command per simulated step
    finally:
        ex.shutdown()
        ctl.destroy_node()
        sim.destroy_node()


class _Order:
    """Stands in for a publisher: records the order of publications, then publishes."""

    def __init__(self, pub, name, log):
        self.pub, self.name, self.log = pub, name, log

    def publish(self, m):
        self.log.append(self.name)
        self.pub.publish(m)

    def __getattr__(self, item):
        return getattr(self.pub, item)


def test_lockstep_thrust_first_and_the_afd_record_only_while_held(make):
    """
    Per step /rov/thrusters/cmd goes out first (the simulator waits for it).

    The isolator's record: nothing before the hold; at the first held step the ring buffer
    (every step so far), then one row per held step with the odometry's heading and velocities,
    u_c, u_aux and tau_c of the step; nothing after.
    """
    from rov_msgs_py.records import msg_rows, record_qos
    from rov_msgs_py.topics import CONTROL_RECORD, CONTROL_RECORD_LAYOUT

    h = make(
        'mode:=lockstep',
        'supervisor_lag_steps:=1',
        'afd_record_samples:=3',
        STAMPS_FROM_ONE_CLOCK_READING,
    )
    records = []
    h.driver.create_subscription(
        msg.Float64MultiArray, CONTROL_RECORD, records.append, record_qos(100)
    )
    assert h.spin_until(
        h.ex, lambda: h.node._record_pub.get_subscription_count() >= 1, timeout=10.0
    )
    order = []
    for name in ('_thrust_pub', '_wrench_pub', '_reference_pub', '_allocation_pub', '_record_pub'):
        setattr(h.node, name, _Order(getattr(h.node, name), name, order))
    t = h.now()
    dt = 0.005
    x1, x2 = on_track(h, 0.0)
    x1[2] = math.pi - 0.001  # wraps: the record has the measured heading, not the continuous one
    sent = []
    for k in range(7):
        x = x1 + [0.01 * k, 0.0, 0.0005 * k]
        sent.append(convert.odometry_to_state(convert.state_to_odometry(t + k * dt, x, x2)))
        h.send_odom(t + k * dt, x, x2)
        assert h.wait_thrust(k + 1)
        assert h.spin_until(h.ex, lambda: len(h.alloc) == k + 1 and len(h.wrench) == k + 1)
        # the answer to step k: hold for the answers to steps 2 and 3 (in force at steps 3 and 4)
        h.command.publish(command(t + k * dt, hold=1.0 if k in (2, 3) else 0.0))
        assert h.spin_until(h.ex, lambda: h.node.schedule.newest_stamp >= t + k * dt - 1e-9)
    h.spin_for(h.ex, 0.1)
    steps = [order[i:i + 4] for i, name in enumerate(order) if name == '_thrust_pub']
    assert len(steps) == 7 and all(
        s == ['_thrust_pub', '_wrench_pub', '_reference_pub', '_allocation_pub'] for s in steps
    )
    assert (
        order.count('_record_pub') == 2
        and h.node.record.rows_sent == 4
        and not h.node.record.recording
    )
    rows = [r for m in records for r in msg_rows(m, len(CONTROL_RECORD_LAYOUT))]
    assert len(records) == 2 and len(records[0].data) == 3 * len(
        CONTROL_RECORD_LAYOUT
    )  # ring of 3 at step 3
    assert [round((r[0] - t) / dt) for r in rows] == [1, 2, 3, 4]
    for r in rows:
        k = round((r[0] - t) / dt)
        ts, xs1, xs2 = sent[k]
        assert r[0] == ts and r[1] == float(xs1[2]) and list(r[2:5]) == xs2.tolist()
        assert list(r[5:13]) == h.alloc[k][:8]
        w = h.wrench[k].wrench
        assert list(r[13:16]) == [w.force.x, w.force.y, w.torque.z]
    assert rows[-1][1] < -3.0  # the measured heading wrapped past pi


def test_a_gain_set_at_run_time_changes_the_next_thrust_command(make):
    h = make(
        'mode:=lockstep', 'odom_timeout_s:=60.0'
    )  # both samples carry stamp ~t: never stale on a slow machine
    t = h.now()
    x1, x2 = on_track(h, t)
    h.send_odom(t, x1, x2)  # on track: z1 = 0, the gains do not enter the demand
    assert h.wait_thrust(1)
    (result,) = h.node.set_parameters([ros.Parameter('gains.k1', value=[1.5, 1.5, 1.5])])
    assert result.successful, result.reason
    assert list(h.node.get_parameter('gains.k1').value) == [1.5, 1.5, 1.5]
    x1[0] += 0.2
    h.send_odom(t + 1e-5, x1, x2)  # a sample with the same stamp would be stale: dropped
    assert h.wait_thrust(2) and h.spin_until(
        h.ex, lambda: len(h.wrench) == 2 and len(h.alloc) == 2
    )
    # 0.2 m ahead in x: pulled back by M (lambda + k1 k2) 0.2 with the new k1 (0.1 + 1.5 * 1.0),
    # not 0.6
    ux = ALLOCATION_LAYOUT.index('unattained_x')
    pull = (h.wrench[1].wrench.force.x + h.alloc[1][ux]) - (
        h.wrench[0].wrench.force.x + h.alloc[0][ux]
    )
    assert pull == pytest.approx(
        -6000.0 * 1.6 * 0.2 + 2.0 * 0.2, abs=1.0
    )  # the reference moved 10 us on


@pytest.mark.parametrize(
    'name, value, reason',
    [
        ('gains.k2', [1.0, -1.0, 1.0], 'gains.k2'),  # refused by the node's callback
        ('gains.lambda', [0.1, 0.1], 'gains.lambda'),
        ('supervisor_timeout_s', 5.0, 'read-only'),  # refused by the backend (descriptor)
        ('mode', 'realtime', 'read-only'),
    ],
)
def test_an_invalid_or_read_only_parameter_is_refused_with_a_reason(make, name, value, reason):
    h = make('mode:=lockstep')
    before = h.node.get_parameter(name).value
    gains = h.node.core.law.gains
    (result,) = h.node.set_parameters([ros.Parameter(name, value=value)])
    assert not result.successful and reason in result.reason.lower().replace(
        'read only', 'read-only'
    )
    after = h.node.get_parameter(name).value
    assert (list(after) if hasattr(after, 'tolist') else after) == (
        list(before) if hasattr(before, 'tolist') else before
    )
    assert h.node.core.law.gains is gains


def test_a_yaml_default_outside_its_range_fails_at_start_up(context):
    with pytest.raises(ros.InvalidParameterValueException):
        ControllerNode(context=context, cli_args=['--ros-args', '-p', 'supervisor_lag_steps:=0'])
    with pytest.raises(ValueError, match='mode'):
        ControllerNode(context=context, cli_args=['--ros-args', '-p', 'mode:=fast'])


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_a_restarted_controller_takes_the_w_hat_in_force_from_the_command_history(
    context, spin_until, mode
):
    """
    The supervisor's commands are transient local on both ends (qos.FDD_COMMAND_QOS).

    A controller that comes up after the supervisor identified a fault (a restart) gets the last
    commands from the history and allocates with their W_hat from its first step.
    """
    supervisor = ros.create_node('supervisor_stand_in', context=context)
    commands = supervisor.create_publisher(
        msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS
    )
    odom = supervisor.create_publisher(
        msg.Odometry, ODOM, qos.sensor_qos(lockstep=True) if mode == 'lockstep' else qos.ODOM_QOS
    )
    identified = [1.0, 1.0, 0.7, 1.0]
    commands.publish(command(0.0, w=identified))  # before the controller exists
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(supervisor)
    controller = ControllerNode(
        context=context,
        cli_args=['--ros-args', '-p', f'mode:={mode}', '-p', STAMPS_FROM_ONE_CLOCK_READING],
    )
    ex.add_node(controller)
    thrust = []
    supervisor.create_subscription(
        msg.Float64MultiArray, THRUSTER_CMD, thrust.append, qos.COMMAND_QOS
    )
    try:
        assert spin_until(ex, lambda: odom.get_subscription_count() >= 1, timeout=10.0)
        assert controller.core.w_hat.tolist() == [1.0] * 4
        ex.spin_once(timeout_sec=0.2)  # the history reaches the new subscription
        s = controller.core.reference.sample(0.0)
        now = controller.get_clock().now().nanoseconds * 1e-9
        odom.publish(convert.state_to_odometry(now, s.pos, s.vel))
        assert spin_until(ex, lambda: len(thrust) >= 1, timeout=5.0)
        assert controller.core.w_hat.tolist() == identified
    finally:
        ex.shutdown()
        controller.destroy_node()
        supervisor.destroy_node()
