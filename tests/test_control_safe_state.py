"""
The safe state (rov_control.safe_state, issue 26 section 4): the per-step test and the policy.

Pure tests of `SafeStateMonitor` and of `ControllerCore` with it, then the bundled two_lost and
three_lost scenarios in the closed loop (rov_eval.closed_loop, the controller node's
ControllerCore), with the decision time, the drift after it and the thrust after it.
"""

import json
import math
import os
from pathlib import Path
import subprocess
import sys
import timeit

import numpy as np
import pytest
from ros_param_file import params_for_node
from rov_bringup.run_report import build_summary, RunRecord, Series, SUMMARY_KEYS
import rov_control
from rov_control.capability import CapabilityModel, ThrustLimits
from rov_control.controller_node import ControllerNode
from rov_control.core import ControllerCore
from rov_control.safe_state import (
    CONTINUE,
    FastGauge,
    from_status_values,
    HOLD,
    MISSION,
    RANK,
    SafeStateMonitor,
    STATUS_NAME,
    UNATTAINABLE,
    ZERO,
)
from rov_eval import closed_loop
from rov_model.model import ModelParameters, rotation, ThrusterGeometry
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.pytest_fixtures import next_domain_id
from rov_msgs_py.topics import (
    DIAGNOSTICS,
    FDD_COMMAND,
    FDD_COMMAND_LAYOUT,
    ODOM,
    SAFE_STATE,
    THRUSTER_CMD,
)

CONFIG = Path(rov_control.__file__).with_name('config') / 'controller.yaml'
PARAMS = ModelParameters.from_yaml()
U_MAX = 3500.0
MODEL = CapabilityModel(
    ThrusterGeometry.from_yaml().matrix, ThrustLimits.symmetric(U_MAX), 1e-6, 1e-9
)
DT = 0.005


def monitor(policy='hold_or_zero', unattainable_s=1.0) -> SafeStateMonitor:
    return SafeStateMonitor(MODEL, policy, unattainable_s)


@pytest.mark.parametrize(
    'w_hat', [(1, 1, 1, 1), (1, 0.4, 0.7, 1), (0, 1, 1, 1), (0.1, 1, 0.05, 1)]
)
def test_fast_gauge_equals_the_attainable_sets_gauge(w_hat):
    a = MODEL.attainable(w_hat)
    fast = FastGauge(a)
    rng = np.random.default_rng(3)
    for tau in rng.normal(scale=8000.0, size=(300, 3)):
        assert fast(*tau.tolist()) == pytest.approx(float(a.gauge(tau)), rel=1e-12, abs=1e-15)


def test_the_per_step_test_costs_microseconds():
    """At most 6 facets in plain floats: under 20 us per step (measured 2.2 us; numpy 43 us)."""
    m = monitor()
    tau = (1000.0, -500.0, 200.0)
    n = 20000
    per_call = timeit.timeit(lambda: m.observe(1.0, tau, 0.3), number=n) / n
    assert per_call < 20e-6, f'{per_call * 1e6:.1f} us per step'


def test_rank_deficient_w_hat_ends_the_mission_at_once():
    m = monitor()
    assert m.observe(0.0, (10.0, 0.0, 0.0), 0.0) is None
    m.set_w_hat((0.0, 0.0, 1.0, 1.0))
    assert m.observe(0.005, (10.0, 0.0, 0.0), 0.0) == RANK
    d = m.decide(0.005, RANK, np.array([10.0, 0.0, 0.0]))
    assert d.action == ZERO and m.mode == ZERO  # a rank-2 set holds no general compensation
    assert 'rank(B W_hat) = 2' in d.reason
    assert m.observe(0.01, (10.0, 0.0, 0.0), 0.0) is None


def first_decision(m: SafeStateMonitor, demands: list) -> float | None:
    """Feed demands at DT steps from t = 0; return the step time of the first decision."""
    for k, tau in enumerate(demands):
        if m.observe(k * DT, tau, 0.0) is not None:
            return k * DT
    return None


