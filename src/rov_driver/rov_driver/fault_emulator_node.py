"""
Fault-emulation node `rov_fault_emulator` (console script `fault_emulator_node`), issue 26.

For a real vehicle: it sits between the controller's thruster command and the driver and scales
each command per thruster by the tunable parameter `thruster_efficiency` (4 numbers in [0, 1]; the
same parameter as on `rov_sim`), abruptly or, with `thruster_efficiency_ramp_s` > 0, linearly over
that time (the node's ROS time) from the efficiency in force (rov_scenario.fault_injection). A
thruster fault without damaging a propeller: the way to test the diagnosis in a pool.

Wiring (docs/VEHICLE.md): it subscribes `input_topic` (default /rov/thrusters/cmd, the
controller's own topic) and publishes on `output_topic` (default /rov/thrusters/cmd_faulty), both
with the controller's QoS (rov_msgs_py.qos.COMMAND_QOS); the driver is started with
`-r /rov/thrusters/cmd:=/rov/thrusters/cmd_faulty`, so that neither the controller nor run_graph
changes. A command that is not 4 finite numbers is refused (counted, logged throttled, not
forwarded: the driver's watchdog then goes neutral). A new efficiency acts from the next command
on; it is logged with the node's time and published on /rov/faults/injected (FAULT_EVENTS_LAYOUT),
which run_graph's recorder lists in summary.json `injected_faults`. A wrong length, NaN or a value
outside [0, 1] is refused by the parameter callback with its reason. /diagnostics
(rov_msgs_py.diagnostics): 'fault emulation' (the efficiency in force, the commands' rate and age;
WARN while a fault is emulated, published at once when a new efficiency takes effect).
Parameters: config/fault_emulator.yaml.
"""

from pathlib import Path

from rov_msgs_py import diagnostics, ros
from rov_msgs_py.convert import ArrayPublisher
from rov_msgs_py.msg import Float64MultiArray
from rov_msgs_py.node_main import declare_settings, Param, run_node, tunable_parameters
from rov_msgs_py.qos import COMMAND_QOS, FAULT_EVENTS_QOS
from rov_msgs_py.topics import FAULT_EVENTS, FAULT_EVENTS_LAYOUT
from rov_scenario.fault_injection import (
    check_efficiency,
    check_ramp,
    command_forces,
    EfficiencyRamp,
    event_row,
    HEALTHY,
    SOURCE_PARAMETER,
)

DEFAULT_EMULATOR_FILE = Path(__file__).with_name('config') / 'fault_emulator.yaml'
THRUSTER_LABELS = ('u1', 'u2', 'u3', 'u4')

PARAMETERS = (
    Param('input_topic', "std_msgs/Float64MultiArray topic of the controller's 4 forces, N"),
    Param('output_topic', 'topic of the scaled forces for the (remapped) driver, N'),
    Param(
        'thruster_efficiency',
        'emulated fault: 4 factors in [0, 1] scaling each thruster command from the next one on; '
        '[1, 1, 1, 1] = none; tunable',
        read_only=False,
    ),
    Param(
        'thruster_efficiency_ramp_s',
        's (ROS time) over which a new thruster_efficiency is reached linearly (0 = abrupt); '
        'tunable',
        range=(0.0, 3600.0),
        read_only=False,
    ),
    Param(
        'log_throttle_s',
        's wall; minimum interval between repeated warnings (rejected commands)',
        range=(0.001, 3600.0),
    ),
)
"""The emulator's parameters (defaults: config/fault_emulator.yaml); the thruster_efficiency ones
tunable."""


