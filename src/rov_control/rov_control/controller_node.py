"""Controller node `rov_control` (console script `controller_node`): ControllerCore on the graph.

Subscribes /rov/odom and /rov/fdd/command (FDD_COMMAND_LAYOUT: hold the reference, AFD injection (11)
parameters and the diag(W_hat) the allocation uses from that command on). Publishes per step, in
this order, /rov/thrusters/cmd (u = u_c + u_aux, 4 N: first, the simulator waits for it in
lockstep), /rov/wrench/cmd (tau_c =
B(psi) W_hat u_c in `world`, stamped with the odometry stamp), /rov/reference (PoseStamped) and
/rov/control/allocation (ALLOCATION_LAYOUT); /rov/reference/path (Path, latched) once. While the
command in force holds the reference (an AFD phase is pending or running) it also publishes the
isolator's /rov/control/afd_record (CONTROL_RECORD_LAYOUT: rov_msgs_py.topics, rov_msgs_py.records): at the first held
step its ring buffer of the last `afd_record_samples` steps (the identification record reaches back
before the detection), then the rows in batches, and each step from RECORD_LIVE_S before the end of
the injection on. Parameters: config/controller.yaml.

lockstep: event-driven on odometry. On odom_k, once a supervisor command has ever been received and
  `wait_for_supervisor` is true, the step waits (without blocking the executor) for the command
  answering step k-1 (stamp_s >= t_{k-1}); after `supervisor_timeout_s` of wall time it logs and
  proceeds with the last command.
realtime: event-driven on odometry too (each fresh sample is answered at once, so every sample the
  FDD chain sees has its tau_c and record row with the same stamp; a timer beating against the
  vehicle's 200 Hz skipped and repeated samples); the latest supervisor command is in force.
Both modes take only odometry newer than the newest taken (rov_msgs_py.stamp_order: a late or
reordered sample is dropped, counted in `stale_odometry`; a stamp more than `stamp_resync_s`
behind is a restarted vehicle or simulator: the node resynchronises on it, logged).
FDD chain missing (rov_control.fdd_link): a step computed more than `supervisor_timeout_s` of wall
time after the last supervisor command marks the FDD unavailable: the controller publishes
/rov/fdd/status (DiagnosticArray, name 'rov_control: fdd link', level ERROR; the supervisor, the
topic's owner, cannot report its own absence), keeps tracking with the last W_hat and, in lockstep,
stops waiting for the supervisor; the next command makes it available again (status OK).
W_hat in force: published on /rov/control/w_hat (transient local) at start and on every change,
so a restarted supervisor starts from it; a restarted controller gets it back from the
supervisor's transient-local commands. `reference_origin_s` (realtime; NaN = the first valid
odometry) lets a restarted controller continue the mission's reference instead of starting it again.
W_hat travels in the command, so the step it takes effect at is the step that applies that command,
whatever the order in which the middleware delivers two topics (rclpy's executor takes the ready
subscriptions of a node in creation order, not in arrival order).
Safety: odometry with NaN/inf or older than `odom_timeout_s` -> zero thrust and a throttled error
until fresh valid odometry returns; a command with an invalid W_hat is rejected (previous kept,
logged); a non-finite tau_c never reaches the thrusters (zero thrust, logged); an invalid AFD command
is rejected (logged).
"""
import math
from collections import deque
import time
from pathlib import Path

import numpy as np

from rov_msgs_py import ros
from rov_msgs_py.node_main import declare_from_file, run_node
from rov_msgs_py.convert import ArrayPublisher, odometry_to_state, sec_to_stamp, yaw_to_quaternion
from rov_msgs_py.msg import (DiagnosticArray, DiagnosticStatus, Float64MultiArray, KeyValue, Odometry,
                             Path as PathMsg, PoseStamped, WrenchStamped)
