"""
Simulator node `rov_sim` (console script `sim_node`): the plant of rov_sim.plant on the graph.

Publishes /clock, /rov/odom (measured state, docs/ARCHITECTURE.md contract) and /rov/sim/truth
(TRUTH_LAYOUT), subscribes /rov/thrusters/cmd. Parameters: config/sim.yaml.

lockstep: publish /rov/odom for step k (preceded by /clock on every `clock_period_s`-th step, on
  step 0 and on the final step); integrate k -> k+1 (one `Plant.step`) when a valid command arrives
  after odom_k. Until the first command, step 0 is re-published every
  `startup_republish_s` wall seconds (start order does not matter); after that, no command for
  `lockstep_timeout_s` wall seconds logs a warning and steps with the last command held.
realtime: a wall-clock timer at `rate_hz` steps with the latest valid command; /clock as in
lockstep, every `clock_period_s`.
The per-step sim time travels in the odometry stamp (every header stamp in the graph is copied from
it); /clock only keeps the nodes' ROS time current to within `clock_period_s`: a node's
now() is then at most, never more than, what it would be with a per-step /clock, so an input
staleness check (now - stamp > timeout) sees a sample as younger or equally old, never older.
Timing faults (scenario key `timing`, rov_sim.sensor_link) sit between the plant and the graph in
both modes (rov_sim.link_schedule): each step's odometry goes through the SensorLink (dropped,
late, out of order) and is published when it arrives, in real time at the first step at or after
its arrival (latencies round up to whole periods); each command through the CommandLink. In
lockstep the simulator waits only for the commands answering the samples delivered at a step (a
step whose samples were all lost advances at once, no deadlock); step 0 and its start-up
re-publications bypass the link.
Run-time faults: the tunable parameter `thruster_efficiency` (4 numbers in [0, 1]; the default
[1, 1, 1, 1] changes nothing) multiplies the scenario's W(t) per thruster from the next step on,
abruptly or, with `thruster_efficiency_ramp_s` > 0, linearly over that time from the efficiency in
force (Plant.set_efficiency); the truth's w1..w4 are the product. A wrong length, NaN or a value
outside [0, 1] is refused by the parameter callback with its reason. Each fault, the scenario's as
it takes effect and each setting, is logged with its sim time and published on
/rov/faults/injected (FAULT_EVENTS_LAYOUT, transient local) for the recorder's summary.json.
A command that is not 4 finite numbers is rejected (counted, logged throttled, previous command
held) and never integrated. /diagnostics (rov_msgs_py.diagnostics): 'simulation' (sim time, the
true W, the thruster commands' rate and age; WARN while no command came for
`diagnostics.input_stale_s` after the first one, or after a lockstep timeout until the next
update). At the scenario's duration the node logs "scenario complete" and sets
`finished`; `main` then stops spinning and exits 0.
"""

from pathlib import Path
import time

from rov_model.model import DEFAULT_VEHICLE_FILE
from rov_msgs_py import diagnostics, ros
from rov_msgs_py.convert import ArrayPublisher, sec_to_stamp, state_to_odometry
from rov_msgs_py.msg import Clock, Float64MultiArray, Odometry
from rov_msgs_py.node_main import declare_settings, delegate, log_at, run_node, tunable_parameters
from rov_msgs_py.qos import COMMAND_QOS, FAULT_EVENTS_QOS, sensor_qos
from rov_msgs_py.topics import (
    CLOCK,
    FAULT_EVENTS,
    FAULT_EVENTS_LAYOUT,
    ODOM,
    SIM_TRUTH,
    THRUSTER_CMD,
    TRUTH_LAYOUT,
)
from rov_scenario.scenario import load_scenario
from rov_sim.link_schedule import LinkSchedule, odometry_decimation
from rov_sim.noise import DEFAULT_SIM_FILE, NoiseParameters
from rov_sim.plant import Measurement, Plant
from rov_sim.plant_error import format_factors, plant_parameters
from rov_sim.sim_settings import NOISE_NAMES, PARAMETERS
from rov_sim.sim_step import Lockstep, OK, Realtime, SimStep, WARN

LEVELS = {OK: diagnostics.OK, WARN: diagnostics.WARN}
"""The step's levels (rov_sim.sim_step) as DiagnosticStatus has them."""


class _Outbox:
    """The step's outbox (rov_sim.sim_step.SimOutbox): the node's publishers and logger."""

    def __init__(self, node: 'SimNode') -> None:
        self.node = node

    def clock(self, t: float) -> None:
        self.node._clock_pub.publish(Clock(clock=sec_to_stamp(t)))

    def odometry(self, sample: Measurement) -> None:
        self.node._odom_pub.publish(state_to_odometry(sample.t, sample.x1, sample.x2))

    def truth(self, values: list[float]) -> None:
        self.node._truth_pub.publish(values)

    def fault_event(self, row: tuple[float, ...]) -> None:
        self.node._fault_pub.publish(row)

    def diagnostics(self) -> None:
        self.node.diagnostics.force_update()

    def complete(self) -> None:
        for timer in self.node._timers:
            timer.cancel()

    def log(self, level: str, text: str) -> None:
        log_at(self.node, level, text)