class FaultEmulatorNode(ros.Node):
    """Scales each thruster command by thruster_efficiency; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_fault_emulator', **kwargs)
        v = declare_settings(self, PARAMETERS, DEFAULT_EMULATOR_FILE, 'EmulatorSettings').as_dict()
        for name in ('input_topic', 'output_topic'):
            if not v[name]:
                raise ValueError(f'parameter {name}: expected a topic name, got an empty string')
        if v['input_topic'] == v['output_topic']:
            raise ValueError(
                f'parameters input_topic and output_topic: both {v["input_topic"]} (a loop)'
            )
        self.log_throttle_s = float(v['log_throttle_s'])
        self.ramp_s = check_ramp(v['thruster_efficiency_ramp_s'])
        try:
            start = check_efficiency(v['thruster_efficiency'])
        except ValueError as exc:
            raise ValueError(f'thruster_efficiency: {exc}') from None
        self.efficiency = EfficiencyRamp()
        self._pending: tuple[float, ...] | None = start if start != HEALTHY else None
        self.forwarded = 0
        self.rejected_commands = 0
        self.injected: list[tuple[float, ...]] = []  # the FAULT_EVENTS_LAYOUT rows published

        self._out = ArrayPublisher(
            self.create_publisher(Float64MultiArray, v['output_topic'], COMMAND_QOS),
            THRUSTER_LABELS,
        )
        self._fault_pub = ArrayPublisher(
            self.create_publisher(Float64MultiArray, FAULT_EVENTS, FAULT_EVENTS_QOS),
            FAULT_EVENTS_LAYOUT,
        )
        self.create_subscription(
            Float64MultiArray, v['input_topic'], self._on_command, COMMAND_QOS
        )
        self._commands_in = diagnostics.InputMonitor('thruster command')
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('fault emulation', self._emulation_diagnostics)
        tunable_parameters(
            self,
            {
                'thruster_efficiency': self._tune_efficiency,
                'thruster_efficiency_ramp_s': self._tune_ramp,
            },
        )
        self.get_logger().info(
            f'{v["input_topic"]} -> {v["output_topic"]}, each thruster command times '
            f'thruster_efficiency {list(start)}'
            + (' (from the first command)' if self._pending is not None else '')
        )

    def _tune_efficiency(self, value):
        w = check_efficiency(value)

        def apply() -> None:
            self._pending = w

        return apply

    def _tune_ramp(self, value):
        ramp = check_ramp(value)
        return lambda: setattr(self, 'ramp_s', ramp)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg) -> None:
        forces = command_forces(msg.data)
        if forces is None:
            self.rejected_commands += 1
            self.get_logger().warn(
                f'refused thruster command {list(msg.data)!r} (expected 4 finite forces, N): not '
                f'forwarded; {self.rejected_commands} refused so far',
                throttle_duration_sec=self.log_throttle_s,
            )
            return
        self._commands_in.tick()
        t = self._now()
        if self._pending is not None:
            w, self._pending = self._pending, None
            self.efficiency.set(t, w, self.ramp_s)
            row = event_row(t, w, self.ramp_s, SOURCE_PARAMETER)
            self.injected.append(row)
            self._fault_pub.publish(row)
            self.get_logger().info(
                f'thruster_efficiency {list(w)} from t = {t:.3f} s'
                + (f', ramp {self.ramp_s:g} s' if self.ramp_s > 0.0 else ', abrupt')
            )
            self.diagnostics.force_update()
        e = self.efficiency.at(t)
        self._out.publish([u * k for u, k in zip(forces, e)])
        self.forwarded += 1

    def _emulation_diagnostics(self, st: diagnostics.Status) -> None:
        e = tuple(self.efficiency.at(self._now()))
        self._commands_in.fill(st)
        if e == HEALTHY and self.efficiency.w_to == HEALTHY:
            st.summary(diagnostics.OK, 'no fault emulated')
        else:
            st.summary(diagnostics.WARN, f'emulating thruster efficiency {list(e)}')
        st.add('efficiency in force', ', '.join(f'{v:.4f}' for v in e))
        st.add('forwarded', self.forwarded)
        st.add('rejected commands', self.rejected_commands)


def main(args=None) -> int:
    """Console script `fault_emulator_node`: spin until interrupted."""
    return run_node(FaultEmulatorNode, 'fault_emulator_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
