"""
ArduSub driver node `rov_ardusub_driver` (console script `ardusub_driver_node`).

Replaces the simulator on ArduSub (a BlueROV2 or ArduSub SITL) over MAVLink (pymavlink), after
../shared/ardusub/README.md (ArduSub 4.5.0 SITL, measured). The node owns its ROS interfaces and
the connection; every rule of a step is in a pure object it calls:
* `ardusub_link.ArduSubLink`: session and health, GCS HEARTBEAT, HEARTBEAT loss, the set-up
  (message intervals, the RC passthrough and RC_OVERRIDE_TIME confirmed by PARAM_VALUE and
  restored on exit, the mode, arming), the MAVLink messages, thrust command -> PWM with neutral
  when stale (`command_timeout_s`), disarmed or unconfigured, and the exit;
* `ardusub_odometry.OdometryStep`: LOCAL_POSITION_NED + ATTITUDE -> /rov/odom (ENU/FLU, stamped
  from time_boot_ms; `publish_clock`: /clock is the autopilot's time), `ScenarioEvents`: a
  scenario's events on SITL (SIM_* PARAM_SETs, emulated losses) published on /rov/faults/injected;
* `ardusub_mavlink`: opening the link off the executor thread, reading it without blocking;
* `ardusub_settings`: the parameters (config/ardusub_driver.yaml) and what is built of them.
A timer at `io_rate_hz` polls the link, reconnects every `reconnect_interval_s` while there is
none, and sends what is due. /diagnostics: 'autopilot' (ERROR with the reason: no link,
HEARTBEAT lost, disarmed, parameters not confirmed; WARN while waiting for the EKF origin),
'navigation', 'commands'.
"""

from pathlib import Path
import queue
import signal
import threading
import time

from rov_driver.ardusub_health import autopilot_report, command_report, HealthWatch, Report
from rov_driver.ardusub_link import ArduSubLink
from rov_driver.ardusub_mavlink import open_link, receive, ThrottledLog
from rov_driver.ardusub_odometry import OdomResult, ScenarioEvents
from rov_driver.ardusub_settings import DriverConfig, PARAMETERS
from rov_driver.vehicle_driver import THRUSTER_COUNT, thruster_forces
from rov_msgs_py import diagnostics, ros
from rov_msgs_py.convert import ArrayPublisher, sec_to_stamp, state_to_odometry
from rov_msgs_py.msg import Clock, Float64MultiArray, Odometry
from rov_msgs_py.node_main import declare_settings, log_at, run_node
from rov_msgs_py.qos import COMMAND_QOS, FAULT_EVENTS_QOS, ODOM_QOS, sensor_qos
from rov_msgs_py.topics import (
    CLOCK,
    FAULT_EVENTS,
    FAULT_EVENTS_LAYOUT,
    FRAME_BODY,
    FRAME_WORLD,
    ODOM,
    THRUSTER_CMD,
)

DEFAULT_ARDUSUB_FILE = Path(__file__).with_name('config') / 'ardusub_driver.yaml'
LEVELS = {'ok': diagnostics.OK, 'warn': diagnostics.WARN, 'error': diagnostics.ERROR}
DISARM_WAIT_S = 1.0
"""On exit, the wait for the autopilot's disarmed HEARTBEAT (1 Hz [README]) before restoring."""


