"""
/diagnostics: the shared Updater (rov_msgs_py.diagnostics) and each node's statuses, in-process.

A status name is '<node name>: <task>' (diagnostic_updater's); the period is long in the tests of
a change of level, so a status that comes at once came from force_update.
"""

import math
import time
from types import SimpleNamespace

import numpy as np
import pytest
from rov_msgs_py import convert, diagnostics, msg, qos, ros
from rov_msgs_py.topics import (
    DIAGNOSTICS,
    ISOLATION,
    ISOLATION_LAYOUT,
    LEGACY_RESIDUAL_LAYOUT,
    ODOM,
    RESIDUAL,
    THRUSTER_CMD,
    WRENCH_CMD,
)
from test_fdd_nodes import Driver, DT

LONG_PERIOD = ['-p', 'diagnostic_updater.period:=30.0']


def statuses(arrays: list, name: str) -> list:
    """Return the statuses called `name` in the received DiagnosticArrays, in order."""
    return [s for a in arrays for s in a.status if s.name == name]


def values(status) -> dict:
    return {kv.key: kv.value for kv in status.values}


def test_thruster_state_and_value_format():
    assert diagnostics.thruster_state(1.0, 0.95, 0.05) == 'healthy'
    assert diagnostics.thruster_state(0.95, 0.95, 0.05) == 'healthy'
    assert diagnostics.thruster_state(0.6, 0.95, 0.05) == 'degraded'
    assert diagnostics.thruster_state(0.05, 0.95, 0.05) == 'failed'
    assert diagnostics.format_value(0.1 + 0.2) == '0.3'
    assert diagnostics.format_value(3) == '3' and diagnostics.format_value(True) == 'True'
    d = diagnostics.settings()
    assert d['diagnostic_updater.period'] == 1.0 and d['diagnostics.qos_depth'] == 1


