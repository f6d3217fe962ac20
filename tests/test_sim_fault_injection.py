"""
Run-time fault injection in the simulator (issue 26, section 1): `thruster_efficiency`.

The plant's W = scenario W(t) x the efficiency from the next sample on (abrupt or ramped); the
node's parameter callback refuses bad values with their reason and leaves W alone; the truth and
/rov/faults/injected carry it, the recorder's summary.json lists it with the scenario's faults.
"""

import json
import math
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from rov_model.model import ModelParameters, ThrusterParameters
from rov_msgs_py import convert, msg, qos, ros, srv
from rov_msgs_py.pytest_fixtures import next_domain_id
from rov_msgs_py.topics import (
    FAULT_EVENTS,
    FAULT_EVENTS_LAYOUT,
    ODOM,
    SIM_TRUTH,
    THRUSTER_CMD,
    TRUTH_LAYOUT,
)
from rov_scenario.fault_injection import check_efficiency, EfficiencyRamp, scenario_events
from rov_scenario.scenario import load_scenario, scenario_from_dict
from rov_sim.plant import Plant
from rov_sim.sim_node import SimNode
import yaml

DT = 1.0 / 200.0
ROOT = Path(__file__).resolve().parent.parent
W = slice(TRUTH_LAYOUT.index('w1'), TRUTH_LAYOUT.index('w4') + 1)

SCENARIO = {
    'name': 'inject',
    'duration_s': 0.15,  # 30 steps
    'noise': True,
    'initial_state': {'x1': [30.0, 0.0, math.pi / 2.0], 'x2': [0.0, 0.0, 0.0]},
    'current': {'nominal': [0.2, 0.2]},
    'faults': [{'thruster': 3, 't': 0.1, 'kind': 'abrupt', 'w': 0.5}],  # step 20
}


def plant(doc=SCENARIO) -> Plant:
    return Plant(
        ModelParameters.from_yaml(),
        ThrusterParameters.from_yaml(),
        scenario_from_dict(doc),
        seed=3,
    )


U = [300.0, -200.0, 150.0, 100.0]


# ------------------------------------------------------------------ the plant


def test_plant_efficiency_multiplies_w_from_the_next_sample():
    p, ref = plant(), plant()
    for _ in range(5):
        p.step(U), ref.step(U)
    assert p.set_efficiency([1.0, 1.0, 0.6, 1.0]) == pytest.approx(6 * DT)
    # the current sample's truth (already published by a node) keeps the W it had
    assert p.truth().w.tolist() == [1.0, 1.0, 1.0, 1.0]
    p.step(U), ref.step(U)
    assert p.truth().w.tolist() == [1.0, 1.0, 0.6, 1.0]
    # the state at step 6 was integrated with the old W: equal; the step after it differs
    assert p.truth().x2.tolist() == ref.truth().x2.tolist()
    p.step(U), ref.step(U)
    assert p.truth().x2.tolist() != ref.truth().x2.tolist()
    while p.k < 20:
        p.step(U)
    assert p.truth().w.tolist() == [1.0, 1.0, 0.5 * 0.6, 1.0]  # the scenario's fault still acts


def test_plant_ramp_is_linear_from_the_efficiency_in_force():
    p = plant()
    for _ in range(3):
        p.step(U)
    p.set_efficiency([1.0, 0.5, 1.0, 1.0], ramp_s=10 * DT)  # from step 4 to step 14
    seen = {}
    while p.k < 16:
        p.step(U)
        seen[p.k] = p.truth().w[1]
    assert seen[4] == 1.0 and seen[14] == 0.5 and seen[15] == 0.5
    for k in range(4, 15):
        assert seen[k] == pytest.approx(1.0 - 0.5 * (k - 4) / 10, abs=1e-12), k
    # a new setting during a ramp starts from the value in force
    p.set_efficiency([1.0, 1.0, 1.0, 1.0], ramp_s=2 * DT)  # from step 17 to step 19
    p.step(U)
    assert p.k == 17 and p.truth().w[1] == 0.5
    p.step(U)
    assert p.truth().w[1] == pytest.approx(0.75)
    p.step(U)
    assert p.truth().w[1] == 1.0


