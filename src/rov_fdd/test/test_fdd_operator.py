"""
The supervisor's services for the mission layer (issue 26 §5): diagnosis now, W_hat reset, pause.

The pure rules on rov_fdd.supervisor.Supervisor, then the std_srvs services of the node,
each call answered with its result or the reason of a refusal.
"""

import math

import numpy as np
from rov_fdd.config import build_supervisor
from rov_fdd.supervisor import Phase
from rov_fdd.supervisor_node import SupervisorNode
from rov_msgs_py import convert, msg, qos, srv
from rov_msgs_py.codecs import FddCommand
from rov_msgs_py.topics import (
    FDD_COMMAND,
    LEGACY_RESIDUAL_LAYOUT,
    PAUSE_MISSION,
    RESET_W_HAT,
    RESIDUAL,
    RUN_DIAGNOSIS,
    SAFE_STATE,
    STATUS,
)
from test_fdd_nodes import Driver
from test_fdd_support import DT, FDD


def _quiet(sup, t0, n):
    """Step n residual samples far under the threshold from t0; return the commands, next t."""
    out = []
    for k in range(n):
        out += sup.step(t0 + k * DT, 100.0, 400.0, True)
    return out, t0 + n * DT


def test_a_diagnosis_on_request_starts_a_phase_between_phases_only():
    sup = build_supervisor(FDD)
    _, t = _quiet(sup, 0.0, 10)
    assert sup.operator_afd(t) == ''
    assert 'already requested' in sup.operator_afd(t)
    _quiet(sup, t, 2)
    assert sup.phase is Phase.DETECTED and len(sup.phases) == 1
    assert 'under way' in sup.operator_afd(t + 1.0)
    assert any('requested by the operator' in e.message for e in sup.drain_events())
    failed = build_supervisor(FDD)
    failed.w_hat = np.array([1.0, 0.0, 1.0, 1.0])
    assert 'failed thruster' in failed.operator_afd(0.0)


def test_a_reset_gives_the_healthy_w_hat_between_phases_only():
    sup = build_supervisor(FDD)
    sup.w_hat = np.array([1.0, 0.4, 0.7, 1.0])
    assert sup.reset_w_hat(1.0) == ''
    np.testing.assert_array_equal(sup.take_w_hat_update(), np.ones(4))
    assert sup.take_w_hat_update() is None
    sup.request_afd(2.0)
    _quiet(sup, 2.0, 2)
    assert 'under way' in sup.reset_w_hat(2.1)


def test_a_pause_holds_the_reference_and_a_resume_re_arms_as_a_release():
    sup = build_supervisor(FDD)
    warm = FDD['detection.warmup_s']
    commands, t = _quiet(sup, 0.0, int((warm + 1.0) / DT))
    assert not commands[-1].hold
    assert sup.pause(t, True) == 'mission paused: reference frozen'
    assert 'already paused' in sup.pause(t, True)
    commands, t = _quiet(sup, t, 5)
    assert all(c.hold and not c.afd_active for c in commands)
    assert sup.armed and sup.phase is Phase.NOMINAL  # detection goes on while paused
    assert sup.pause(t, False) == 'mission resumed: reference released'
    commands, t = _quiet(sup, t, 1)
    assert not commands[-1].hold and not sup.armed  # re-arms as after a phase


def test_the_supervisor_node_answers_the_three_services(context, spin_until):
    node = SupervisorNode(
        context=context, cli_args=['--ros-args', '-p', 'detection.warmup_s:=0.0']
    )
    dr = Driver(context, node, spin_until)
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    statuses = dr.sub(msg.DiagnosticArray, STATUS)
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    dr.connected(res)
    clients = {
        name: dr.d.create_client(kind, name)
        for name, kind in (
            (RUN_DIAGNOSIS, srv.Trigger),
            (RESET_W_HAT, srv.Trigger),
            (PAUSE_MISSION, srv.SetBool),
        )
    }
    assert spin_until(dr.ex, lambda: all(c.service_is_ready() for c in clients.values()), 10.0)

    def call(name, request):
        future = clients[name].call_async(request)
        assert spin_until(dr.ex, future.done, timeout=5.0)
        return future.result()

    r = call(RUN_DIAGNOSIS, srv.Trigger.Request())
    assert not r.success and r.message == 'refused: no residual yet'
    t = 100.0
    for k in range(3):
        res.publish(
            convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, t + k * DT], LEGACY_RESIDUAL_LAYOUT)
        )
    assert spin_until(dr.ex, lambda: node.step.order.newest >= t + 2 * DT - 1e-9, timeout=5.0)
    r = call(PAUSE_MISSION, srv.SetBool.Request(data=True))
    assert r.success and r.message == 'mission paused: reference frozen'

    def paused_in_status():
        return statuses and {kv.key: kv.value for kv in statuses[-1].status[0].values}['paused']

    assert spin_until(dr.ex, lambda: paused_in_status() == 'True', timeout=5.0)  # for the report
    commands.clear()
    res.publish(
        convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, t + 3 * DT], LEGACY_RESIDUAL_LAYOUT)
    )
    assert spin_until(dr.ex, lambda: commands, timeout=5.0)
    held = FddCommand.from_values(commands[-1].data)
    assert held.hold and math.isclose(held.stamp, t + 3 * DT, abs_tol=1e-6)
    node.supervisor.w_hat = np.array([1.0, 1.0, 0.7, 1.0])
    r = call(RESET_W_HAT, srv.Trigger.Request())
    assert r.success and list(node.supervisor.w_hat) == [1.0, 1.0, 1.0, 1.0]
    r = call(RUN_DIAGNOSIS, srv.Trigger.Request())
    assert r.success and 'AFD phase' in r.message
    r = call(RUN_DIAGNOSIS, srv.Trigger.Request())
    assert not r.success and 'already requested' in r.message
    res.publish(
        convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, t + 4 * DT], LEGACY_RESIDUAL_LAYOUT)
    )
    assert spin_until(dr.ex, lambda: node.supervisor.phase is Phase.DETECTED, timeout=5.0)
    dr.close()