from rov_msgs_py.qos import COMMAND_QOS, LATCHED_QOS, ODOM_QOS, sensor_qos
from rov_msgs_py.records import RECORD_LIVE_S, RecordStream, record_qos, rows_msgs
from rov_msgs_py.topics import (ALLOCATION, ALLOCATION_LAYOUT, CONTROL_RECORD, CONTROL_RECORD_LAYOUT, FDD_COMMAND,
                                FDD_COMMAND_LAYOUT, FRAME_WORLD, ODOM, REFERENCE, REFERENCE_PATH, THRUSTER_CMD,
                                WRENCH_CMD, CONTROL_W_HAT, STATUS)
from rov_msgs_py.stamp_order import NEW, RESYNC, StampOrder
from rov_sim.model import DEFAULT_VEHICLE_FILE, ContinuousHeading, MarineCurrent, ModelParameters
from rov_sim.plant import ThrusterParameters

from rov_control.allocation import validate_w_hat
from rov_control.core import ControllerCore
from rov_control.fdd_link import FddLink

DEFAULT_CONTROLLER_FILE = Path(__file__).with_name('config') / 'controller.yaml'
MODES = ('lockstep', 'realtime')
THRUSTER_LABELS = ('u1', 'u2', 'u3', 'u4')
_W_HAT = slice(FDD_COMMAND_LAYOUT.index('w1'), FDD_COMMAND_LAYOUT.index('w4') + 1)
STAMP_EPS = 1e-6  # s; stamps are integer nanoseconds, this absorbs float round trips
RECORD_QOS_DEPTH = 2000   # record messages queued for the isolator (not in the lockstep chain, may lag); chosen
DESCRIPTIONS = {
    'mode': "lockstep (event-driven on /rov/odom) | realtime (timer at realtime_rate_hz)",
    'realtime_rate_hz': "realtime: the vehicle's odometry rate, Hz (the loop is event-driven on /rov/odom; a gap "
                        "over 1.5 periods counts as a missed deadline)",
    'stamp_resync_s': "odometry this far (s) behind the newest is a new time base, not a late sample",
    'reference_origin_s': "realtime: reference time origin, s (NaN = the first valid odometry's stamp)",
    'wait_for_supervisor': "lockstep: wait for the supervisor's command answering step k-1",
    'supervisor_timeout_s': "wall s to wait for the supervisor before proceeding",
    'supervisor_lag_steps': "lockstep: step k applies the supervisor's command answering step k-L (L >= 1)",
    'odom_timeout_s': "odometry older than this (s) -> zero thrust",
    'scenario': "rov_sim scenario (name or path) whose reference and nominal current replace ours; '' = none",
    'path_points': "poses in the latched /rov/reference/path",
    'log_throttle_s': "wall s between repeated error messages",
    'afd_record_samples': "steps kept for the isolator's AFD record (>= its identification record)",
    'vehicle_file': "ROS parameter file with vehicle.* and thrusters.*; '' = bundled vehicle.yaml",
    'gains.k1': "backstepping K1 [x, y, psi], 1/s",
    'gains.k2': "backstepping K2 [x, y, psi], 1/s",
    'gains.lambda': "backstepping Lambda [x, y, psi], 1/s^2",
    'current_estimate.vx': "nominal current estimate V_cx, m/s",
    'current_estimate.vy': "nominal current estimate V_cy, m/s",
    'reference.type': "reference type (ellipse)",
    'reference.center_x': "ellipse centre x, m",
    'reference.center_y': "ellipse centre y, m",
    'reference.semi_axis_x': "ellipse semi-axis along x, m",
    'reference.semi_axis_y': "ellipse semi-axis along y, m",
    'reference.period_s': "one lap, s",
    'reference.heading': "tangent | fixed",
    'reference.heading_rad': "heading for heading: fixed, rad",
    'reference.ramp_s': "smooth start from rest, s",
    'hold.resume_ramp_s': "re-acceleration time after a freeze, s",
    'allocation.solver': "active_set | qpsolvers",
    'allocation.thrust_weights': "thrust-effort weights q_i, 1/N",
    'allocation.moment_error_weight': "k_m of the allocation-error weight diag(1, 1, k_m), 1/m",
    'allocation.w_floor': "w_hat floor in the stage-2 cost weights",
    'allocation.max_iterations': "active-set iteration cap",
}
FDD_LINK_STATUS = 'rov_control: fdd link'
CORE_PREFIXES = ('gains.', 'current_estimate.', 'reference.', 'hold.', 'allocation.')