@pytest.mark.parametrize(
    'bad, reason',
    [
        ([1.0, 1.0, 1.5, 1.0], 'outside [0, 1]'),
        ([1.0, -0.1, 1.0, 1.0], 'outside [0, 1]'),
        ([1.0, 1.0, 1.0], 'got 3'),
        ([1.0, 1.0, 1.0, 1.0, 1.0], 'got 5'),
        ([1.0, float('nan'), 1.0, 1.0], 'not a finite'),
        ([1.0, float('inf'), 1.0, 1.0], 'not a finite'),
        ('[1, 1, 1, 1]', 'expected 4 numbers'),
    ],
)
def test_bad_efficiencies_are_refused_with_a_reason_and_change_nothing(bad, reason):
    with pytest.raises(ValueError, match=reason.replace('[', r'\[').replace(']', r'\]')):
        check_efficiency(bad)
    p = plant()
    p.step(U)
    with pytest.raises(ValueError):
        p.set_efficiency(bad)
    p.step(U)
    assert p.truth().w.tolist() == [1.0, 1.0, 1.0, 1.0] and not p.efficiency.active
    with pytest.raises(ValueError, match='ramp'):
        EfficiencyRamp().set(0.0, [1.0] * 4, -1.0)


def test_an_unset_efficiency_leaves_the_paper_plant_bit_identical():
    """Never set: the plant does not multiply at all; set to 1: W is still the scenario's."""
    a, b = plant(), plant()
    b.set_efficiency([1.0, 1.0, 1.0, 1.0])
    for _ in range(30):
        a.step(U), b.step(U)
        assert a.truth().w.tolist() == b.truth().w.tolist()
        assert a.truth().x1.tolist() == b.truth().x1.tolist()
    assert not a.efficiency.active


def test_scenario_events_give_the_w_after_each_fault():
    rows = scenario_events(load_scenario('paper'))
    assert rows == [
        (70.0, 1.0, 1.0, 0.7, 1.0, 0.0, 0.0),
        (110.0, 1.0, 0.4, 0.7, 1.0, 0.0, 0.0),
    ]
    incipient = scenario_events(
        scenario_from_dict(
            dict(
                SCENARIO,
                faults=[{'thruster': 1, 't': 2.0, 'kind': 'ramp', 't_end': 5.0, 'w': 0.5}],
            )
        )
    )
    assert incipient == [(2.0, 0.5, 1.0, 1.0, 1.0, 3.0, 0.0)]


# ------------------------------------------------------------------ the node


class Loop:
    """A lockstep controller that answers each odometry step until told to pause at one."""

    def __init__(self, context, pause_at=None):
        self.node = ros.create_node('fake_controller', context=context)
        self.truth, self.events, self.answered = [], [], set()
        self.pause_at = pause_at
        self.pub = self.node.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
        self.node.create_subscription(
            msg.Odometry, ODOM, self.on_odom, qos.sensor_qos(lockstep=True)
        )
        self.node.create_subscription(
            msg.Float64MultiArray, SIM_TRUTH, self.truth.append, qos.COMMAND_QOS
        )
        self.node.create_subscription(
            msg.Float64MultiArray, FAULT_EVENTS, self.events.append, qos.FAULT_EVENTS_QOS
        )
        self.last_k = -1

    def on_odom(self, m):
        k = round(convert.odometry_to_state(m)[0] / DT)
        self.last_k = max(self.last_k, k)
        if k in self.answered or (self.pause_at is not None and k >= self.pause_at):
            return
        self.answer(k)

    def answer(self, k):
        self.answered.add(k)
        self.pub.publish(msg.Float64MultiArray(data=U))

    def w_by_step(self) -> dict:
        out = {}
        for m in self.truth:
            v = convert.array_values(m, len(TRUTH_LAYOUT))
            out[round(v[-1] / DT)] = v[W].tolist()
        return out

    def event_rows(self) -> list:
        return [tuple(convert.array_values(m, len(FAULT_EVENTS_LAYOUT))) for m in self.events]


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / 'inject.yaml'
    path.write_text(yaml.safe_dump(SCENARIO))
    return str(path)


def make_sim(context, scenario_file, *extra):
    return SimNode(
        context=context,
        cli_args=[
            '--ros-args',
            '-p',
            f'scenario:={scenario_file}',
            '-p',
            'lockstep_timeout_s:=600.0',
            *extra,
        ],
    )


def pause(loop, ex, sim, k, spin_until):
    loop.pause_at = k
    assert spin_until(ex, lambda: sim.plant.k == k and loop.last_k == k, timeout=20.0)


def resume(loop, ex, sim, spin_until):
    k, loop.pause_at = loop.last_k, None
    loop.answer(k)
    assert spin_until(ex, lambda: sim.finished and len(loop.w_by_step()) == 31, timeout=30.0)