def test_updater_names_levels_period_and_force_update(context, spin_until, spin_for):
    node = ros.create_node('diag_target', context=context)
    updater = diagnostics.Updater(node)
    assert node.get_parameter('diagnostic_updater.period').value == 1.0
    level = [diagnostics.OK]

    def fill(st):
        st.summary(level[0], 'all well' if level[0] == diagnostics.OK else 'trouble')
        st.add('ratio', 2.0 / 3.0)
        st.add('count', 7)

    updater.add('task one', fill)
    updater.add('silent', lambda st: None)
    probe = ros.create_node('diag_probe', context=context)
    got = []
    probe.create_subscription(msg.DiagnosticArray, DIAGNOSTICS, got.append, qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(node)
    ex.add_node(probe)
    assert spin_until(ex, lambda: len(got) >= 1, timeout=5.0)
    start = time.monotonic()
    n = len(got)
    spin_for(ex, 2.5)
    # once a second on the steady clock
    assert len(got) - n in (2, 3), time.monotonic() - start
    one, silent = got[-1].status
    assert one.name == 'diag_target: task one' and one.hardware_id == 'rov'
    assert one.level == diagnostics.OK and one.message == 'all well'
    assert values(one) == {'ratio': '0.666667', 'count': '7'}
    # a task that sets nothing: diagnostic_updater's default status
    assert silent.level == diagnostics.ERROR and silent.message == 'No message was set'
    assert got[-1].header.stamp.sec > 0  # the node's clock
    # force_update: at once, not at the next period
    n = len(got)
    level[0] = diagnostics.WARN
    updater.force_update()
    assert spin_until(ex, lambda: len(got) > n, timeout=0.5)
    assert got[-1].status[0].level == diagnostics.WARN
    ex.shutdown()
    node.destroy_node()
    probe.destroy_node()


def test_input_monitor_rate_age_and_staleness():
    mon = diagnostics.InputMonitor('odom', 0.2)
    st = diagnostics.Status('n: t', 'rov')
    assert mon.fill(st) is True
    assert dict(st.values)['odom age (s)'] == 'none yet'
    for _ in range(10):
        mon.tick()
        time.sleep(0.01)
    st = diagnostics.Status('n: t', 'rov')
    assert mon.fill(st) is False
    kv = dict(st.values)
    assert kv['odom samples'] == '10'
    assert 20.0 <= float(kv['odom rate (Hz)']) <= 50.0  # 10 in 0.1 s, counted over 0.2 s
    time.sleep(0.25)
    assert mon.stale() is True


def test_supervisor_reports_phase_and_thrusters_at_once(context, spin_until):
    from rov_fdd.supervisor_node import SupervisorNode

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
        '-p',
        'supervisor.w_hat_restore_wall_s:=0.0',
        *LONG_PERIOD,
    ]
    node = SupervisorNode(context=context, cli_args=params)
    dr = Driver(context, node, spin_until)
    diag = dr.sub(msg.DiagnosticArray, DIAGNOSTICS)
    res = dr.pub(msg.Float64MultiArray, RESIDUAL)
    iso = dr.pub(msg.Float64MultiArray, ISOLATION)
    dr.connected(res, iso)
    assert spin_until(dr.ex, lambda: node.step.started, timeout=5.0)
    node.diagnostics.force_update()
    assert spin_until(dr.ex, lambda: diag, timeout=5.0)
    names = [s.name for s in diag[-1].status]
    assert names == ['rov_fdd_supervisor: fdd'] + [
        f'rov_fdd_supervisor: thruster {i}' for i in range(1, 5)
    ]
    fdd = diag[-1].status[0]
    assert values(fdd)['phase'] == 'nominal'
    assert {'reason', 'decision', 'residual rate (Hz)', 'residual age (s)'} <= set(values(fdd))
    for s in diag[-1].status[1:]:
        assert s.level == diagnostics.OK
        assert values(s) == {'w_hat': '1.0000', 'state': 'healthy', 'since (s)': 'start-up'}

    def residual(t, norm):
        res.publish(convert.array_msg([0.0, 0.0, 0.0, norm, 400.0, t], LEGACY_RESIDUAL_LAYOUT))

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
    # each transition went out at once (the period is 30 s)
    phases = [values(s)['phase'] for s in statuses(diag, 'rov_fdd_supervisor: fdd')]
    assert 'detected' in phases and 'injecting' in phases
    assert spin_until(
        dr.ex,
        lambda: values(statuses(diag, 'rov_fdd_supervisor: fdd')[-1])['phase'] == 'deciding',
        timeout=2.0,
    )
    t0 = node.supervisor.current_t0
    iso.publish(
        convert.array_msg(
            [k * DT, t0, 1.0, 1e-3, 2e-3, 3e-3, 3.0, 1.0, 1.0, 0.7, 1.0, 1.0], ISOLATION_LAYOUT
        )
    )
    name = 'rov_fdd_supervisor: thruster 3'
    assert spin_until(
        dr.ex, lambda: statuses(diag, name)[-1].level == diagnostics.WARN, timeout=2.0
    )
    third = values(statuses(diag, name)[-1])
    assert third['state'] == 'degraded' and third['w_hat'] == '0.7000'
    assert float(third['since (s)']) == pytest.approx(k * DT, abs=2 * DT)
    assert statuses(diag, 'rov_fdd_supervisor: thruster 2')[-1].level == diagnostics.OK
    last = values(statuses(diag, 'rov_fdd_supervisor: fdd')[-1])
    assert last['decision'] == 'fault' and last['isolated thruster'] == '3'
    assert not math.isnan(float(last['r'].split(',')[0]))
    # an invalid residual: WARN at once
    k += 1
    res.publish(convert.array_msg([math.nan] * 4 + [400.0, k * DT], LEGACY_RESIDUAL_LAYOUT))
    fdd = 'rov_fdd_supervisor: fdd'
    assert spin_until(
        dr.ex, lambda: statuses(diag, fdd)[-1].level == diagnostics.WARN, timeout=1.0
    )
    assert statuses(diag, fdd)[-1].message.startswith('invalid residual at t = ')
    dr.close()


def spin_diagnostics(context, *nodes):
    """Return (executor, received DiagnosticArrays) for nodes spun with a probe node."""
    probe = ros.create_node('diag_probe', context=context)
    got = []
    probe.create_subscription(msg.DiagnosticArray, DIAGNOSTICS, got.append, qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for node in (*nodes, probe):
        ex.add_node(node)
    return ex, got


def command_peer(context, ex, spin_until):
    """Return (node, its /rov/thrusters/cmd publisher), spun by ex and matched."""
    peer = ros.create_node('diag_peer', context=context)
    pub = peer.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
    ex.add_node(peer)
    assert spin_until(ex, lambda: pub.get_subscription_count() >= 1, timeout=10.0)
    return peer, pub


def test_isolator_reports_each_result_at_once(context, spin_until):
    from rov_fdd.isolation import IsolationResult
    from rov_fdd.isolator_node import IsolatorNode

    node = IsolatorNode(context=context, cli_args=['--ros-args', *LONG_PERIOD])
    ex, got = spin_diagnostics(context, node)
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got, timeout=5.0)
    (first,) = got[-1].status
    assert first.name == 'rov_fdd_isolator: isolation' and first.level == diagnostics.OK
    assert values(first)['results'] == '0'
    node.results.append(
        IsolationResult(
            12.0, 2.0, None, np.full(3, math.nan), None, np.ones(4), False, 'gap in the window'
        )
    )
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got[-1].status[0].level == diagnostics.WARN, timeout=1.0)
    kv = values(got[-1].status[0])
    assert kv['last t0 (s)'] == '2.000' and kv['last reason'] == 'gap in the window'
    assert 'without a valid decision' in got[-1].status[0].message
    ex.shutdown()
    node.destroy_node()