def test_demand_outside_for_unattainable_s_net_of_the_time_inside_ends_the_mission():
    out, inside = (4.0 * 4 * U_MAX, 0.0, 0.0), (0.0, 0.0, 0.0)
    assert first_decision(monitor(unattainable_s=1.0), [out] * 201) == pytest.approx(1.0)
    # a step inside now and then takes one step off the count, not all of it
    hovering = ([out] * 9 + [inside]) * 30
    assert first_decision(monitor(unattainable_s=1.0), hovering) == pytest.approx(1.24)  # 8 / 10
    # as long inside as outside before: the count starts again from 0
    back = [out] * 100 + [inside] * 100 + [out] * 199
    assert first_decision(monitor(unattainable_s=1.0), back) is None
    assert first_decision(monitor(unattainable_s=1.0), back + [out]) == pytest.approx(1.995)


def test_the_test_is_in_the_body_frame():
    """The demand (world) is tested as B_psi(psi)^T tau, the body wrench A(W_hat) holds."""
    m = monitor(unattainable_s=DT)
    a = MODEL.healthy
    rng = np.random.default_rng(4)
    for tau, psi in zip(rng.normal(scale=8000.0, size=(50, 3)), rng.uniform(-4, 4, 50)):
        m.observe(0.0, tau.tolist(), float(psi))
        assert m._last_gamma == pytest.approx(float(a.gauge(rotation(psi).T @ tau)), rel=1e-12)


@pytest.mark.parametrize(
    'policy, compensation, action',
    [
        ('hold_or_zero', (100.0, 100.0, 10.0), HOLD),
        ('hold_or_zero', (1e6, 0.0, 0.0), ZERO),
        ('zero', (100.0, 100.0, 10.0), ZERO),
        ('continue', (100.0, 100.0, 10.0), CONTINUE),
    ],
)
def test_policy(policy, compensation, action):
    m = monitor(policy)
    d = m.decide(2.0, UNATTAINABLE, np.array(compensation))
    assert (d.action, d.policy, d.t, m.mode) == (action, policy, 2.0, action)
    assert m.summary()['action'] == action and m.summary()['t'] == 2.0


def test_a_hold_that_cannot_be_kept_either_goes_to_zero():
    m = monitor()
    m.decide(1.0, UNATTAINABLE, np.array([100.0, 100.0, 10.0]))
    assert m.mode == HOLD
    m.decide(3.0, UNATTAINABLE, np.array([100.0, 100.0, 10.0]))
    s = m.summary()
    assert m.mode == ZERO and s['t'] == 1.0 and s['action'] == ZERO
    assert [d['action'] for d in s['decisions']] == [HOLD, ZERO]


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match='policy'):
        monitor('stop')
    with pytest.raises(ValueError, match='unattainable_s'):
        monitor(unattainable_s=0.0)
    flat = dict(params_for_node(CONFIG), **{'safe_state.extra': 1.0})
    with pytest.raises(ValueError, match='unknown keys'):
        ControllerCore.from_param_dict(flat, PARAMS, U_MAX)


def test_core_holds_for_good_then_zero_thrust():
    """ControllerCore applies the decision from the next step; releases are ignored after it."""
    flat = dict(params_for_node(CONFIG), **{'safe_state.unattainable_s': 0.05})
    core = ControllerCore.from_param_dict(flat, PARAMS, U_MAX)
    assert core.safe_state.mode == MISSION
    far = np.array([0.0, 0.0, math.pi / 2])  # 30 m off the reference's start: a huge demand
    t = 0.0
    while not core.take_safe_state_decisions():
        core.step(t, far, np.zeros(3))
        t += DT
        assert t < 1.0
    assert core.safe and core.held
    core.release(t)
    assert core.held
    out = core.step(t, far, np.zeros(3))
    assert out.reference.pos.tolist() == pytest.approx(far.tolist())
    core.set_w_hat((0.0, 0.0, 1.0, 1.0))
    core.step(t + DT, far, np.zeros(3))
    (d,) = core.take_safe_state_decisions()
    assert d.code == RANK and d.action == ZERO
    out = core.step(t + 2 * DT, far + 1.0, np.ones(3))
    assert out.valid and out.u.tolist() == [0.0] * 4 and out.tau_c.tolist() == [0.0] * 3