class ArduSubDriverNode(ros.Node):
    """Thin node around `ArduSubLink`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_ardusub_driver', **kwargs)
        v = declare_settings(self, PARAMETERS, DEFAULT_ARDUSUB_FILE, 'ArduSubSettings').as_dict()
        config = DriverConfig.from_values(v)
        self.v, self.url = v, config.values['mavlink_url']
        self.log = ThrottledLog(self._emit, float(v['log_throttle_s']))
        self.link = ArduSubLink(config, self.log)
        self.events = ScenarioEvents.from_values(v, [t.motor for t in config.thrusters], self.log)
        if self.events.needs_engine_fail_type:
            self.link.reads.append('SIM_ENGINE_FAIL')
        self.conn = None
        self._results: queue.SimpleQueue = queue.SimpleQueue()
        self._connecting = False
        self._next_connect = 0.0
        self._health = HealthWatch()

        odom_qos = sensor_qos(lockstep=True) if v['odom_reliable'] else ODOM_QOS
        self._odom_pub = self.create_publisher(Odometry, ODOM, odom_qos)
        self._clock_pub = (
            self.create_publisher(Clock, CLOCK, COMMAND_QOS) if v['publish_clock'] else None
        )
        self._fault_pub = ArrayPublisher(
            self.create_publisher(Float64MultiArray, FAULT_EVENTS, FAULT_EVENTS_QOS),
            FAULT_EVENTS_LAYOUT,
        )
        self.create_subscription(Float64MultiArray, THRUSTER_CMD, self._on_command, COMMAND_QOS)
        self._odom_out = diagnostics.InputMonitor('odometry')
        self._commands_in = diagnostics.InputMonitor('thruster command')
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('autopilot', self._autopilot_diagnostics)
        self.diagnostics.add('navigation', self._nav_diagnostics)
        self.diagnostics.add('commands', self._command_diagnostics)
        self._timer = self.create_timer(1.0 / float(v['io_rate_hz']), self._on_tick)
        self.get_logger().info(config.summary(ODOM, THRUSTER_CMD))

    # the steps' state, as the tests and diagnostics read it
    session = property(lambda self: self.link.session)
    pwm_map = property(lambda self: self.link.pwm_map)
    counts = property(lambda self: self.link.counts)
    _pwm = property(lambda self: self.link.pwm)  # the last command's PWM (tests/test_sitl_events)

    def _emit(self, level: str, text: str) -> None:
        log_at(self, level, text)  # one call site per severity (rclpy)

    def _ros_now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ------------------------------------------------------------------ the link
    def _on_tick(self) -> None:
        now = time.monotonic()
        if self.conn is None:
            self._poll_connect(now)
        if self.conn is not None:
            self._drop_if(receive(self.conn, self._handle, self.link.counts, self.log))
        if self.conn is not None:
            try:
                self._drop_if(self.link.keep_up(self.conn.mav, now))
            except (OSError, ConnectionError) as exc:
                self._drop_if(str(exc))
        if self.conn is not None and self.link.session.may_publish(now):
            self._apply_events()
        self._update_health(now)

    def _poll_connect(self, now: float) -> None:
        if not self._connecting:
            if now >= self._next_connect:
                self._next_connect = now + float(self.v['reconnect_interval_s'])
                self._connecting = True
                args = (self.url, int(self.v['source_component']), self._results)
                threading.Thread(target=open_link, args=args, daemon=True).start()
            return
        try:
            result = self._results.get_nowait()
        except queue.Empty:
            return
        self._connecting = False
        if isinstance(result, str):
            self.link.session.connect_error = result
            period = self.v['reconnect_interval_s']
            self.log('warn', f'no link to {self.url}: {result}; trying every {period:g} s', 'link')
            return
        self.conn = result
        self.link.opened()

    def _drop_if(self, reason: str | None) -> None:
        if reason is None or self.conn is None:
            return
        self.link.dropped(reason)
        try:
            self.conn.close()
        except OSError:
            pass
        self.conn = None
        self._next_connect = time.monotonic() + float(self.v['reconnect_interval_s'])

    def _handle(self, m) -> None:
        r = self.link.handle(m, time.monotonic(), self._ros_now())
        if r is not None:
            self._publish(r)

    def _publish(self, r: OdomResult) -> None:
        if r.clock is not None and self._clock_pub is not None:
            self._clock_pub.publish(Clock(clock=sec_to_stamp(r.clock)))
        if r.rejected is not None:
            self.link.counts['odometry rejected'] += 1
            self.log('warn', f'ArduSub sample not forwarded: {r.rejected}', 'odometry')
        if r.state is None:
            return
        s = r.state
        self._odom_pub.publish(state_to_odometry(s.t, s.x1, s.x2, FRAME_WORLD, FRAME_BODY))
        self._odom_out.tick()
        self.link.counts['odometry published'] += 1
        self.events.on_odometry(float(s.x1[2]), self.link.odometry.now(self._ros_now()))

    def _apply_events(self) -> None:
        """Apply the scenario's due events (scenario time from the first odometry)."""
        t = self.link.odometry.now(self._ros_now())
        if 'SIM_ENGINE_FAIL' in self.link.param_types:
            self.events.engine_fail_type(self.link.param_types['SIM_ENGINE_FAIL'])
        for a in self.events.due(t):
            for p in a.params:
                self.link.confirmations.request(p)
            self._fault_pub.publish((t, *a.row[1:]))
            self.log('warn', f'scenario event: {a.describe()}')

    # ------------------------------------------------------------------ thrusters
    def _on_command(self, msg) -> None:
        forces = thruster_forces(msg.data)
        if forces is None:
            self.link.counts['rejected commands'] += 1
            self.log(
                'warn',
                f'rejected thruster command {list(msg.data)!r} (expected {THRUSTER_COUNT} finite '
                'forces, N): the last good one stays until the watchdog',
                'command',
            )
            return
        self._commands_in.tick()
        forces = self.events.scale(forces, self.link.odometry.now(self._ros_now()))
        clamped = self.link.command(forces, time.monotonic())
        if clamped:
            self.log(
                'warn',
                f'thrusters {clamped} clamped to the thrust curve (command {forces.tolist()} N)',
                'clamped',
            )

    # ------------------------------------------------------------------ health
    def _update_health(self, now: float) -> None:
        health = self.link.session.status(now)
        changed, publish = self._health.update(health)
        if changed and health[0] == 'error':
            self.get_logger().error(f'autopilot: {health[1]}')
        if publish:
            self.diagnostics.force_update()

    @staticmethod
    def _fill(st: diagnostics.Status, report: Report) -> None:
        st.summary(LEVELS[report.level], report.message)
        for key, value in report.values:
            st.add(key, value)

    def _autopilot_diagnostics(self, st: diagnostics.Status) -> None:
        self._fill(st, autopilot_report(self.link, self.url, time.monotonic()))

    def _nav_diagnostics(self, st: diagnostics.Status) -> None:
        stale = self._odom_out.fill(st)
        st.summary(
            diagnostics.WARN if stale else diagnostics.OK,
            'no odometry published' if stale else 'publishing',
        )
        st.add('clock reboots', self.link.odometry.boot_clock.reboots)
        st.add('rejected', self.link.counts['odometry rejected'])

    def _command_diagnostics(self, st: diagnostics.Status) -> None:
        self._commands_in.fill(st)
        self._fill(st, command_report(self.link, time.monotonic()))

    # ------------------------------------------------------------------ exit
    def _wait(self, seconds: float, done) -> bool:
        """Poll the link (no executor) for up to `seconds` until done(); return done()."""
        end = time.monotonic() + seconds
        while not done() and self.conn is not None and time.monotonic() < end:
            self._drop_if(receive(self.conn, self._handle, self.link.counts, self.log))
            time.sleep(0.01)
        return bool(done())

    def shut_down_link(self) -> None:
        """Neutral PWM, disarm if we armed, restore every parameter we changed (confirmed)."""
        link = self.link
        if self.conn is None:
            if link.ledger.to_restore():
                self.log('error', f'no link on exit: {link.ledger.to_restore()} NOT restored')
            return
        mav = self.conn.mav
        try:
            if link.begin_exit(mav, time.monotonic(), self.events.restore()):
                self._wait(DISARM_WAIT_S, lambda: not link.session.armed)
            self._wait(
                float(self.v['restore_timeout_s']) + 1.0,
                lambda: link.exit_step(mav, time.monotonic()),
            )
            link.send_rc(mav, time.monotonic(), force=True)
        except (OSError, ConnectionError) as exc:
            self.log('error', f'link lost while shutting down ({exc})')
        finally:
            if self.conn is not None:
                self.conn.close()
                self.conn = None

    def destroy_node(self):
        """Shut the link down (neutral, restore), then tear down."""
        try:
            self._timer.cancel()
            self.shut_down_link()
        except Exception as exc:  # noqa: BLE001 -- tearing down must go on; the failure is logged
            self.get_logger().error(f'ArduSub shut-down failed: {exc}')
        return super().destroy_node()


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _driver_with_own_signal_handlers() -> 'ArduSubDriverNode':
    # as vehicle_driver_node: SIGINT/SIGTERM raise KeyboardInterrupt so that destroy_node still
    # has a live context and link to send neutral and restore the parameters
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)
    return ArduSubDriverNode()


def main(args=None) -> int:
    """Console script `ardusub_driver_node`: spin until interrupted; neutral, restore, exit."""
    return run_node(_driver_with_own_signal_handlers, 'ardusub_driver_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