def test_fault_emulator_warns_at_once_while_emulating(context, spin_until):
    from rov_driver.fault_emulator_node import FaultEmulatorNode

    node = FaultEmulatorNode(context=context, cli_args=['--ros-args', *LONG_PERIOD])
    ex, got = spin_diagnostics(context, node)
    peer, pub = command_peer(context, ex, spin_until)
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got, timeout=5.0)
    assert got[-1].status[0].name == 'rov_fault_emulator: fault emulation'
    assert got[-1].status[0].level == diagnostics.OK
    node.set_parameters([ros.Parameter('thruster_efficiency', value=[1.0, 0.5, 1.0, 1.0])])
    pub.publish(msg.Float64MultiArray(data=[10.0, 10.0, 10.0, 10.0]))
    assert spin_until(ex, lambda: got[-1].status[0].level == diagnostics.WARN, timeout=1.0)
    kv = values(got[-1].status[0])
    assert kv['efficiency in force'] == '1.0000, 0.5000, 1.0000, 1.0000'
    assert kv['forwarded'] == '0' and kv['thruster command samples'] == '1'
    ex.shutdown()
    node.destroy_node()
    peer.destroy_node()


def test_driver_reports_the_watchdog_at_once_and_navigation(context, spin_until):
    from rov_driver.vehicle_driver_node import VehicleDriverNode

    node = VehicleDriverNode(
        context=context, cli_args=['--ros-args', '-p', 'command_timeout_s:=0.3', *LONG_PERIOD]
    )
    ex, got = spin_diagnostics(context, node)
    peer, pub = command_peer(context, ex, spin_until)
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got, timeout=5.0)
    commands, nav = got[-1].status
    assert commands.name == 'rov_vehicle_driver: commands' and commands.level == diagnostics.WARN
    assert nav.name == 'rov_vehicle_driver: navigation' and nav.level == diagnostics.WARN
    assert {'navigation rate (Hz)', 'navigation age (s)', 'forwarded', 'rejected'} <= set(
        values(nav)
    )
    n = len(got)
    pub.publish(msg.Float64MultiArray(data=[0.0, 0.0, 0.0, 0.0]))
    # commands came (OK, at once), then stopped: the watchdog's neutral is ERROR, at once
    assert spin_until(ex, lambda: got[-1].status[0].level == diagnostics.ERROR, timeout=2.0)
    levels = [a.status[0].level for a in got[n:]]
    assert levels == [diagnostics.OK, diagnostics.ERROR]
    assert values(got[-1].status[0])['watchdog expirations'] == '1'
    ex.shutdown()
    node.destroy_node()
    peer.destroy_node()


