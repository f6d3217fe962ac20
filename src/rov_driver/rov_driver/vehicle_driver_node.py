"""
Real-vehicle driver node `rov_vehicle_driver` (console script `vehicle_driver_node`).

Replaces the simulator on a real vehicle by honouring the first three rows of the topic contract
(docs/ARCHITECTURE.md): publishes /rov/odom (pose in `world`, twist in `base_link`, the state of
(2)) from the lab's navigation (nav_msgs/Odometry on `nav_odom_topic`, ENU or NED), subscribes
/rov/thrusters/cmd (the 4 forces u of (3), N, Fig. 2) and publishes one normalized command per
vehicle channel on `thruster_output_topic`. It never publishes /clock or /rov/sim/truth: the graph
runs on wall time.

* odometry: converted by `NavConverter`, gated by `SampleGate` (NaN/inf, out-of-order, stale:
  counted, logged throttled, never forwarded), republished at the input rate with its stamp.
* commands: 4 finite forces -> `ThrusterMap` (table, sign, deadband, clamping counted and logged)
  -> published at once. A malformed command is rejected (counted, logged) and the last good output
  stays.
* watchdog: no valid command for `command_timeout_s` (wall) -> neutral (0 on every channel) at
  `output_rate_hz`, error logged throttled, until commands return; neutral also in destroy_node.
* /diagnostics (rov_msgs_py.diagnostics): 'commands' (ERROR while the watchdog holds neutral
  after commands came, WARN before the first one; published at once when that changes) and
  'navigation' (forwarded and rejected samples, the input's rate and age; WARN while stale).
Parameters: config/vehicle_driver.yaml.
"""

from pathlib import Path
import signal
import time

from rov_driver.driver_settings import build, check_topics, DEFAULT_DRIVER_FILE, PARAMETERS
from rov_driver.driver_step import DriverStep, ERROR, OK, WARN
from rov_driver.vehicle_driver import NavSample
from rov_model.model import DEFAULT_VEHICLE_FILE, ThrusterParameters
from rov_msgs_py import diagnostics, ros
from rov_msgs_py.convert import array_msg, stamp_to_sec, yaw_to_quaternion
from rov_msgs_py.msg import Float64MultiArray, Odometry
from rov_msgs_py.node_main import declare_settings, delegate, log_at, run_node
from rov_msgs_py.qos import COMMAND_QOS, ODOM_QOS, sensor_qos
from rov_msgs_py.topics import FRAME_BODY, FRAME_WORLD, ODOM, THRUSTER_CMD

__all__ = ['DEFAULT_DRIVER_FILE', 'main', 'PARAMETERS', 'VehicleDriverNode']
LEVELS = {OK: diagnostics.OK, WARN: diagnostics.WARN, ERROR: diagnostics.ERROR}
"""The step's levels (rov_driver.driver_step) as DiagnosticStatus has them."""


class _Outbox:
    """The step's outbox (rov_driver.driver_step.Outbox): the node's logger and /diagnostics."""

    def __init__(self, node: 'VehicleDriverNode') -> None:
        self.node = node

    def diagnostics(self) -> None:
        self.node.diagnostics.force_update()

    def log(self, level: str, text: str) -> None:
        log_at(self.node, level, text)


def _nav_sample(msg) -> NavSample | str:
    """Return the NavSample of a navigation message, or why it is unreadable."""
    try:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        return NavSample(
            stamp_to_sec(msg.header.stamp),
            (float(p.x), float(p.y), float(p.z)),
            (float(q.x), float(q.y), float(q.z), float(q.w)),
            (float(lin.x), float(lin.y), float(lin.z)),
            (float(ang.x), float(ang.y), float(ang.z)),
        )
    except (AttributeError, TypeError, ValueError) as exc:
        return str(exc)


