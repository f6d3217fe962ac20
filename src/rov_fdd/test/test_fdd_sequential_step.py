"""
The sequential test and the steady settle in the nodes (rov_fdd.sequential_step, issue 27).

The supervisor runs the CUSUM on each residual sample with its own command in force and W_hat;
the detector pairs the thrust u into the residual. The nodes are driven through their callbacks
(no transport): what matters here is what each does with a parameter, and that the supervisor
steps a sample it defers only once the decision is in.
"""

import numpy as np
import pytest
from rov_fdd.config import build_sequential_step, build_supervisor, xi_scale
from rov_fdd.detector_node import DetectorNode
from rov_fdd.node_common import SEQUENTIAL_PARAMETERS
from rov_fdd.supervisor import Phase
from rov_fdd.supervisor_io import fdd_report, status_values
from rov_fdd.supervisor_node import PARAMETERS, SupervisorNode
from rov_model.model import thruster_geometry
from rov_msgs_py import convert
from rov_msgs_py.codecs import Allocation, Residual
from rov_msgs_py.topics import ALLOCATION_LAYOUT, RESIDUAL_LAYOUT
from test_fdd_nodes import wrench
from test_fdd_support import DT, FDD, VEHICLE

U = (1000.0, 1000.0, 1000.0, 1000.0)  # N, steady thrust, far from the 3500 N limit
LIMITS = ((-3500.0,) * 4, (3500.0,) * 4)


def test_every_sequential_key_of_fdd_yaml_is_declared_by_the_supervisor_node():
    keys = {k for k in FDD if k.startswith('sequential.')}
    assert keys <= set(SEQUENTIAL_PARAMETERS)
    declared = {k: FDD[k] for k in PARAMETERS}
    step = build_sequential_step(dict(declared, **{'sequential.test': 'cusum'}), VEHICLE, LIMITS)
    assert step is not None and step.xi_scale == tuple(xi_scale(FDD, VEHICLE))
    assert build_sequential_step(declared, VEHICLE, LIMITS) is None  # paper


def loss_residual(t: float, t_fault: float, thruster: int = 2, theta: float = 0.5) -> Residual:
    """Return a residual at heading 0: from t_fault a loss theta along -B_alpha e_i u_i."""
    r = np.zeros(3)
    if t >= t_fault:
        r = -theta * thruster_geometry(VEHICLE)[:, thruster - 1] * U[thruster - 1]
    xi = r / xi_scale(FDD, VEHICLE)
    return Residual(tuple(xi.tolist()), 100.0, 400.0, t).with_sample(0.0, (0.0, 0.0, 0.0), U)


def supervisor_node(context, *params: str) -> SupervisorNode:
    args = ['--ros-args', '-p', 'detection.warmup_s:=0.5', '-p', 'supervisor.persistence_s:=0.0']
    for p in params:
        args += ['-p', p]
    node = SupervisorNode(context=context, cli_args=args)
    node._on_control_w_hat(convert.array_msg([1.0] * 4))  # started, as a controller restores it
    assert node.step.started
    return node


def feed(node: SupervisorNode, residual, n: int, stop) -> int | None:
    """Hand the node n residual samples (residual(t)); return the first k where stop() holds."""
    for k in range(n):
        node._on_residual(convert.array_msg(residual(k * DT).to_values(), RESIDUAL_LAYOUT))
        if stop():
            return k
    return None


@pytest.mark.parametrize('test', ['paper', 'cusum'])
def test_the_supervisor_node_runs_the_cusum_it_is_set_to(context, test):
    node = supervisor_node(context, f'sequential.test:={test}')
    try:
        k = feed(
            node,
            lambda t: loss_residual(t, 3.0),
            int(6.0 / DT),
            lambda: node.supervisor.phase is not Phase.NOMINAL,
        )
        if test == 'paper':  # (10) stays under its threshold: no phase
            assert k is None and node.supervisor.sequential is None
        else:  # the CUSUM alarms within a second of the loss
            assert k is not None and 3.0 < k * DT < 4.0
            assert node.supervisor.phases[0].t_detect == pytest.approx(k * DT)
            assert node.supervisor.sequential.peak > FDD['sequential.threshold_ns']
        items = dict(fdd_report(node.step, False)[2])
        assert ('sequential peak (N s)' in items) == (test == 'cusum')
        values = status_values(node.supervisor)  # the recorder's summary reads the peak here
        assert ('sequential_peak_ns' in values) == (test == 'cusum')
        if test == 'cusum':
            assert float(values['sequential_peak_ns']) == node.supervisor.sequential.peak
    finally:
        node.destroy_node()