def drift_and_thrust(s: dict, t_from: float) -> tuple[float, float]:
    """Return the vehicle's position change (m) and the largest |u_i| (N) after t_from."""
    tr = s['trace']
    after = tr['t'] > t_from
    x = tr['x1'][after, :2]
    return float(np.hypot(*(x[-1] - x[0]))), float(np.abs(tr['u'][after]).max())


def test_two_lost_commands_zero_thrust_once_w_hat_is_rank_deficient():
    """
    two_lost: thrusters 1, 2 at 5, 6 s; one AFD phase fits the pair: W_hat = [0, 0, 1, 1].

    rank(B W_hat) = 2 at ~24.5 s: no hold is attainable in a plane of (X, Y, N), zero thrust to
    the end (the mission's demand was outside A(W_hat = I) ~16 s by then, under unattainable_s).
    """
    s = closed_loop.run('two_lost', 0, record=True)
    ss = s['safe_state']
    (zero,) = ss['decisions']
    assert (zero['code'], zero['action'], zero['policy']) == (RANK, ZERO, 'hold_or_zero')
    assert 20.0 < ss['t'] == zero['t'] < 30.0
    assert s['w_hat_final'] == [0.0, 0.0, 1.0, 1.0]
    drift, thrust = drift_and_thrust(s, zero['t'] + 2 * DT)
    assert thrust == 0.0
    assert drift < 0.3 * (39.0 - zero['t'])  # with the current (0.28 m/s) and the tether, no more


def test_three_lost_holds_with_the_healthy_estimate():
    """
    three_lost: W_hat stays I (three faults are not identified); the demand ends the mission.

    The hold is what the policy gives for W_hat = I (its compensation is attainable there); the
    one thruster left cannot keep it, and the hold's own demand leaves A(I) only after the run.
    """
    s = closed_loop.run('three_lost', 0, record=True)
    ss = s['safe_state']
    (hold,) = ss['decisions']
    assert (hold['code'], hold['action']) == (UNATTAINABLE, HOLD)
    assert 25.0 < hold['t'] < 35.0
    assert s['w_hat_final'] == [1.0, 1.0, 1.0, 1.0]
    assert s['afd_phases'][0]['decision'] == 'invalid'
    drift, thrust = drift_and_thrust(s, hold['t'])
    assert drift < 10.0 and thrust <= U_MAX


def test_the_paper_run_never_enters_the_safe_state():
    """No `safe_state` key: the paper run's demand is outside A(W_hat) 6.0 s at most."""
    assert 'safe_state' not in closed_loop.run('paper', 0)