def test_the_safe_state_ends_the_mission_for_good():
    sup = build_supervisor(FDD)
    warm = FDD['detection.warmup_s']
    _, t = _quiet(sup, 0.0, int((warm + 1.0) / DT))
    sup.end_mission(t, 'zero: rank(B W_hat) = 2 < 3')
    assert any('mission ended by the safe state' in e.message for e in sup.drain_events())
    commands = []
    for k in range(int(2.0 / DT)):  # far over the threshold: no phase any more
        commands += sup.step(t + k * DT, 5000.0, 400.0, True)
    assert sup.phases == [] and all(c.hold and not c.afd_active for c in commands)
    assert 'safe state' in sup.operator_afd(t + 3.0)
    assert sup.pause(t + 3.0, False).startswith('refused: the mission ended')
    assert sup.paused


def test_a_hold_starts_at_the_stamp_of_the_safe_state_or_the_pause():
    """A residual sample stamped before the decision (a lagging detector) is answered unheld."""
    sup = build_supervisor(FDD)
    warm = FDD['detection.warmup_s']
    _, t = _quiet(sup, 0.0, int((warm + 1.0) / DT))
    sup.end_mission(t + 0.3, 'hold: demand outside the attainable set')
    late = sup.step(t + 0.1, 100.0, 400.0, True) + sup.step(t + 0.2, 100.0, 400.0, True)
    after = sup.step(t + 0.3, 100.0, 400.0, True) + sup.step(t + 0.4, 100.0, 400.0, True)
    assert [c.hold for c in late] == [False, False] and [c.hold for c in after] == [True, True]
    paused = build_supervisor(FDD)
    _, t = _quiet(paused, 0.0, 10)
    paused.pause(t + 0.1, True)
    assert [c.hold for c in paused.step(t, 100.0, 400.0, True)] == [False]
    assert [c.hold for c in paused.step(t + 0.1, 100.0, 400.0, True)] == [True]


def test_the_supervisor_node_holds_on_the_controllers_safe_state(context, spin_until):
    node = SupervisorNode(
        context=context, cli_args=['--ros-args', '-p', 'detection.warmup_s:=0.0']
    )
    dr = Driver(context, node, spin_until)
    commands = dr.sub(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    safe = dr.pub(msg.DiagnosticArray, SAFE_STATE, qos.LATCHED_QOS)
    dr.connected(res, safe)
    t = 50.0
    res.publish(convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, t], LEGACY_RESIDUAL_LAYOUT))
    assert spin_until(dr.ex, lambda: node.step.order.newest >= t - 1e-9, timeout=5.0)
    arr = msg.DiagnosticArray()
    st = msg.DiagnosticStatus()
    st.name, st.level, st.message = 'rov_control: safe state', msg.DiagnosticStatus.ERROR, 'x'
    st.values = [
        msg.KeyValue(key=k, value=v)
        for k, v in (('t', repr(t)), ('action', 'zero'), ('reason', 'rank 2 < 3'))
    ]
    arr.status = [st]
    safe.publish(arr)
    assert spin_until(dr.ex, lambda: node.supervisor.mission_ended, timeout=5.0)
    commands.clear()
    res.publish(convert.array_msg([0.0, 0.0, 0.0, 100.0, 400.0, t + DT], LEGACY_RESIDUAL_LAYOUT))
    assert spin_until(dr.ex, lambda: commands, timeout=5.0)
    assert FddCommand.from_values(commands[-1].data).hold
    client = dr.d.create_client(srv.SetBool, PAUSE_MISSION)
    assert spin_until(dr.ex, client.service_is_ready, 10.0)
    future = client.call_async(srv.SetBool.Request(data=False))
    assert spin_until(dr.ex, future.done, timeout=5.0)
    r = future.result()
    assert not r.success and 'safe state' in r.message
    dr.close()