class SimNode(ros.Node):
    """Thin node around `rov_sim.sim_step.SimStep`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_sim', **kwargs)
        settings = declare_settings(self, PARAMETERS, DEFAULT_SIM_FILE, 'SimSettings')
        values = settings.as_dict()
        self.mode = settings.mode
        rate = settings.rate_hz
        vehicle = Path(values['vehicle_file']) if values['vehicle_file'] else DEFAULT_VEHICLE_FILE
        self.scenario = load_scenario(values['scenario'])
        noise = NoiseParameters.from_dict({n: values['noise.' + n] for n in NOISE_NAMES})
        model, thrusters, gain, factors = plant_parameters(
            vehicle, values['plant_error'], values['seed']
        )
        if factors is not None:
            self.get_logger().info(
                f'plant error +-{values["plant_error"]:g}: the plant is not the model '
                f'({format_factors(factors)})'
            )
        plant = Plant(
            model,
            thrusters,
            self.scenario,
            seed=values['seed'],
            dt=1.0 / rate,
            noise=noise,
            substeps=values['substeps'],
            gain=gain,
        )
        self.exit_linger_s = float(values['exit_linger_s'])
        lockstep = self.mode == 'lockstep'
        timeout_s = float(values['lockstep_timeout_s'])
        idle = [0.0, 0.0, 0.0, 0.0]
        self.step = SimStep(
            plant,
            self.scenario,
            LinkSchedule.for_scenario(self.scenario, values['seed'], idle),
            Lockstep(timeout_s) if lockstep else Realtime(),
            _Outbox(self),
            time.monotonic,
            idle,
            odom_every=odometry_decimation(rate, settings.odom_rate_hz),
            # /clock on every clock_every-th step (and on step 0 and the final one), both modes
            clock_every=max(1, int(round(settings.clock_period_s * rate))),
            exit_on_complete=bool(values['exit_on_complete']),
            log_throttle_s=float(values['log_throttle_s']),
        )
        self.step.start_efficiency(
            values['thruster_efficiency'], values['thruster_efficiency_ramp_s']
        )
        self._create_interfaces(values, lockstep, rate)
        self.get_logger().info(
            f"scenario '{self.scenario.name}' ({self.scenario.duration_s:g} s, "
            f'{self.scenario.source}), '
            f'mode {self.mode}, {rate:g} Hz'
            + ('' if self.step.odom_every == 1 else f', odometry {settings.odom_rate_hz:g} Hz')
            + f', seed {values["seed"]}'
            + ('' if self.step.schedule.perfect else f', timing faults {self.scenario.timing}')
        )
        tunable_parameters(
            self,
            {
                'thruster_efficiency': self.step.tune_efficiency,
                'thruster_efficiency_ramp_s': self.step.tune_ramp,
            },
        )
        self.step.publish(direct=True)

    def _create_interfaces(self, values: dict, lockstep: bool, rate: float) -> None:
        """Create the publishers, the command subscription, /diagnostics, the mode's timers."""
        # Reliable publishers match best-effort (driver-style) and reliable (lockstep) subscribers.
        # In lockstep the history is `lockstep_history_depth` deep so that a reader outside the
        # lockstep chain (isolator, recorder) that falls behind loses no sample.
        if lockstep:
            out_qos = ros.QoSProfile(
                history=ros.HistoryPolicy.KEEP_LAST,
                depth=values['lockstep_history_depth'],
                reliability=ros.ReliabilityPolicy.RELIABLE,
                durability=ros.DurabilityPolicy.VOLATILE,
            )
        else:
            out_qos = sensor_qos(lockstep=True)
        self._clock_pub = self.create_publisher(Clock, CLOCK, COMMAND_QOS)
        self._odom_pub = self.create_publisher(Odometry, ODOM, out_qos)
        self._truth_pub = ArrayPublisher(
            self.create_publisher(
                Float64MultiArray, SIM_TRUTH, out_qos if lockstep else COMMAND_QOS
            ),
            TRUTH_LAYOUT,
        )
        self._fault_pub = ArrayPublisher(
            self.create_publisher(Float64MultiArray, FAULT_EVENTS, FAULT_EVENTS_QOS),
            FAULT_EVENTS_LAYOUT,
        )
        self.create_subscription(Float64MultiArray, THRUSTER_CMD, self._on_command, COMMAND_QOS)
        self._commands_in = diagnostics.InputMonitor('thruster command')
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('simulation', self._simulation_diagnostics)
        run = self.step.run
        if isinstance(run, Lockstep):
            startup_s = float(values['startup_republish_s'])
            self._timers = [
                self.create_timer(startup_s, lambda: run.on_startup(self.step)),
                # checked four times per timeout: a late step is at most a quarter timeout late
                self.create_timer(run.timeout_s / 4.0, lambda: run.on_watchdog(self.step)),
            ]
        else:
            self._timers = [self.create_timer(1.0 / rate, lambda: run.on_tick(self.step))]

    plant = delegate('step', 'plant')
    finished = delegate('step', 'finished')
    rejected_commands = delegate('step', 'rejected_commands')
    timeouts = delegate('step', 'timeouts')
    clock_published = delegate('step', 'clock_published')

    def _on_command(self, msg) -> None:
        taken = self.step.commands_received
        self.step.on_command(msg.data)
        if self.step.commands_received > taken:
            self._commands_in.tick()
            if taken == 0 and isinstance(self.step.run, Lockstep):
                self._timers[0].cancel()  # step 0 is not re-published any more

    def _simulation_diagnostics(self, st: diagnostics.Status) -> None:
        level, message, items = self.step.report(self._commands_in.fill(st))
        st.summary(LEVELS[level], message)
        for key, value in items:
            st.add(key, value)


def main(args=None) -> int:
    """Console script `sim_node`: spin until the scenario is complete (exit 0) or interrupted."""
    return run_node(
        SimNode,
        'sim_node',
        args,
        until=lambda node: node.finished,
        linger_s=lambda node: node.exit_linger_s if node.finished else 0.0,
    )


if __name__ == '__main__':
    raise SystemExit(main())