@pytest.mark.parametrize('settle', ['paper', 'steady'])
def test_the_supervisor_node_settles_as_it_is_set_to(context, settle):
    node = supervisor_node(
        context,
        f'afd_timing.settle:={settle}',
        'supervisor.settle_s:=2.0',
        'afd_timing.min_settle_s:=0.5',
        'afd_timing.steady_hold_s:=0.2',
    )
    try:

        def residual(t):  # (10) over its threshold from 1 s on; the vehicle still
            res = Residual((0.0, 0.0, 0.0), 900.0 if t >= 1.0 else 100.0, 400.0, t)
            return res.with_sample(0.0, (0.0, 0.0, 0.01), U)

        k = feed(node, residual, int(4.0 / DT), lambda: node.supervisor.phase is Phase.INJECTING)
        assert k is not None
        held = k * DT - node.supervisor.phases[0].t_detect
        assert held == pytest.approx(0.5 if settle == 'steady' else 2.0, abs=DT / 2)
    finally:
        node.destroy_node()


def test_a_moving_vehicle_keeps_the_paper_settle_and_a_sample_without_velocity_is_logged(context):
    node = supervisor_node(context, 'afd_timing.settle:=steady', 'supervisor.settle_s:=1.0')
    logs = []
    node.step.out.log = lambda level, text: logs.append((level, text))
    try:

        def residual(t):  # no velocity (a detector of before issue 27): never steady
            res = Residual((0.0, 0.0, 0.0), 900.0 if t >= 1.0 else 100.0, 400.0, t)
            return res if t < 1.5 else res.with_sample(0.0, (0.5, 0.0, 0.0), U)

        k = feed(node, residual, int(3.0 / DT), lambda: node.supervisor.phase is Phase.INJECTING)
        assert k is not None and k * DT - node.supervisor.phases[0].t_detect == pytest.approx(1.0)
        assert any('without its velocity' in text for _, text in logs)
    finally:
        node.destroy_node()


class _Recording:
    """A sequential step that records what the supervisor hands it (and never alarms)."""

    def __init__(self):
        self.calls = []

    def step(self, t, sample, valid, in_force, w_hat, counts):
        self.calls.append((t, in_force, tuple(w_hat), counts))
        return False


def test_a_deferred_sample_is_stepped_after_the_decision_with_the_command_then_in_force():
    p = dict(FDD, **{'supervisor.settle_s': 0.05, 'afd.duration_s': 0.1})
    p.update({'supervisor.persistence_s': 0.0, 'detection.warmup_s': 0.0})
    sup = build_supervisor(p)
    seq = sup.sequential = _Recording()
    sup.startup_command()
    k = 0
    while sup.phase is not Phase.DECIDING:
        sup.step(k * DT, 900.0, 400.0, sample=loss_residual(k * DT, 0.0))
        k += 1
    end = k - 1  # the sample that ended the injection, stepped with the injection in force
    assert seq.calls[-1][:2] == (end * DT, (True, True))
    for j in range(k, k + 3):  # a graph's samples while the isolation result is on its way
        assert sup.step(j * DT, 900.0, 400.0, sample=loss_residual(j * DT, 0.0)) == []
    assert len(seq.calls) == k
    w = np.array([1.0, 0.6, 1.0, 1.0])
    commands = sup.on_isolation(sup.current_t0, 'fault', [1e-2] * 3, 2, w, True)
    assert [c.stamp for c in commands] == [j * DT for j in range(end, k + 3)]
    deferred = seq.calls[k:]
    assert [c[0] for c in deferred] == [j * DT for j in range(k, k + 3)]
    # identifying: held, no injection, the new W_hat; the alarm would count
    assert all(c[1:] == ((True, False), tuple(w), True) for c in deferred)
    assert [c[3] for c in seq.calls[: end + 1]].count(False) > 0  # not in the settle/injection


def test_the_detector_node_pairs_the_thrust_only_with_cusum(context):
    node = DetectorNode(context=context, cli_args=['--ros-args', '-p', 'sequential.test:=cusum'])
    sent = []
    node._pub.publish = sent.append
    t0 = node.get_clock().now().nanoseconds * 1e-9
    try:
        assert node.thrust_input
        for k in range(3):
            t = t0 + k * DT
            node._on_odom(convert.state_to_odometry(t, [1.0, 2.0, 0.3], [0.1, 0.0, 0.0]))
            node._on_wrench(wrench(t, [100.0, 0.0, 0.0]))
            assert len(sent) == k  # waits for the allocation of the same stamp
            u_c, u_aux = (3400.0, -10.0, 20.0 * k, 0.0), (200.0, 5.0, 1.0, 0.0)
            alloc = Allocation(u_c, u_aux, (0.0,) * 3, k == 0, t)
            node._on_allocation(convert.array_msg(alloc.to_values(), ALLOCATION_LAYOUT))
            assert len(sent) == k + 1
            res = Residual.from_values(sent[-1])
            assert res.stamp == pytest.approx(t, abs=1e-6) and res.psi == pytest.approx(0.3)
            # u_c + u_aux within the thrust limits, as the controller clips it
            assert res.u == (3500.0, -5.0, 20.0 * k + 1.0, 0.0)
    finally:
        node.destroy_node()
    paper = DetectorNode(context=context)
    try:
        assert not paper.thrust_input
        assert paper.sync.names == ('odom', 'wrench')  # no allocation to wait for
    finally:
        paper.destroy_node()