def test_controller_and_simulator_statuses(context, spin_until):
    from rov_control.controller_node import ControllerNode
    from rov_sim.sim_node import SimNode
    from test_control_node import _scenario_arguments

    sim = SimNode(
        context=context,
        cli_args=['--ros-args', '-p', 'scenario:=nominal', '-p', 'mode:=lockstep', *LONG_PERIOD],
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
            '-p',
            'supervisor_timeout_s:=0.3',
            *LONG_PERIOD,
        ],
    )
    ex, got = spin_diagnostics(context, sim, ctl)
    try:
        # no supervisor: the FDD link is lost after 0.3 s, reported at once (the period is 30 s)
        assert spin_until(
            ex,
            lambda: any(
                s.level == diagnostics.ERROR for s in statuses(got, 'rov_control: fdd link')
            ),
            timeout=5.0,
        )
        link = values(statuses(got, 'rov_control: fdd link')[-1])
        assert link['w_hat in force'] == '1.0000, 1.0000, 1.0000, 1.0000'
        assert link['outages'] == '1'
        assert spin_until(ex, lambda: sim.plant.t >= 2.0, timeout=20.0)
        n = len(got)
        ctl.diagnostics.force_update()
        sim.diagnostics.force_update()
        assert spin_until(ex, lambda: len(got) >= n + 2, timeout=2.0)
        names = {s.name: s for a in got[n:] for s in a.status}
        assert set(names) == {
            'rov_control: odometry',
            'rov_control: fdd link',
            'rov_control: allocation',
            'rov_control: safe state',
            'rov_sim: simulation',
        }
        odom, alloc = names['rov_control: odometry'], names['rov_control: allocation']
        safe = names['rov_control: safe state']
        assert safe.level == diagnostics.OK and safe.message == 'mission running'
        assert values(safe)['policy'] == 'hold_or_zero' and values(safe)['mode'] == 'mission'
        assert odom.level == diagnostics.OK and odom.message == 'tracking'
        assert float(values(odom)['odometry rate (Hz)']) > 10.0
        assert alloc.level == diagnostics.OK and int(values(alloc)['steps']) > 0
        assert {'max unattained X (N)', 'saturated steps', 'injection saturated steps'} <= set(
            values(alloc)
        )
        simulation = names['rov_sim: simulation']
        assert simulation.level == diagnostics.OK and simulation.hardware_id == 'rov'
        kv = values(simulation)
        assert kv['true w'] == '1.0000, 1.0000, 1.0000, 1.0000' and kv['scenario'] == 'nominal'
        assert float(kv['thruster command rate (Hz)']) > 10.0
        # a step whose demand was not attained: WARN at once, with the unattained wrench
        saturated = SimpleNamespace(
            allocation=SimpleNamespace(status='saturated'),
            injection_saturated=False,
            unattained=np.array([0.0, -120.0, 3.0]),
        )
        ctl._note_allocation(saturated)
        name = 'rov_control: allocation'
        assert spin_until(
            ex, lambda: statuses(got, name)[-1].level == diagnostics.WARN, timeout=1.0
        )
        kv = values(statuses(got, name)[-1])
        assert kv['max unattained Y (N)'] == '120' and int(kv['saturated steps']) >= 1
    finally:
        ex.shutdown()
        sim.destroy_node()
        ctl.destroy_node()


def test_detector_reports_an_invalid_sample_at_once(context, spin_until):
    from rov_fdd.detector_node import DetectorNode
    from test_fdd_nodes import wrench

    node = DetectorNode(context=context, cli_args=['--ros-args', *LONG_PERIOD])
    dr = Driver(context, node, spin_until)
    diag = dr.sub(msg.DiagnosticArray, DIAGNOSTICS)
    residuals = dr.sub(msg.Float64MultiArray, RESIDUAL)
    odom = dr.pub(msg.Odometry, ODOM, qos.sensor_qos(True))
    wr = dr.pub(msg.WrenchStamped, WRENCH_CMD)
    dr.connected(odom, wr)
    assert spin_until(dr.ex, lambda: node._pub.get_subscription_count() >= 1, timeout=10.0)
    t0 = node.get_clock().now().nanoseconds * 1e-9
    for k, x2 in enumerate(([0.0, 0.0, 0.0], [0.0, math.nan, 0.0])):
        odom.publish(convert.state_to_odometry(t0 + k * DT, [1.0, 2.0, 0.3], x2))
        wr.publish(wrench(t0 + k * DT, [0.0, 0.0, 0.0]))
        assert spin_until(dr.ex, lambda: len(residuals) >= k + 1, timeout=5.0)
    assert spin_until(dr.ex, lambda: diag, timeout=1.0)  # forced: the period is 30 s
    (status,) = diag[-1].status
    assert status.name == 'rov_fdd_detector: residual' and status.level == diagnostics.WARN
    kv = values(status)
    assert kv['invalid samples'] == '1' and kv['odometry samples'] == '2'
    assert {'wrench rate (Hz)', 'wrench age (s)', 'c1 (N)'} <= set(kv)
    dr.close()


def test_recorder_reports_its_samples(context, spin_until):
    from rov_bringup.recorder import GraphRecorder

    node = GraphRecorder(None, context=context, cli_args=['--ros-args', *LONG_PERIOD])
    ex, got = spin_diagnostics(context, node)
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got, timeout=5.0)
    (status,) = got[-1].status
    assert status.name == 'rov_recorder: recording' and status.level == diagnostics.OK
    assert status.message == 'waiting for samples' and values(status)['samples'] == '0'
    node.samples = 5  # as if five had come since the last update, then none
    node.diagnostics.force_update()
    node.diagnostics.force_update()
    assert spin_until(ex, lambda: got[-1].status[0].level == diagnostics.WARN, timeout=1.0)
    ex.shutdown()
    node.destroy_node()


