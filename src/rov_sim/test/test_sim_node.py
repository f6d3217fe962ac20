"""The simulator node in-process: odometry, clock, lockstep, realtime, bad commands, exit."""

import math
import subprocess
import sys
import time

import numpy as np
import pytest
from rov_model.model import ModelParameters, ThrusterParameters
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import CLOCK, ODOM, SIM_TRUTH, THRUSTER_CMD, TRUTH_LAYOUT
from rov_scenario.scenario import load_scenario
from rov_sim.plant import Plant
from rov_sim.sim_node import main, SimNode
import yaml

DT = 1.0 / 200.0


@pytest.fixture
def short_scenario(tmp_path):
    """0.1 s (20 steps) with a fault at the 10th sample and noise on."""
    path = tmp_path / 'short.yaml'
    path.write_text(
        yaml.safe_dump(
            {
                'name': 'short',
                'duration_s': 0.1,
                'noise': True,
                'initial_state': {'x1': [30.0, 0.0, math.pi / 2.0], 'x2': [0.0, 0.0, 0.0]},
                'current': {'nominal': [0.2, 0.2]},
                'faults': [{'thruster': 3, 't': 0.05, 'kind': 'abrupt', 'w': 0.7}],
            }
        )
    )
    return str(path)


def sim_args(scenario, *extra):
    return ['--ros-args', '-p', f'scenario:={scenario}', '-p', 'seed:=5', *extra]


class FakeController:
    """Answers each new odom stamp with a command; records what it saw."""

    def __init__(self, context, command=lambda k: [100.0 * k, 50.0, -30.0, 10.0], answer=True):
        self.node = ros.create_node('fake_controller', context=context)
        self.odom, self.clock, self.truth, self.sent = [], [], [], []
        self.command, self.answer = command, answer
        self.pub = self.node.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
        self.node.create_subscription(
            msg.Odometry, ODOM, self.on_odom, qos.sensor_qos(lockstep=True)
        )
        self.node.create_subscription(
            msg.Clock,
            CLOCK,
            lambda m: self.clock.append(convert.stamp_to_sec(m.clock)),
            qos.CLOCK_QOS,
        )
        self.node.create_subscription(
            msg.Float64MultiArray, SIM_TRUTH, self.truth.append, qos.COMMAND_QOS
        )

    def on_odom(self, m):
        t, x1, x2 = convert.odometry_to_state(m)
        repeated = bool(self.odom) and self.odom[-1][0] == t
        self.odom.append((t, x1, x2))
        if self.answer and not repeated:
            self.send(self.command(round(t / DT)))

    def send(self, values):
        self.sent.append(list(values))
        self.pub.publish(msg.Float64MultiArray(data=[float(v) for v in values]))


def executor_with(context, *nodes):
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for n in nodes:
        ex.add_node(n)
    return ex


def test_lockstep_run_publishes_every_step_once_and_matches_the_plant(
    context, short_scenario, spin_until
):
    sim = SimNode(context=context, cli_args=sim_args(short_scenario))
    ctl = FakeController(context)
    ex = executor_with(context, sim, ctl.node)
    assert spin_until(ex, lambda: sim.finished and len(ctl.truth) >= 21, timeout=20.0)
    stamps = [o[0] for o in ctl.odom]
    unique = sorted(set(stamps))
    assert unique == pytest.approx([k * DT for k in range(21)], abs=1e-9)
    assert stamps[stamps.index(unique[1]):] == pytest.approx(
        unique[1:], abs=1e-9
    )  # after step 0: once each
    assert sim.plant.k == 20 and sim.finished
    assert {round(c / DT) for c in ctl.clock} <= set(range(21)) and round(ctl.clock[-1] / DT) == 20
    # the same plant driven directly with the same commands gives the same measurements and truth
    plant = Plant(
        ModelParameters.from_yaml(),
        ThrusterParameters.from_yaml(),
        load_scenario(short_scenario),
        seed=5,
    )
    for k in range(20):
        m = plant.measure()
        t, x1, x2 = ctl.odom[stamps.index(unique[k])]
        assert t == pytest.approx(m.t)
        assert np.allclose(x1[:2], m.x1[:2], atol=1e-12) and np.allclose(x2, m.x2, atol=1e-12)
        assert math.isclose(math.remainder(x1[2] - m.x1[2], 2 * math.pi), 0.0, abs_tol=1e-12)
        plant.step([100.0 * k, 50.0, -30.0, 10.0])
    last = convert.array_values(ctl.truth[-1], len(TRUTH_LAYOUT))
    tr = plant.truth()
    assert ctl.truth[-1].layout.dim[0].label == ','.join(TRUTH_LAYOUT)
    assert np.allclose(last[:6], np.concatenate([tr.x1, tr.x2]), atol=1e-12)
    assert list(last[6:10]) == [1.0, 1.0, 0.7, 1.0]
    assert list(last[13:15]) == [0.2, 0.2] and last[15] == pytest.approx(0.1)