class ControllerNode(ros.Node):
    """Thin node around `rov_control.core.ControllerCore`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_control', **kwargs)
        values = declare_from_file(self, DESCRIPTIONS, DEFAULT_CONTROLLER_FILE)
        self.mode = str(values['mode'])
        if self.mode not in MODES:
            raise ValueError(f"parameter mode: expected lockstep | realtime, got {self.mode!r}")
        for name in ('realtime_rate_hz', 'supervisor_timeout_s', 'odom_timeout_s', 'log_throttle_s'):
            v = values[name]
            if not (isinstance(v, float) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"parameter {name}: expected a number > 0, got {v!r}")
        lag = values['supervisor_lag_steps']
        if not (isinstance(lag, int) and not isinstance(lag, bool) and 1 <= lag <= 100):
            raise ValueError(f"parameter supervisor_lag_steps: expected an integer in 1..100, got {lag!r}")
        n_record = values['afd_record_samples']
        if isinstance(n_record, bool) or not isinstance(n_record, int) or n_record < 1:
            raise ValueError(f"parameter afd_record_samples: expected an integer >= 1, got {n_record!r}")
        if not (isinstance(values['path_points'], int) and values['path_points'] >= 2):
            raise ValueError(f"parameter path_points: expected an integer >= 2, got {values['path_points']!r}")
        self.wait_for_supervisor = bool(values['wait_for_supervisor'])
        self.odom_period_s = 1.0 / float(values['realtime_rate_hz'])
        self.order = StampOrder(float(values['stamp_resync_s']))
        self.fdd_link = FddLink(float(values['supervisor_timeout_s']), time.monotonic())
        self.missed_deadlines = 0   # realtime: odometry gaps over 1.5 periods
        self._odom_wall = None      # time.monotonic() of the last valid odometry
        origin = float(values['reference_origin_s'])
        self.supervisor_timeout_s = float(values['supervisor_timeout_s'])
        self.odom_timeout_s = float(values['odom_timeout_s'])
        self.log_throttle_s = float(values['log_throttle_s'])

        vehicle = Path(values['vehicle_file']) if values['vehicle_file'] else DEFAULT_VEHICLE_FILE
        params = ModelParameters.from_yaml(vehicle)
        u_max = ThrusterParameters.from_yaml(vehicle).u_max
        reference_dict, current = None, None
        if values['scenario']:
            from rov_sim.scenario import load_scenario
            scenario = load_scenario(values['scenario'])
            reference_dict = scenario.reference
            current = MarineCurrent(scenario.nominal_current.vx, scenario.nominal_current.vy)
        flat = {k: v for k, v in values.items() if k.startswith(CORE_PREFIXES)}
        self.core = ControllerCore.from_param_dict(flat, params, u_max, reference_dict=reference_dict,
                                                   current_estimate=current)

        self.steps = 0
        self.zero_thrust_steps = 0
        self.rejected_w_hat = 0
        self.rejected_commands = 0
        self.supervisor_timeouts = 0
        self._latest_odom = None   # (msg, t, x1, x2) of the last valid odometry (realtime)
        self._latest_psi = math.nan  # its measured heading (x1[2] is made continuous)
        self._pending = None       # lockstep: (msg, t, x1, x2, wall time) waiting for the supervisor
        self._recent_t = deque(maxlen=lag)  # lockstep: t_{k-L} .. t_{k-1} of the last computed steps
        self._commands = deque()   # lockstep: (stamp, values) of received FDD commands, oldest first
        self._command = None       # the FDD command in force
        self._w_hat = tuple(self.core.w_hat.tolist())  # the diag(W_hat) the allocation uses
        self._heading = ContinuousHeading()  # f(.) of (2) needs the continuous heading
        self._command_stamp = -math.inf
        self.record = RecordStream(n_record)    # the isolator's rows of the last steps, sent while held

        self._thrust_pub = ArrayPublisher(self.create_publisher(Float64MultiArray, THRUSTER_CMD, COMMAND_QOS),
                                          THRUSTER_LABELS)
        self._wrench_pub = self.create_publisher(WrenchStamped, WRENCH_CMD, COMMAND_QOS)
        self._reference_pub = self.create_publisher(PoseStamped, REFERENCE, COMMAND_QOS)
        self._path_pub = self.create_publisher(PathMsg, REFERENCE_PATH, LATCHED_QOS)
        self._allocation_pub = ArrayPublisher(self.create_publisher(Float64MultiArray, ALLOCATION, COMMAND_QOS),
                                              ALLOCATION_LAYOUT)
        self._record_pub = self.create_publisher(
            Float64MultiArray, CONTROL_RECORD, record_qos(RECORD_QOS_DEPTH))
        self._w_hat_pub = ArrayPublisher(self.create_publisher(Float64MultiArray, CONTROL_W_HAT, LATCHED_QOS),
                                         ('w1', 'w2', 'w3', 'w4'))
        self._status_pub = self.create_publisher(DiagnosticArray, STATUS, COMMAND_QOS)
        # lockstep: reliable like the simulator's publisher (a lost sample would stall the run);
        # realtime: sensor-data best effort, which also matches a vehicle driver's publisher
        self.create_subscription(Odometry, ODOM, self._on_odom,
                                 sensor_qos(lockstep=True) if self.mode == 'lockstep' else ODOM_QOS)
        self.create_subscription(Float64MultiArray, FDD_COMMAND, self._on_command, COMMAND_QOS)
        steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
        if self.mode == 'lockstep':
            # wall-clock watchdog: sim time does not advance while the step waits for the supervisor
            self._watchdog = self.create_timer(self.supervisor_timeout_s / 4.0, self._on_watchdog, clock=steady)
        else:
            if math.isfinite(origin):
                self.core.set_time_origin(origin)
                self.get_logger().info(f"reference origin t = {origin:.3f} s (parameter reference_origin_s)")
            self._origin_set = math.isfinite(origin)
            # wall clock: with use_sim_time and the simulator gone, ROS time stops too
            self._timer = self.create_timer(self.odom_timeout_s / 4.0, self._on_tick, clock=steady)
        self._publish_path(int(values['path_points']))
        self._w_hat_pub.publish(list(self._w_hat))
        ref = self.core.reference.base
        self.get_logger().info(
            f"mode {self.mode}, allocation {type(self.core.allocator).__name__}, reference "
            f"{type(ref).__name__} from {'scenario ' + values['scenario'] if values['scenario'] else 'controller.yaml'}"
            f", current estimate ({self.core.current_estimate.vx:g}, {self.core.current_estimate.vy:g}) m/s")

    # ------------------------------------------------------------------ inputs
    def _on_odom(self, msg) -> None:
        state = self._valid_odometry(msg)
        if state is None:
            self._recent_t.clear()  # no residual will answer a step without valid odometry: do not wait for one
            self._publish_zero(msg.header.stamp)
            return
        t, x1, x2 = state
        order = self.order.check(t)
        if order == RESYNC:
            self.get_logger().warn(f"odometry stamp {t:.3f} s is more than {self.order.resync_s:g} s behind the newest: "
                                   "a new time base (vehicle or simulator restarted); resynchronised")
            self._recent_t.clear()
            self._commands.clear()
            self._pending = None
        elif order != NEW:
            return  # late, reordered or re-published (the simulator repeats step 0 until it hears us)
        psi = float(x1[2])   # measured heading (the isolator's), before it is made continuous
        x1[2] = self._heading(x1[2])
        now_wall = time.monotonic()
        if self.mode == 'realtime':
            if self._odom_wall is not None and now_wall - self._odom_wall > 1.5 * self.odom_period_s:
                self.missed_deadlines += 1
            if not self._origin_set:
                self._origin_set = True
                self.core.set_time_origin(t)  # on wall time the reference starts at the first valid odometry
                self.get_logger().info(f"reference started at t = {t:.3f} s")
        self._odom_wall = now_wall
        self._latest_odom = (msg, t, x1, x2)
        self._latest_psi = psi
        if self.mode != 'lockstep':
            self._compute(msg, t, x1, x2, psi)
            return
        if self._pending is not None:
            self.get_logger().warn("new odometry while the previous step still waited for the supervisor; "
                                   "computing it now", throttle_duration_sec=self.log_throttle_s)
            self._run_pending()
        if self._must_wait():
            self._pending = (msg, t, x1, x2, psi, time.monotonic())
            return
        self._compute(msg, t, x1, x2, psi)

    def _on_command(self, msg) -> None:
        values = [float(v) for v in msg.data]
        if len(values) != len(FDD_COMMAND_LAYOUT) or not all(map(math.isfinite, values)):
            self.rejected_commands += 1
            reason = (f"non-finite values {values}" if len(values) == len(FDD_COMMAND_LAYOUT) else
                      f"Float64MultiArray has {len(values)} values, expected {len(FDD_COMMAND_LAYOUT)}")
            self.get_logger().error(f"rejected FDD command: {reason}", throttle_duration_sec=self.log_throttle_s)
            return
        cmd = dict(zip(FDD_COMMAND_LAYOUT, values))
        if self.fdd_link.on_command(time.monotonic()):
            self.get_logger().info("FDD commands again: FDD available")
            self._publish_fdd_status(DiagnosticStatus.OK, 'FDD available')
        try:
            cmd['w_hat'] = validate_w_hat(values[_W_HAT])
        except ValueError as exc:
            self.rejected_w_hat += 1
            self.get_logger().error(f"rejected FDD command at stamp {cmd['stamp_s']:.3f} s: {exc}; keeping "
                                    f"W_hat = {self.core.w_hat.tolist()}", throttle_duration_sec=self.log_throttle_s)
            return
        if self.mode == 'lockstep':
            self._commands.append((cmd['stamp_s'], cmd))
        else:
            self._command = cmd
        self._command_stamp = max(self._command_stamp, cmd['stamp_s'])
        if self._pending is not None and not self._must_wait():
            self._run_pending()

    def _on_watchdog(self) -> None:
        if self._pending is None:
            return
        if time.monotonic() - self._pending[5] >= self.supervisor_timeout_s:
            self.supervisor_timeouts += 1
            self.get_logger().warn(
                f"no supervisor command for step t = {self._required_stamp():.3f} s within "
                f"{self.supervisor_timeout_s:g} s; "
                f"proceeding with the last one ({self.supervisor_timeouts} timeouts)",
                throttle_duration_sec=self.log_throttle_s)
            self._run_pending()

    def _on_tick(self) -> None:
        """Realtime watchdog (wall clock): zero thrust while no valid odometry came for odom_timeout_s."""
        if self._odom_wall is not None and time.monotonic() - self._odom_wall <= self.odom_timeout_s:
            return
        what = "no valid odometry yet" if self._odom_wall is None else \
            f"no valid odometry for {time.monotonic() - self._odom_wall:.2f} s"
        self.get_logger().error(f"{what}: zero thrust", throttle_duration_sec=self.log_throttle_s)
        self._publish_zero(sec_to_stamp(self._now()))

    # ------------------------------------------------------------------ step
    def _required_stamp(self):
        """t_{k-L}: the step whose supervisor answer step k applies (None until L steps ran)."""
        return self._recent_t[0] if len(self._recent_t) == self._recent_t.maxlen else None

    def _must_wait(self) -> bool:
        required = self._required_stamp()
        return (self.wait_for_supervisor and self.fdd_link.available and self._command_stamp > -math.inf
                and required is not None
                and self._command_stamp < required - STAMP_EPS)

    def _select_command(self) -> None:
        """Lockstep: the command in force is the newest one answering a step <= t_{k-L}.

        Commands answering later steps stay queued, so which command a step applies does
        not depend on how far the FDD chain has run ahead (determinism with L > 1).
        """
        required = self._required_stamp()
        limit = math.inf if required is None else required + STAMP_EPS
        while self._commands and (self._commands[0][0] <= limit or self._command is None):
            self._command = self._commands.popleft()[1]

    def _run_pending(self) -> None:
        msg, t, x1, x2, psi, _ = self._pending
        self._pending = None
        self._compute(msg, t, x1, x2, psi)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _valid_odometry(self, msg):
        try:
            t, x1, x2 = odometry_to_state(msg)
        except (AttributeError, TypeError, ValueError) as exc:
            self.get_logger().error(f"unreadable odometry ({exc}): zero thrust",
                                    throttle_duration_sec=self.log_throttle_s)
            return None
        if not (math.isfinite(t) and all(map(math.isfinite, x1.tolist())) and all(map(math.isfinite, x2.tolist()))):
            self.get_logger().error(f"odometry with NaN/inf (x1 = {x1.tolist()}, x2 = {x2.tolist()}): zero thrust "
                                    "until valid odometry returns", throttle_duration_sec=self.log_throttle_s)
            return None
        age = self._now() - t
        if age > self.odom_timeout_s:
            self.get_logger().error(f"stale odometry (stamp {t:.3f} s, {age:.3f} s old > {self.odom_timeout_s:g} s): "
                                    "zero thrust", throttle_duration_sec=self.log_throttle_s)
            return None
        return t, x1, x2

    def _apply_command(self, t: float, x1: np.ndarray) -> None:
        if self.mode == 'lockstep':
            self._select_command()
        cmd = self._command
        if cmd is None:
            return
        if cmd['w_hat'] != self._w_hat:
            self._w_hat = cmd['w_hat']
            self.core.set_w_hat(self._w_hat)
            self._w_hat_pub.publish(list(self._w_hat))
            self.get_logger().info(f"W_hat = {self.core.w_hat.tolist()}")
        if cmd['hold'] >= 0.5 and not self.core.held:
            self.core.hold(t, x1)
            self.get_logger().info(f"reference frozen at t = {t:.3f} s")
        elif cmd['hold'] < 0.5 and self.core.held:
            self.core.release(t)
            self.get_logger().info(f"reference released at t = {t:.3f} s")
        try:
            if cmd['afd_active'] >= 0.5:
                afd = self.core.afd
                wanted = (cmd['afd_t0_s'], cmd['afd_amplitude_n'], cmd['afd_frequency_hz'], cmd['afd_duration_s'])
                if not afd.active or (afd.t0, afd.amplitude, afd.frequency, afd.duration) != wanted:
                    self.core.set_afd(True, *wanted)
            elif self.core.afd.active:
                self.core.set_afd(False)
        except ValueError as exc:
            self.rejected_commands += 1
            self.get_logger().error(f"rejected AFD command: {exc}", throttle_duration_sec=self.log_throttle_s)

    def _compute(self, msg, t: float, x1: np.ndarray, x2: np.ndarray, psi: float) -> None:
        age = self._now() - t
        if self.mode == 'realtime' and age > self.odom_timeout_s:
            self.get_logger().error(f"stale odometry ({age:.3f} s old > {self.odom_timeout_s:g} s): zero thrust "
                                    "until fresh odometry returns", throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(sec_to_stamp(self._now()))
            return
        self._apply_command(t, x1)
        v = x2.tolist()
        try:
            out = self.core.step(t, x1, x2)
        except ValueError as exc:
            self.get_logger().error(f"controller step failed ({exc}): zero thrust",
                                    throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(msg.header.stamp)
            return
        self._recent_t.append(t)
        u = out.u.tolist()
        if not out.valid or len(u) != 4 or not all(map(math.isfinite, u)):
            self.get_logger().error(f"non-finite tau_c {out.tau_demand.tolist()} at t = {t:.3f} s: zero thrust",
                                    throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(msg.header.stamp)
            return
        self.steps += 1
        # the thruster command first: in lockstep the simulator (the critical path) waits for it
        self._thrust_pub.publish(u)
        if self.fdd_link.on_step(time.monotonic()):
            text = (f"no FDD command for {self.fdd_link.timeout_s:g} s: FDD unavailable; tracking with the last "
                    f"W_hat = {list(self._w_hat)}")
            self.get_logger().error(text)
            self._publish_fdd_status(DiagnosticStatus.ERROR, text)
        tau_c = out.tau_c.tolist()
        self._wrench_pub.publish(_wrench(msg.header.stamp, tau_c))
        self._reference_pub.publish(_pose(msg.header.stamp, out.reference.pos))
        u_c, u_aux = out.u_c.tolist(), out.u_aux.tolist()
        self._allocation_pub.publish([*u_c, *u_aux, *out.unattained.tolist(),
                                      1.0 if out.injection_saturated else 0.0, float(t)])
        self._record_step((float(t), psi, *v, *u_c, *u_aux, *tau_c))

    # ------------------------------------------------------------------ outputs
    def _record_step(self, row: tuple) -> None:
        """The isolator's row of this step: kept; sent while the command in force holds the reference:
        the whole ring buffer at the first held step, then in batches of RECORD_BATCH_ROWS, and every
        step from RECORD_LIVE_S before the end of the injection on (the isolator decides at its last
        step); what is left at the release goes out with it."""
        cmd = self._command
        held = cmd is not None and cmd['hold'] >= 0.5
        near_end = held and cmd['afd_active'] >= 0.5 and \
            row[0] >= cmd['afd_t0_s'] + cmd['afd_duration_s'] - RECORD_LIVE_S
        for rows in self.record.add(row, held, near_end):
            self._send_record(rows)

    def _send_record(self, rows: list) -> None:
        for m in rows_msgs(rows, CONTROL_RECORD_LAYOUT):
            self._record_pub.publish(m)

    def _publish_fdd_status(self, level, text: str) -> None:
        st = DiagnosticStatus()
        st.level = level
        st.name = FDD_LINK_STATUS
        st.hardware_id = 'rov'
        st.message = text
        st.values = [KeyValue(key='fdd_available', value=str(self.fdd_link.available)),
                     KeyValue(key='w_hat', value=','.join(f'{v:.4f}' for v in self._w_hat)),
                     KeyValue(key='outages', value=str(self.fdd_link.outages))]
        arr = DiagnosticArray()
        t = self._latest_odom[1] if self._latest_odom is not None else self._now()
        arr.header.stamp = sec_to_stamp(max(t, 0.0))
        arr.status = [st]
        self._status_pub.publish(arr)

    def _publish_zero(self, stamp) -> None:
        self.zero_thrust_steps += 1
        self._thrust_pub.publish([0.0, 0.0, 0.0, 0.0])
        self._wrench_pub.publish(_wrench(stamp, [0.0, 0.0, 0.0]))

    def _publish_path(self, points: int) -> None:
        base = self.core.reference.base
        start = float(getattr(base, 'ramp_s', 0.0))
        period = float(getattr(base, 'period_s', 0.0))
        path = PathMsg()
        path.header.frame_id = FRAME_WORLD
        path.header.stamp = sec_to_stamp(max(self._now(), 0.0))
        path.poses = [_pose(path.header.stamp, base.sample(start + period * k / (points - 1)).pos)
                      for k in range(points)]
        self._path_pub.publish(path)


def _wrench(stamp, tau) -> WrenchStamped:
    msg = WrenchStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = FRAME_WORLD
    msg.wrench.force.x = float(tau[0])
    msg.wrench.force.y = float(tau[1])
    msg.wrench.force.z = 0.0
    msg.wrench.torque.x = 0.0
    msg.wrench.torque.y = 0.0
    msg.wrench.torque.z = float(tau[2])
    return msg


def _pose(stamp, pos) -> PoseStamped:
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = FRAME_WORLD
    msg.pose.position.x = float(pos[0])
    msg.pose.position.y = float(pos[1])
    msg.pose.position.z = 0.0
    msg.pose.orientation = yaw_to_quaternion(float(pos[2]))
    return msg


def main(args=None) -> int:
    """Console script `controller_node`: spin until interrupted."""
    return run_node(ControllerNode, 'controller_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
