"""
The fault-emulation node (issue 26, section 1): thruster commands scaled by thruster_efficiency.

Between the controller's /rov/thrusters/cmd and the driver's remapped input: scales each command
per thruster (abrupt or ramped), refuses bad commands (not forwarded) and bad parameter values
(with the reason), and publishes each setting on /rov/faults/injected.
"""

from pathlib import Path
import subprocess
import sys

import pytest
from rov_driver.fault_emulator_node import FaultEmulatorNode
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import FAULT_EVENTS, FAULT_EVENTS_LAYOUT, THRUSTER_CMD

OUT = '/rov/thrusters/cmd_faulty'
U = [100.0, -200.0, 300.0, -400.0]


class Bench:
    """A controller publishing on /rov/thrusters/cmd and a driver listening on the output."""

    def __init__(self, context, emulator, spin_until):
        self.node = ros.create_node('bench', context=context)
        self.emulator, self.spin_until = emulator, spin_until
        self.out, self.events = [], []
        self.pub = self.node.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
        self.node.create_subscription(msg.Float64MultiArray, OUT, self.out.append, qos.COMMAND_QOS)
        self.node.create_subscription(
            msg.Float64MultiArray, FAULT_EVENTS, self.events.append, qos.FAULT_EVENTS_QOS
        )
        self.ex = ros.executors.SingleThreadedExecutor(context=context)
        self.ex.add_node(emulator), self.ex.add_node(self.node)
        assert spin_until(
            self.ex,
            lambda: (
                self.pub.get_subscription_count() >= 1
                and emulator._out.get_subscription_count() >= 1
            ),
            timeout=10.0,
        )

    def send(self, values) -> list:
        """Publish one command; return what came out (None if nothing was forwarded)."""
        n, rejected = len(self.out), self.emulator.rejected_commands
        self.pub.publish(msg.Float64MultiArray(data=[float(v) for v in values]))
        assert self.spin_until(
            self.ex,
            lambda: len(self.out) > n or self.emulator.rejected_commands > rejected,
            timeout=10.0,
        )
        return list(self.out[-1].data) if len(self.out) > n else None


def test_commands_are_scaled_from_the_next_one_and_each_setting_is_an_event(
    context, spin_until, capfd
):
    emulator = FaultEmulatorNode(context=context)
    bench = Bench(context, emulator, spin_until)
    assert bench.send(U) == U  # the default forwards unchanged
    (result,) = emulator.set_parameters(
        [ros.Parameter('thruster_efficiency', value=[1.0, 1.0, 0.6, 0.0])]
    )
    assert result.successful, result.reason
    assert bench.send(U) == [100.0, -200.0, 300.0 * 0.6, 0.0]
    assert bench.send([10.0, 10.0, 10.0, 10.0]) == [10.0, 10.0, 6.0, 0.0]
    assert bench.out[-1].layout.dim[0].label == 'u1,u2,u3,u4'
    assert spin_until(bench.ex, lambda: len(bench.events) == 1)
    row = convert.array_values(bench.events[0], len(FAULT_EVENTS_LAYOUT)).tolist()
    assert row[1:] == [1.0, 1.0, 0.6, 0.0, 0.0, 1.0]
    assert row[0] == pytest.approx(emulator.injected[0][0])
    err = capfd.readouterr().err
    assert 'thruster_efficiency [1.0, 1.0, 0.6, 0.0] from t = ' in err and ', abrupt' in err


def test_a_ramp_scales_linearly_in_the_nodes_time(context, spin_until):
    emulator = FaultEmulatorNode(
        context=context, cli_args=['--ros-args', '-p', 'thruster_efficiency_ramp_s:=3600.0']
    )
    bench = Bench(context, emulator, spin_until)
    (result,) = emulator.set_parameters(
        [ros.Parameter('thruster_efficiency', value=[0.0, 1.0, 1.0, 1.0])]
    )
    assert result.successful, result.reason
    first = bench.send(U)
    second = bench.send(U)
    t0 = emulator.efficiency.t_start
    assert emulator.efficiency.t_end == pytest.approx(t0 + 3600.0)
    # an hour-long ramp: each command a little lower than the one before, never 0 yet
    assert U[0] >= first[0] > second[0] > 0.0 and first[1:] == second[1:] == U[1:]
    now = emulator.get_clock().now().nanoseconds * 1e-9
    assert second[0] >= U[0] * (1.0 - (now - t0) / 3600.0) - 1e-9
    assert emulator.injected[0][5] == 3600.0