def test_lockstep_waits_for_commands_and_republishes_step_zero(
    context, short_scenario, spin_until, spin_for
):
    sim = SimNode(
        context=context, cli_args=sim_args(short_scenario, '-p', 'startup_republish_s:=0.2')
    )
    ctl = FakeController(context, answer=False)
    ex = executor_with(context, sim, ctl.node)
    spin_for(ex, 1.0)
    assert sim.plant.k == 0
    assert len(ctl.odom) >= 2 and {o[0] for o in ctl.odom} == {0.0}  # step 0, re-published
    ctl.send([10.0, 10.0, 10.0, 10.0])
    assert spin_until(ex, lambda: any(o[0] > 0.0 for o in ctl.odom))
    spin_for(ex, 0.5)
    assert sim.plant.k == 1 and max(o[0] for o in ctl.odom) == pytest.approx(
        DT
    )  # one command, one step
    assert np.array_equal(sim.plant.command, [10.0, 10.0, 10.0, 10.0])


def test_invalid_commands_are_rejected_counted_and_never_integrated(
    context, short_scenario, spin_until, spin_for
):
    sim = SimNode(context=context, cli_args=sim_args(short_scenario))
    ctl = FakeController(context, answer=False)
    ex = executor_with(context, sim, ctl.node)
    assert spin_until(ex, lambda: len(ctl.odom) >= 1)
    ctl.send([200.0, 200.0, 200.0, 200.0])
    assert spin_until(ex, lambda: sim.plant.k == 1)
    for bad in (
        [1.0, 2.0, 3.0],
        [1.0] * 5,
        [math.nan, 0.0, 0.0, 0.0],
        [0.0, math.inf, 0.0, 0.0],
        [0.0, 0.0, -math.inf, 0.0],
        [],
    ):
        ctl.send(bad)
    assert spin_until(ex, lambda: sim.rejected_commands == 6)
    spin_for(ex, 0.3)
    assert sim.plant.k == 1 and np.array_equal(sim.plant.command, [200.0] * 4)
    ctl.send([300.0, 300.0, 300.0, 300.0])
    assert spin_until(ex, lambda: sim.plant.k == 2)
    assert np.all(np.isfinite(sim.plant.truth().x2)) and sim.rejected_commands == 6


def test_lockstep_timeout_steps_with_the_held_command(context, short_scenario, spin_until):
    sim = SimNode(
        context=context, cli_args=sim_args(short_scenario, '-p', 'lockstep_timeout_s:=0.2')
    )
    ctl = FakeController(context, answer=False)
    ex = executor_with(context, sim, ctl.node)
    assert spin_until(ex, lambda: len(ctl.odom) >= 1)
    ctl.send([400.0, 0.0, 0.0, 0.0])
    assert spin_until(ex, lambda: sim.plant.k >= 3, timeout=5.0)
    assert sim.timeouts >= 2 and np.array_equal(sim.plant.command, [400.0, 0.0, 0.0, 0.0])


def test_realtime_mode_runs_on_wall_clock_without_commands(context, short_scenario, spin_until):
    sim = SimNode(context=context, cli_args=sim_args(short_scenario, '-p', 'mode:=realtime'))
    ctl = FakeController(context, answer=False)
    ex = executor_with(context, sim, ctl.node)
    wall0 = time.monotonic()
    assert spin_until(ex, lambda: sim.finished, timeout=10.0)
    assert time.monotonic() - wall0 >= 0.1 - 2 * DT  # 20 steps at 200 Hz take 0.1 s of wall time
    assert sim.plant.k == 20 and sim.timeouts == 0


@pytest.mark.parametrize(
    'override, text',
    [
        ('mode:=fast', 'mode'),
        ('scenario:=no_such_scenario', 'no such bundled scenario'),
    ],
)
def test_bad_parameters_raise_a_clear_error(context, short_scenario, override, text):
    with pytest.raises(ValueError, match=text):
        SimNode(context=context, cli_args=sim_args(short_scenario, '-p', override))