def test_the_parameter_acts_from_the_next_step_is_logged_and_in_truth_and_events(
    context, scenario_file, spin_until, capfd
):
    from rov_bringup.recorder import GraphRecorder
    from rov_bringup.run_report import build_summary

    sim = make_sim(context, scenario_file)
    loop = Loop(context)
    recorder = GraphRecorder(None, context=context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for n in (sim, loop.node, recorder):
        ex.add_node(n)
    pause(loop, ex, sim, 5, spin_until)
    (result,) = sim.set_parameters(
        [ros.Parameter('thruster_efficiency', value=[1.0, 1.0, 0.6, 1.0])]
    )
    assert result.successful, result.reason
    assert list(sim.get_parameter('thruster_efficiency').value) == [1.0, 1.0, 0.6, 1.0]
    resume(loop, ex, sim, spin_until)
    w = loop.w_by_step()
    assert all(w[k] == [1.0, 1.0, 1.0, 1.0] for k in range(6)), w
    assert all(w[k] == [1.0, 1.0, 0.6, 1.0] for k in range(6, 20)), w
    assert all(w[k] == [1.0, 1.0, 0.3, 1.0] for k in range(20, 31)), w
    err = capfd.readouterr().err
    assert 'thruster_efficiency [1.0, 1.0, 0.6, 1.0] from t = 0.030 s, abrupt' in err
    assert 'scenario fault from t = 0.100 s' in err
    assert spin_until(ex, lambda: len(loop.events) == 2 and recorder.counts[FAULT_EVENTS] == 2)
    assert loop.event_rows() == [
        pytest.approx((6 * DT, 1.0, 1.0, 0.6, 1.0, 0.0, 1.0)),
        pytest.approx((0.1, 1.0, 1.0, 0.5, 1.0, 0.0, 0.0)),
    ]
    record = recorder.record('inject', 1.0, 0.5, (1.0, 1.0, 1.0))
    summary = build_summary(record)
    assert summary['injected_faults'] == [
        {
            't': pytest.approx(0.03),
            'w': [1.0, 1.0, 0.6, 1.0],
            'ramp_s': 0.0,
            'source': 'parameter',
        },
        {'t': pytest.approx(0.1), 'w': [1.0, 1.0, 0.5, 1.0], 'ramp_s': 0.0, 'source': 'scenario'},
    ]
    assert summary['w_true_final'] == [1.0, 1.0, 0.3, 1.0]
    recorder.destroy_node()


def test_a_ramp_set_with_the_efficiency_in_one_request_ramps(context, scenario_file, spin_until):
    sim = make_sim(context, scenario_file)
    loop = Loop(context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim), ex.add_node(loop.node)
    pause(loop, ex, sim, 3, spin_until)
    # the efficiency before the ramp in the request: the ramp still applies to it
    result = sim.set_parameters_atomically(
        [
            ros.Parameter('thruster_efficiency', value=[1.0, 0.5, 1.0, 1.0]),
            ros.Parameter('thruster_efficiency_ramp_s', value=10 * DT),
        ]
    )
    assert result.successful, result.reason
    resume(loop, ex, sim, spin_until)
    w2 = {k: v[1] for k, v in loop.w_by_step().items()}
    assert w2[3] == 1.0 and w2[4] == 1.0 and w2[14] == 0.5 and w2[30] == 0.5
    for k in range(4, 15):
        assert w2[k] == pytest.approx(1.0 - 0.5 * (k - 4) / 10, abs=1e-12), k
    assert loop.event_rows()[0] == pytest.approx((4 * DT, 1.0, 0.5, 1.0, 1.0, 10 * DT, 1.0))


def _set_by_service(ex, node, value):
    """Set through the SetParameters service, as `ros2 param set /rov_sim ...` does."""
    client = node.create_client(srv.SetParameters, '/rov_sim/set_parameters')
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(
        srv.SetParameters.Request(
            parameters=[ros.Parameter('thruster_efficiency', value=value).to_parameter_msg()]
        )
    )
    ex.spin_until_future_complete(future, timeout_sec=10.0)
    assert future.done()
    (result,) = future.result().results
    return result


@pytest.mark.parametrize(
    'bad, reason',
    [
        ([1.0, 1.0, 1.2, 1.0], 'thruster_efficiency: thruster 3: 1.2 is outside [0, 1]'),
        ([1.0, 1.0, 1.0], 'thruster_efficiency: expected 4 numbers in [0, 1] (one per thruster)'),
        ([1.0, float('nan'), 1.0, 1.0], 'thruster_efficiency: thruster 2: nan is not a finite'),
    ],
)
def test_bad_values_are_refused_with_the_reason_and_w_stays(
    context, scenario_file, spin_until, bad, reason
):
    sim = make_sim(context, scenario_file)
    loop = Loop(context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim), ex.add_node(loop.node)
    pause(loop, ex, sim, 4, spin_until)
    result = _set_by_service(ex, loop.node, bad)
    assert not result.successful
    assert result.reason.startswith(reason), result.reason
    assert '\n' not in result.reason
    assert list(sim.get_parameter('thruster_efficiency').value) == [1.0, 1.0, 1.0, 1.0]
    ok = _set_by_service(ex, loop.node, [0.9, 1.0, 1.0, 1.0])  # the run goes on, a good one acts
    assert ok.successful, ok.reason
    resume(loop, ex, sim, spin_until)
    w = loop.w_by_step()
    assert all(w[k][:3] == [1.0, 1.0, 1.0] for k in range(5)), w
    assert all(w[k][:3] == [0.9, 1.0, 1.0] for k in range(5, 20)), w
    assert [row[-1] for row in loop.event_rows()] == [1.0, 0.0]  # one setting, one scenario fault


def test_a_start_up_value_acts_from_step_0_and_a_bad_one_stops_the_node(
    context, scenario_file, spin_until
):
    sim = make_sim(context, scenario_file, '-p', 'thruster_efficiency:=[0.8, 1.0, 1.0, 1.0]')
    loop = Loop(context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim), ex.add_node(loop.node)
    assert spin_until(ex, lambda: sim.finished and len(loop.w_by_step()) == 31, timeout=30.0)
    assert all(v[0] == 0.8 for v in loop.w_by_step().values())
    assert spin_until(ex, lambda: len(loop.events) == 2)
    assert loop.event_rows()[0] == pytest.approx((0.0, 0.8, 1.0, 1.0, 1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match='thruster_efficiency: thruster 1: 2.0 is outside'):
        make_sim(context, scenario_file, '-p', 'thruster_efficiency:=[2.0, 1.0, 1.0, 1.0]')


# ------------------------------------------------------------------ summary.json


def test_injected_faults_in_the_summary_are_sorted_named_and_listed_once():
    from rov_bringup.run_report import injected_faults, RunRecord, Series

    empty = Series(np.zeros(0), np.zeros((0, 4)))
    rows = np.array(
        [
            [70.0, 1.0, 1.0, 0.7, 1.0, 0.0, 0.0],
            [12.5, 1.0, 0.5, 1.0, 1.0, 2.0, 1.0],
            [70.0, 1.0, 1.0, 0.7, 1.0, 0.0, 0.0],  # a late joiner's second copy
        ]
    )
    rec = RunRecord(
        scenario='hand',
        wall_time_s=1.0,
        odom=empty,
        reference=empty,
        thrust=empty,
        residual=empty,
        command=empty,
        isolation=empty,
        w_hat=empty,
        injections=Series(rows[:, 0], rows[:, 1:]),
    )
    assert injected_faults(rec) == [
        {'t': 12.5, 'w': [1.0, 0.5, 1.0, 1.0], 'ramp_s': 2.0, 'source': 'parameter'},
        {'t': 70.0, 'w': [1.0, 1.0, 0.7, 1.0], 'ramp_s': 0.0, 'source': 'scenario'},
    ]
    assert [f['t'] for f in injected_faults(rec.until(20.0))] == [12.5]
    rec.injections = None
    assert injected_faults(rec) == []


@pytest.mark.slow
def test_a_short_graph_run_lists_the_scenarios_fault_in_summary_json(tmp_path):
    doc = dict(
        SCENARIO,
        duration_s=3.0,
        faults=[{'thruster': 2, 't': 1.0, 'kind': 'ramp', 't_end': 1.5, 'w': 0.6}],
        reference={
            'type': 'ellipse',
            'center_x': 0.0,
            'center_y': 0.0,
            'semi_axis_x': 30.0,
            'semi_axis_y': 20.0,
            'period_s': 120.0,
            'heading': 'tangent',
            'ramp_s': 10.0,
        },
    )
    scenario = tmp_path / 'short_fault.yaml'
    scenario.write_text(yaml.safe_dump(doc))
    out = tmp_path / 'out'
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_LOCALHOST_ONLY', None)
    cmd = [
        sys.executable,
        str(ROOT / 'scripts' / 'run_graph.py'),
        '--scenario',
        str(scenario),
        '--in-process',
        '--out',
        str(out),
        '--domain',
        str(next_domain_id()),
        '--quiet',
        '--no-figures',
        '--no-mcap',
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['injected_faults'] == [
        {'t': 1.0, 'w': [1.0, 0.6, 1.0, 1.0], 'ramp_s': 0.5, 'source': 'scenario'}
    ]
    assert list(summary).index('injected_faults') == list(summary).index('afd_phases') + 1
    assert summary['w_true_final'] == pytest.approx([1.0, 0.6, 1.0, 1.0])