def test_the_node_reports_the_decision_as_error_on_diagnostics_and_commands_zero(
    context, spin_until
):
    """A rank-2 W_hat from the supervisor: the next step decides, /diagnostics says ERROR."""
    # limits far from what a busy host adds to a sample's age: no sample dropped as late, and the
    # watchdog's first zero thrust (a quarter of odom_timeout_s) long after the test: the thrust
    # commands are the two steps' answers
    controller = ControllerNode(
        context=context,
        cli_args=[
            '--ros-args',
            '-p',
            'mode:=realtime',
            '-p',
            'odom_max_age_s:=0.5',
            '-p',
            'odom_timeout_s:=30.0',
        ],
    )
    stand_in = ros.create_node('supervisor_stand_in', context=context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(controller)
    ex.add_node(stand_in)
    statuses, thrust = [], []
    stand_in.create_subscription(
        msg.DiagnosticArray,
        DIAGNOSTICS,
        lambda m: statuses.extend(st for st in m.status if st.name == STATUS_NAME),
        10,
    )
    stand_in.create_subscription(
        msg.Float64MultiArray, THRUSTER_CMD, lambda m: thrust.append(list(m.data)), 10
    )
    latched = []  # the supervisor's input: the decision on SAFE_STATE
    stand_in.create_subscription(msg.DiagnosticArray, SAFE_STATE, latched.append, qos.LATCHED_QOS)
    commands = stand_in.create_publisher(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    odom = stand_in.create_publisher(msg.Odometry, ODOM, qos.ODOM_QOS)
    try:
        assert spin_until(ex, lambda: odom.get_subscription_count() >= 1, timeout=10.0)
        commands.publish(convert.array_msg([0.0] * 7 + [0.0, 0.0, 1.0, 1.0], FDD_COMMAND_LAYOUT))
        assert spin_until(ex, lambda: controller.schedule.in_force is not None, timeout=5.0)
        s = controller.core.reference.sample(0.0)
        for k in range(2):
            now = controller.get_clock().now().nanoseconds * 1e-9
            odom.publish(convert.state_to_odometry(now, s.pos, s.vel))
            assert spin_until(ex, lambda: len(thrust) > k, timeout=5.0)
        assert spin_until(
            ex, lambda: any(st.level == msg.DiagnosticStatus.ERROR for st in statuses), 5.0
        )
        st = next(st for st in statuses if st.level == msg.DiagnosticStatus.ERROR)
        kv = {v.key: v.value for v in st.values}
        assert (kv['action'], kv['code'], kv['policy']) == (ZERO, RANK, 'hold_or_zero')
        assert st.message.startswith('mission ended, zero: rank(B W_hat) = 2')
        assert thrust[-1] == [0.0] * 4
        assert spin_until(ex, lambda: latched, timeout=5.0)
        kv = {v.key: v.value for v in latched[-1].status[0].values}
        assert (kv['action'], kv['code']) == (ZERO, RANK) and float(kv['t']) > 0.0
    finally:
        ex.shutdown()
        controller.destroy_node()
        stand_in.destroy_node()


def test_summary_json_gets_safe_state_only_from_a_decision():
    """build_summary: SUMMARY_KEYS as before, `safe_state` after them once there is a decision."""
    rec = RunRecord('x', 0.0, *(Series.from_rows([], w) for w in (6, 3, 4, 5, 6, 10, 4)))
    assert tuple(build_summary(rec)) == SUMMARY_KEYS
    values = {
        't (s)': repr(24.56),
        'code': RANK,
        'reason': 'rank(B W_hat) = 2 < 3',
        'policy': 'hold_or_zero',
        'action': ZERO,
        'w_hat': '0.0,0.0,1.0,1.0',
        'utilisation': 'inf',
    }
    rec.extra['safe_state'] = [from_status_values(values)]
    s = build_summary(rec)
    assert tuple(s) == (*SUMMARY_KEYS, 'safe_state')
    ss = s['safe_state']
    assert (ss['t'], ss['action'], ss['w_hat']) == (24.56, ZERO, [0.0, 0.0, 1.0, 1.0])
    assert ss['utilisation'] is None  # inf is no JSON number
    assert ss['decisions'] == rec.extra['safe_state']


@pytest.mark.slow
def test_graph_two_lost_writes_the_safe_state_to_summary_json(tmp_path):
    """
    The whole graph (in-process): the node's /diagnostics decision reaches summary.json.

    The closed loop cannot show it: the controller node's ERROR status, the recorder, the report.
    Same decision as the closed loop (test_two_lost_...).
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_LOCALHOST_ONLY', None)
    root = Path(__file__).resolve().parent.parent
    cmd = [
        sys.executable,
        str(root / 'scripts' / 'run_graph.py'),
        '--scenario',
        'two_lost',
        '--in-process',
        '--seed',
        '0',
        '--no-figures',
        '--no-mcap',
        '--quiet',
        '--out',
        str(tmp_path),
        '--domain',
        str(next_domain_id()),
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / 'summary.json').read_text())
    ss = summary['safe_state']
    assert (ss['code'], ss['action'], ss['policy']) == (RANK, ZERO, 'hold_or_zero')
    assert ss['t'] == pytest.approx(closed_loop.run('two_lost', 0)['safe_state']['t'])
    assert tuple(summary)[:-1] == SUMMARY_KEYS