@pytest.mark.parametrize(
    'override',
    [
        'rate_hz:=0.0',
        'rate_hz:=nan',
        'lockstep_timeout_s:=0.0',
        'lockstep_history_depth:=0',
        'clock_period_s:=-0.05',
        'substeps:=0',
        'noise.velocity_sigma_m_s:=-1.0e-3',
    ],
)
def test_a_parameter_outside_its_descriptor_range_is_refused(context, short_scenario, override):
    with pytest.raises(ros.InvalidParameterValueException, match=override.split(':=')[0]):
        SimNode(context=context, cli_args=sim_args(short_scenario, '-p', override))


def test_main_exits_zero_at_scenario_end(short_scenario, ros_domain):
    assert main(args=sim_args(short_scenario, '-p', 'mode:=realtime')) == 0


def test_console_script_reports_bad_scenario_without_traceback(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: bad\nduration_s: -1.0\ninitial_state: {x1: [0, 0, 0], x2: [0, 0, 0]}\n')
    proc = subprocess.run(
        [sys.executable, '-m', 'rov_sim.sim_node', '--ros-args', '-p', f'scenario:={bad}'],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    out = proc.stdout + proc.stderr
    assert 'duration_s' in out and str(bad) in out and 'Traceback' not in out


@pytest.mark.parametrize(
    'period, steps', [(0.0, list(range(21))), (0.03, [0, 6, 12, 18, 20]), (0.05, [0, 10, 20])]
)
def test_lockstep_clock_every_nth_step_with_step_zero_and_the_final_step(
    context, short_scenario, spin_until, period, steps
):
    """
    clock_period_s decimates /clock in lockstep (rounded to whole steps).

    Step 0 and the final step always have one, odometry keeps every step, and a node on sim
    time ends at the final time.
    """
    sim = SimNode(
        context=context, cli_args=sim_args(short_scenario, '-p', f'clock_period_s:={period}')
    )
    ctl = FakeController(context)
    reliable = []
    ctl.node.create_subscription(
        msg.Clock, CLOCK, lambda m: reliable.append(convert.stamp_to_sec(m.clock)), qos.COMMAND_QOS
    )
    follower = ros.create_node(
        'sim_time_follower', context=context, cli_args=['--ros-args', '-p', 'use_sim_time:=true']
    )
    ex = executor_with(context, sim, ctl.node, follower)
    assert spin_until(ex, lambda: sim.finished and len(ctl.truth) >= 21, timeout=20.0)
    assert spin_until(
        ex,
        lambda: (
            reliable
            and reliable[-1] == pytest.approx(0.1)
            and follower.get_clock().now().nanoseconds == 100_000_000
        ),
        timeout=5.0,
    )
    assert sorted({round(c / DT) for c in reliable}) == steps
    # step 0 is published at construction (before these subscriptions) and re-published until the
    # first command; every other step of the list exactly once
    assert len(reliable) - reliable.count(0.0) == len(steps) - 1
    assert sim.clock_published - reliable.count(0.0) - 1 == len(steps) - 1
    assert sorted({round(o[0] / DT) for o in ctl.odom}) == list(range(21))


@pytest.mark.parametrize('period, steps', [(0.0, list(range(21))), (0.05, [0, 10, 20])])
def test_realtime_clock_decimated_as_in_lockstep(
    context, short_scenario, spin_until, period, steps
):
    """In real time too, /clock comes every clock_period_s (on rclpy each is a callback a node)."""
    sim = SimNode(
        context=context,
        cli_args=sim_args(
            short_scenario, '-p', 'mode:=realtime', '-p', f'clock_period_s:={period}'
        ),
    )
    ctl = FakeController(context)
    clock = []
    ctl.node.create_subscription(
        msg.Clock, CLOCK, lambda m: clock.append(convert.stamp_to_sec(m.clock)), qos.COMMAND_QOS
    )
    ex = executor_with(context, sim, ctl.node)
    assert spin_until(ex, lambda: sim.finished, timeout=10.0)
    assert spin_until(ex, lambda: clock and clock[-1] == pytest.approx(0.1), timeout=5.0)
    assert sim.clock_published == len(steps)
    # step 0's /clock may precede this subscription's match (published at construction)
    assert sorted({round(c / DT) for c in clock} | {0}) == steps