STATUS_NAMES = (
    'rov_sim: simulation',
    'rov_vehicle_driver: commands',
    'rov_vehicle_driver: navigation',
    'rov_fault_emulator: fault emulation',
    'rov_control: odometry',
    'rov_control: fdd link',
    'rov_control: allocation',
    'rov_fdd_detector: residual',
    'rov_fdd_isolator: isolation',
    'rov_fdd_supervisor: fdd',
    *(f'rov_fdd_supervisor: thruster {i}' for i in range(1, 5)),
    'rov_recorder: recording',
)
"""Every status the graph's nodes publish (the tests above receive each one)."""


def test_aggregator_configuration_puts_each_status_in_one_group():
    from pathlib import Path

    from ros_param_file import params_for_node

    path = Path(__file__).resolve().parent.parent / (
        'src/rov_bringup/rov_bringup/config/diagnostic_aggregator.yaml'
    )
    params = params_for_node(path, '/analyzers')
    groups = {key.split('.')[0] for key in params if '.' in key}
    assert groups == {'thrusters', 'fdd', 'control', 'vehicle', 'recorder'}

    def matches(group: str, name: str) -> bool:
        """GenericAnalyzer.match: startswith, contains or an expected name."""
        return (
            any(name.startswith(p) for p in params.get(f'{group}.startswith', []))
            or any(p in name for p in params.get(f'{group}.contains', []))
            or name in params.get(f'{group}.expected', [])
        )

    for name in STATUS_NAMES:
        assert len([g for g in groups if matches(g, name)]) == 1, name
    for group in groups:
        assert params[f'{group}.type'] == 'diagnostic_aggregator/GenericAnalyzer'
        assert set(params.get(f'{group}.expected', [])) <= set(STATUS_NAMES), group
    assert {params[f'{g}.path'] for g in groups} == {
        'Thrusters',
        'FDD',
        'Control',
        'Vehicle',
        'Recorder',
    }


def test_realtime_controller_reports_dropped_odometry_and_its_ages(context, spin_until, spin_for):
    from test_control_node import Harness, on_track

    h = Harness(
        context,
        spin_until,
        spin_for,
        'mode:=realtime',
        'odom_max_age_s:=0.5',
        'odom_timeout_s:=3.0',
        'diagnostic_updater.period:=30.0',
    )
    got = []
    h.driver.create_subscription(msg.DiagnosticArray, DIAGNOSTICS, got.append, qos.COMMAND_QOS)
    try:
        x1, x2 = on_track(h, 0.0)
        h.send_odom(h.now(), x1, x2)
        assert h.wait_thrust(1)
        h.node.diagnostics.force_update()  # takes the zero thrust before the first odometry
        h.send_odom(h.now() - 1.5, x1, x2)  # 1.5 s old: dropped
        assert spin_until(h.ex, lambda: h.node.freshness.stale == 1, timeout=5.0)
        h.node.diagnostics.force_update()
        name = 'rov_control: odometry'
        assert spin_until(
            h.ex,
            lambda: (
                statuses(got, name) and values(statuses(got, name)[-1])['dropped stale'] == '1'
            ),
            timeout=2.0,
        )
        odom = statuses(got, name)[-1]
        assert odom.level == diagnostics.WARN and odom.message.startswith('1 samples dropped')
        assert 0.0 <= float(values(odom)['age max (ms)']) <= 500.0
        assert {'age p50 (ms)', 'age p99 (ms)', 'odometry rate (Hz)'} <= set(values(odom))
    finally:
        h.close()


def test_recorder_keeps_the_supervisors_pauses_for_the_report(context):
    """Each change of the supervisor status's `paused`, on the recorder's time (run_report)."""
    from rov_bringup.recorder import GraphRecorder
    from rov_msgs_py.convert import sec_to_stamp
    from rov_msgs_py.topics import SUPERVISOR_STATUS

    node = GraphRecorder(None, context=context, cli_args=['--ros-args', *LONG_PERIOD])
    node.time_origin = 100.0
    for stamp, paused in ((101.0, 'False'), (102.0, 'True'), (102.5, 'True'), (104.0, 'False')):
        arr = msg.DiagnosticArray()
        arr.header.stamp = sec_to_stamp(stamp)
        status = msg.DiagnosticStatus(name=SUPERVISOR_STATUS)
        status.values = [
            msg.KeyValue(key='phase', value='nominal'),
            msg.KeyValue(key='paused', value=paused),
        ]
        arr.status = [status]
        node._on_diag(arr)
    rec = node.record('hand', 1.0, 0.1, (1.0, 1.0, 1.0))
    assert rec.extra['pauses'] == [(2.0, True), (4.0, False)]
    node.destroy_node()