class VehicleDriverNode(ros.Node):
    """Thin node around `rov_driver.driver_step.DriverStep`; see the module docstring."""

    converter = delegate('step', 'converter')
    gate = delegate('step', 'gate')
    thruster_map = delegate('step', 'thruster_map')
    watchdog = delegate('step', 'watchdog')
    rejected_commands = delegate('step', 'rejected_commands')
    rejected_quaternions = delegate('step', 'rejected_quaternions')
    rejected_odometry = delegate('step', 'rejected_odometry')
    odom_forwarded = delegate('step', 'odom_forwarded')
    outputs_published = delegate('step', 'outputs_published')
    neutral_published = delegate('step', 'neutral_published')

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_vehicle_driver', **kwargs)
        v = declare_settings(self, PARAMETERS, DEFAULT_DRIVER_FILE, 'DriverSettings').as_dict()
        check_topics(v)
        self.log_throttle_s = float(v['log_throttle_s'])
        self.step = DriverStep(*build(v), self.log_throttle_s, _Outbox(self), THRUSTER_CMD)
        vehicle = Path(v['vehicle_file']) if v['vehicle_file'] else DEFAULT_VEHICLE_FILE
        limits = ThrusterParameters.from_yaml(vehicle).bounds  # thrust_limits, or +-u_max
        uncovered = self.thruster_map.uncovered(limits)
        if uncovered:
            self.get_logger().warn(
                f'thrust curves of thrusters {uncovered} do not reach the thrust limits '
                f'{list(limits.lower)} .. {list(limits.upper)} N of {vehicle}: the controller may '
                'demand forces they clamp; lower thrusters.u_max (and thrust_limits) for it'
            )
        odom_qos = sensor_qos(lockstep=True) if v['odom_reliable'] else ODOM_QOS
        self._odom_pub = self.create_publisher(Odometry, ODOM, odom_qos)
        self._output_pub = self.create_publisher(
            Float64MultiArray, v['thruster_output_topic'], COMMAND_QOS
        )
        # best effort subscriber: matches a reliable (robot_localization's default) or best-effort
        # publisher
        self.create_subscription(Odometry, v['nav_odom_topic'], self._on_nav, ODOM_QOS)
        self.create_subscription(Float64MultiArray, THRUSTER_CMD, self._on_command, COMMAND_QOS)
        self._timer = self.create_timer(1.0 / float(v['output_rate_hz']), self._on_tick)
        self._labels = [f'ch{c}' for c in range(self.thruster_map.channel_count)]
        self._nav_in = diagnostics.InputMonitor('navigation')
        self._commands_in = diagnostics.InputMonitor('thruster command')
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('commands', self._command_diagnostics)
        self.diagnostics.add('navigation', self._nav_diagnostics)
        self.get_logger().info(
            f'navigation {v["nav_odom_topic"]} ({self.converter.convention}, twist '
            f'{self.converter.twist_frame}) '
            f'-> {ODOM}; {THRUSTER_CMD} -> {v["thruster_output_topic"]} '
            f'({self.thruster_map.channel_count} '
            f'channels, thrusters 1-4 on {[t.channel for t in self.thruster_map.thrusters]}); '
            'watchdog '
            f'{self.watchdog.timeout_s:g} s'
        )

    def _on_nav(self, msg) -> None:
        self._nav_in.tick()
        now = self.get_clock().now().nanoseconds * 1e-9
        state = self.step.on_nav(_nav_sample(msg), now, time.monotonic())
        if state is None:
            return
        out = Odometry()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = FRAME_WORLD
        out.child_frame_id = FRAME_BODY
        out.pose.pose.position.x = state.x
        out.pose.pose.position.y = state.y
        out.pose.pose.orientation = yaw_to_quaternion(state.psi)
        out.twist.twist.linear.x = state.u
        out.twist.twist.linear.y = state.v
        out.twist.twist.angular.z = state.r
        self._odom_pub.publish(out)

    def _on_command(self, msg) -> None:
        output = self.step.on_command(msg.data, time.monotonic())
        if output is not None:
            self._commands_in.tick()
            self._publish(output)

    def _on_tick(self) -> None:
        output = self.step.on_tick(time.monotonic())
        if output is not None:
            self._publish(output)

    def _command_diagnostics(self, st: diagnostics.Status) -> None:
        self._commands_in.fill(st)
        self._fill(st, self.step.command_report())

    def _nav_diagnostics(self, st: diagnostics.Status) -> None:
        self._fill(st, self.step.nav_report(self._nav_in.fill(st)))

    @staticmethod
    def _fill(st: diagnostics.Status, report) -> None:
        level, message, items = report
        st.summary(LEVELS[level], message)
        for key, value in items:
            st.add(key, value)

    def _publish(self, values) -> None:
        self._output_pub.publish(array_msg(values, self._labels))

    def destroy_node(self):
        """Neutral on every channel, then tear down."""
        try:
            self._timer.cancel()
            self._publish(self.step.neutral_output())
        except Exception as exc:  # noqa: BLE001 -- tearing down must go on; the failure is logged
            self.get_logger().error(f'could not publish neutral on shutdown: {exc}')
        return super().destroy_node()


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _driver_with_own_signal_handlers() -> 'VehicleDriverNode':
    # SIGINT/SIGTERM raise KeyboardInterrupt here instead of shutting the context down first
    # (rclpy's handler, installed by init, does that), so destroy_node can still publish neutral on
    # a live context. The output timer wakes the executor every 1 / output_rate_hz, so the handler
    # runs within one period.
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)
    return VehicleDriverNode()


def main(args=None) -> int:
    """Console script `vehicle_driver_node`: spin until interrupted; neutral on the way out."""
    return run_node(_driver_with_own_signal_handlers, 'vehicle_driver_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