@pytest.mark.parametrize(
    'bad',
    [[1.0, 2.0, 3.0], [1.0, float('nan'), 0.0, 0.0], [1.0, float('inf'), 0.0, 0.0], []],
)
def test_bad_commands_are_refused_not_forwarded(context, spin_until, spin_for, bad):
    emulator = FaultEmulatorNode(context=context)
    bench = Bench(context, emulator, spin_until)
    assert bench.send(bad) is None
    assert emulator.rejected_commands == 1 and emulator.forwarded == 0
    spin_for(bench.ex, 0.2)
    assert bench.out == []
    assert bench.send(U) == U  # a good one after it goes through


@pytest.mark.parametrize(
    'bad, reason',
    [
        ([1.0, 1.0, -0.5, 1.0], 'thruster_efficiency: thruster 3: -0.5 is outside [0, 1]'),
        (
            [1.0, 1.0],
            'thruster_efficiency: expected 4 numbers in [0, 1] (one per thruster), got 2',
        ),
        ([float('nan'), 1.0, 1.0, 1.0], 'thruster_efficiency: thruster 1: nan is not a finite'),
    ],
)
def test_bad_efficiencies_are_refused_with_the_reason(context, spin_until, bad, reason):
    emulator = FaultEmulatorNode(context=context)
    bench = Bench(context, emulator, spin_until)
    (result,) = emulator.set_parameters([ros.Parameter('thruster_efficiency', value=bad)])
    assert not result.successful and result.reason.startswith(reason), result.reason
    (result,) = emulator.set_parameters([ros.Parameter('thruster_efficiency_ramp_s', value=-1.0)])
    assert not result.successful
    assert list(emulator.get_parameter('thruster_efficiency').value) == [1.0] * 4
    assert bench.send(U) == U and emulator.injected == []


def test_the_documented_wiring_feeds_the_driver_the_scaled_commands(context, spin_until):
    """
    The driver remapped as docs/VEHICLE.md says takes the emulator's commands, not the raw ones.

    Bundled driver curve: 875 N -> 0.5, 35 N -> 0.1 (command = sqrt(F / 3500 N)).
    """
    from rov_driver.vehicle_driver_node import VehicleDriverNode

    doc = (Path(__file__).resolve().parents[3] / 'docs' / 'VEHICLE.md').read_text()
    remap = '/rov/thrusters/cmd:=/rov/thrusters/cmd_faulty'
    driver_line = (
        'ros2 run rov_driver vehicle_driver_node --ros-args --params-file my_vehicle_driver.yaml'
    )
    assert f'{driver_line} -r {remap}' in doc
    assert 'ros2 run rov_driver fault_emulator_node' in doc
    assert 'ros2 param set /rov_fault_emulator thruster_efficiency "[1.0, 1.0, 0.6, 1.0]"' in doc
    emulator = FaultEmulatorNode(
        context=context,
        cli_args=['--ros-args', '-p', 'thruster_efficiency:=[1.0, 0.04, 1.0, 0.0]'],
    )
    driver = VehicleDriverNode(
        context=context, cli_args=['--ros-args', '-p', 'command_timeout_s:=60.0', '-r', remap]
    )
    bench = Bench(context, emulator, spin_until)
    bench.ex.add_node(driver)
    channels = []
    bench.node.create_subscription(
        msg.Float64MultiArray,
        '/rov/thrusters/normalized',
        lambda m: channels.append(list(m.data)),
        qos.COMMAND_QOS,
    )
    assert spin_until(bench.ex, lambda: emulator._out.get_subscription_count() >= 2, timeout=10.0)
    assert bench.send([875.0, 875.0, 35.0, 875.0]) == [875.0, 35.0, 35.0, 0.0]
    assert spin_until(bench.ex, lambda: driver.outputs_published >= 1, timeout=10.0)
    assert spin_until(bench.ex, lambda: any(c != [0.0] * 4 for c in channels), timeout=10.0)
    got = [c for c in channels if c != [0.0] * 4][-1]
    assert got == pytest.approx([0.5, 0.1, 0.1, 0.0])
    assert driver.outputs_published == 1  # the raw command never reached it
    driver.destroy_node()


def test_a_loop_or_a_bad_start_value_stops_it_with_one_line():
    # the console script's main, run as a module: colcon installs the script in lib/rov_driver,
    # not beside the interpreter as pip does (tests/test_node_main.py runs the script itself)
    exe = [sys.executable, '-m', 'rov_driver.fault_emulator_node']
    for args, needle in (
        (['-p', 'output_topic:=/rov/thrusters/cmd'], 'a loop'),
        (['-p', 'thruster_efficiency:=[1.0, 1.0, 1.5, 1.0]'], 'thruster 3: 1.5 is outside'),
    ):
        proc = subprocess.run(
            [*exe, '--ros-args', *args], capture_output=True, text=True, timeout=60
        )
        assert proc.returncode == 2, proc.stderr
        assert needle in proc.stderr and 'Traceback' not in proc.stderr
