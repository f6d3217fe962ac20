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

lockstep: event-driven on odometry; `rov_control.lockstep.LockstepSchedule` decides which sample to
  compute when (waiting, without blocking the executor, for the supervisor's command answering step
  k-L, `supervisor_lag_steps`; `supervisor_timeout_s` of wall time) and which command is in force.
realtime: a `realtime_rate_hz` timer computes u from the latest odometry and command.
W_hat travels in the command, so the step it takes effect at is the step that applies that command,
whatever the order in which the middleware delivers two topics (rclpy's executor takes the ready
subscriptions of a node in creation order, not in arrival order).
Safety: odometry with NaN/inf or older than `odom_timeout_s` -> zero thrust and a throttled error
until fresh valid odometry returns; a command with an invalid W_hat is rejected (previous kept,
logged); a non-finite tau_c never reaches the thrusters (zero thrust, logged); an invalid AFD command
is rejected (logged).
"""
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

from rov_msgs_py import ros
from rov_msgs_py.node_main import Param, declare_settings, run_node, tunable_parameters
from rov_msgs_py.codecs import CodecError, FddCommand
from rov_msgs_py.convert import ArrayPublisher, odometry_to_state, sec_to_stamp, yaw_to_quaternion
from rov_msgs_py.msg import Float64MultiArray, Odometry, Path as PathMsg, PoseStamped, WrenchStamped
from rov_msgs_py.qos import COMMAND_QOS, LATCHED_QOS, ODOM_QOS, sensor_qos
from rov_msgs_py.records import RECORD_LIVE_S, RecordStream, record_qos, rows_msgs
from rov_msgs_py.topics import (ALLOCATION, ALLOCATION_LAYOUT, CONTROL_RECORD, CONTROL_RECORD_LAYOUT, FDD_COMMAND,
                                FRAME_WORLD, ODOM, REFERENCE, REFERENCE_PATH, THRUSTER_CMD, WRENCH_CMD)
from rov_model.model import DEFAULT_VEHICLE_FILE, ContinuousHeading, ModelParameters, ThrusterParameters

from rov_control.allocation import validate_w_hat
from rov_control.core import ControllerCore
from rov_control.lockstep import LockstepSchedule

DEFAULT_CONTROLLER_FILE = Path(__file__).with_name('config') / 'controller.yaml'
MODES = ('lockstep', 'realtime')
THRUSTER_LABELS = ('u1', 'u2', 'u3', 'u4')
RECORD_QOS_DEPTH = 2000   # record messages queued for the isolator (not in the lockstep chain, may lag); chosen
PARAMETERS = (
    Param('mode', "lockstep: event-driven on /rov/odom; realtime: timer at realtime_rate_hz", choices=MODES),
    Param('realtime_rate_hz', "control rate in realtime mode, Hz", range=(1.0, 1000.0)),
    Param('wait_for_supervisor', "lockstep: wait for the supervisor's command answering step k-L"),
    Param('supervisor_timeout_s', "wall s to wait for the supervisor before proceeding", range=(0.01, 600.0)),
    Param('supervisor_lag_steps', "lockstep: step k applies the supervisor's command answering step k-L",
          range=(1, 100)),
    Param('odom_timeout_s', "odometry older than this (s) -> zero thrust", range=(0.001, 60.0)),
    Param('path_points', "poses in the latched /rov/reference/path", range=(2, 100000)),
    Param('log_throttle_s', "wall s between repeated error messages", range=(0.01, 3600.0)),
    Param('afd_record_samples', "steps kept for the isolator's AFD record (>= its identification record)",
          range=(1, 1000000)),
    Param('vehicle_file', "ROS parameter file with vehicle.* and thrusters.*; '' = bundled vehicle.yaml"),
    Param('gains.k1', "backstepping K1 [x, y, psi], 1/s, > 0; tunable", read_only=False),
    Param('gains.k2', "backstepping K2 [x, y, psi], 1/s, > 0; tunable", read_only=False),
    Param('gains.lambda', "backstepping Lambda [x, y, psi], 1/s^2, > 0; tunable", read_only=False),
    Param('current_estimate.vx', "nominal current estimate V_cx, m/s", range=(-10.0, 10.0)),
    Param('current_estimate.vy', "nominal current estimate V_cy, m/s", range=(-10.0, 10.0)),
    Param('reference.type', "reference type", choices=('ellipse',)),
    Param('reference.center_x', "ellipse centre x, m"),
    Param('reference.center_y', "ellipse centre y, m"),
    Param('reference.semi_axis_x', "ellipse semi-axis along x, m"),
    Param('reference.semi_axis_y', "ellipse semi-axis along y, m"),
    Param('reference.period_s', "one lap, s"),
    Param('reference.heading', "heading of the reference", choices=('tangent', 'fixed')),
    Param('reference.heading_rad', "heading for heading: fixed, rad"),
    Param('reference.ramp_s', "smooth start from rest, s"),
    Param('hold.resume_ramp_s', "re-acceleration time after a freeze, s"),
    Param('allocation.solver', "allocation solver", choices=('active_set', 'qpsolvers')),
    Param('allocation.thrust_weights', "thrust-effort weights q_i, 1/N"),
    Param('allocation.moment_error_weight', "k_m of the allocation-error weight diag(1, 1, k_m), 1/m"),
    Param('allocation.w_floor', "w_hat floor in the stage-2 cost weights"),
    Param('allocation.max_iterations', "active-set iteration cap", range=(1, 1000)),
)
"""The controller's parameters (defaults: config/controller.yaml). Read-only but the backstepping
gains, which `ros2 param set` changes at run time (from the next step on); the reference and
allocation blocks are checked by ControllerCore.from_param_dict, which names the key."""
CORE_PREFIXES = ('gains.', 'current_estimate.', 'reference.', 'hold.', 'allocation.')


class ControllerNode(ros.Node):
    """Thin node around `rov_control.core.ControllerCore`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_control', **kwargs)
        settings = declare_settings(self, PARAMETERS, DEFAULT_CONTROLLER_FILE, 'ControllerSettings')
        self.settings = settings
        self.mode = settings.mode
        self.wait_for_supervisor = settings.wait_for_supervisor
        self.supervisor_timeout_s = settings.supervisor_timeout_s
        self.odom_timeout_s = settings.odom_timeout_s
        self.log_throttle_s = settings.log_throttle_s
        vehicle = Path(settings.vehicle_file) if settings.vehicle_file else DEFAULT_VEHICLE_FILE
        params = ModelParameters.from_yaml(vehicle)
        u_max = ThrusterParameters.from_yaml(vehicle).u_max
        flat = {k: v for k, v in settings.as_dict().items() if k.startswith(CORE_PREFIXES)}
        self.core = ControllerCore.from_param_dict(flat, params, u_max)

        self.steps = 0
        self.zero_thrust_steps = 0
        self.rejected_w_hat = 0
        self.rejected_commands = 0
        self.schedule = LockstepSchedule(settings.supervisor_lag_steps, settings.wait_for_supervisor,
                                         settings.supervisor_timeout_s)
        self._latest = None         # realtime: (msg, t, x1, x2, psi) of the last valid odometry
        self._latest_command = None  # realtime: the last valid FDD command
        self._heading = ContinuousHeading()  # f(.) of (2) needs the continuous heading
        self.record = RecordStream(settings.afd_record_samples)  # the isolator's rows of the last steps, sent while held

        self._thrust_pub = ArrayPublisher(self.create_publisher(Float64MultiArray, THRUSTER_CMD, COMMAND_QOS),
                                          THRUSTER_LABELS)
        self._wrench_pub = self.create_publisher(WrenchStamped, WRENCH_CMD, COMMAND_QOS)
        self._reference_pub = self.create_publisher(PoseStamped, REFERENCE, COMMAND_QOS)
        self._path_pub = self.create_publisher(PathMsg, REFERENCE_PATH, LATCHED_QOS)
        self._allocation_pub = ArrayPublisher(self.create_publisher(Float64MultiArray, ALLOCATION, COMMAND_QOS),
                                              ALLOCATION_LAYOUT)
        self._record_pub = self.create_publisher(
            Float64MultiArray, CONTROL_RECORD, record_qos(RECORD_QOS_DEPTH))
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
            self._timer = self.create_timer(1.0 / settings.realtime_rate_hz, self._on_tick)
        self._publish_path(settings.path_points)
        tunable_parameters(self, {'gains.k1': self._gain_tuner('k1'), 'gains.k2': self._gain_tuner('k2'),
                                  'gains.lambda': self._gain_tuner('lam')})
        ref = self.core.reference.base
        self.get_logger().info(
            f"mode {self.mode}, allocation {type(self.core.allocator).__name__}, reference "
            f"{type(ref).__name__}, current estimate ({self.core.current_estimate.vx:g}, {self.core.current_estimate.vy:g}) m/s")

    def _gain_tuner(self, field: str):
        """Validates a new K1 / K2 / Lambda (BacksteppingGains: ValueError with the reason) and applies
        it from the next step on."""
        def tune(value):
            checked = getattr(dataclasses.replace(self.core.law.gains, **{field: value}), field)
            return lambda: self.core.set_gains(dataclasses.replace(self.core.law.gains, **{field: checked}))
        return tune

    # ------------------------------------------------------------------ inputs
    def _on_odom(self, msg) -> None:
        state = self._valid_odometry(msg)
        if state is None:
            self.schedule.skip()
            self._publish_zero(msg.header.stamp)
            return
        t, x1, x2 = state
        psi = float(x1[2])   # measured heading (the isolator's), before it is made continuous
        if self.mode == 'lockstep' and self.schedule.is_repeat(t, x1, x2):
            return  # the same step re-published (the simulator repeats step 0 until it hears us)
        x1[2] = self._heading(x1[2])
        if self.mode == 'realtime':
            if self._latest is None:
                self.core.set_time_origin(t)  # on wall time the reference starts at the first valid odometry
                self.get_logger().info(f"reference started at t = {t:.3f} s")
            self._latest = (msg, t, x1, x2, psi)
            return
        overruns = self.schedule.overruns
        ready = self.schedule.on_odometry(t, (msg, x1, x2, psi), time.monotonic())
        if self.schedule.overruns != overruns:
            self.get_logger().warn("new odometry while the previous step still waited for the supervisor; "
                                   "computing it now", throttle_duration_sec=self.log_throttle_s)
        self._run(ready)

    def _on_command(self, msg) -> None:
        try:
            cmd = FddCommand.from_values(msg.data)
        except CodecError as exc:
            self.rejected_commands += 1
            self.get_logger().error(f"rejected FDD command: {exc}", throttle_duration_sec=self.log_throttle_s)
            return
        try:
            validate_w_hat(cmd.w_hat)
        except ValueError as exc:
            self.rejected_w_hat += 1
            self.get_logger().error(f"rejected FDD command at stamp {cmd.stamp:.3f} s: {exc}; keeping "
                                    f"W_hat = {self.core.w_hat.tolist()}", throttle_duration_sec=self.log_throttle_s)
            return
        if self.mode == 'lockstep':
            self._run(self.schedule.on_command(cmd))
        else:
            self._latest_command = cmd

    def _on_watchdog(self) -> None:
        required = self.schedule.required_stamp
        ready = self.schedule.poll(time.monotonic())
        if ready:
            self.get_logger().warn(
                f"no supervisor command for step t = {required:.3f} s within {self.supervisor_timeout_s:g} s; "
                f"proceeding with the last one ({self.schedule.timeouts} timeouts)",
                throttle_duration_sec=self.log_throttle_s)
        self._run(ready)

    def _on_tick(self) -> None:
        if self._latest is None:
            self.get_logger().error("no valid odometry yet: zero thrust", throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(sec_to_stamp(self._now()))
            return
        msg, t, x1, x2, psi = self._latest
        age = self._now() - t
        if age > self.odom_timeout_s:
            self.get_logger().error(f"stale odometry ({age:.3f} s old > {self.odom_timeout_s:g} s): zero thrust "
                                    "until fresh odometry returns", throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(sec_to_stamp(self._now()))
            return
        self._compute(msg, t, x1, x2, psi, self._latest_command)

    # ------------------------------------------------------------------ step
    def _run(self, ready) -> None:
        for step in ready:
            msg, x1, x2, psi = step.sample
            self._compute(msg, step.t, x1, x2, psi, step.command)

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

    def _compute(self, msg, t: float, x1: np.ndarray, x2: np.ndarray, psi: float, cmd) -> None:
        if cmd is not None:
            changes, refused = self.core.follow(cmd, t, x1)
            for text in changes:
                self.get_logger().info(text)
            if refused:
                self.rejected_commands += 1
                self.get_logger().error(f"rejected AFD command: {refused}", throttle_duration_sec=self.log_throttle_s)
        v = x2.tolist()
        try:
            out = self.core.step(t, x1, x2)
        except ValueError as exc:
            self.get_logger().error(f"controller step failed ({exc}): zero thrust",
                                    throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(msg.header.stamp)
            return
        u = out.u.tolist()
        if not out.valid or len(u) != 4 or not all(map(math.isfinite, u)):
            self.get_logger().error(f"non-finite tau_c {out.tau_demand.tolist()} at t = {t:.3f} s: zero thrust",
                                    throttle_duration_sec=self.log_throttle_s)
            self._publish_zero(msg.header.stamp)
            return
        self.steps += 1
        # the thruster command first: in lockstep the simulator (the critical path) waits for it
        self._thrust_pub.publish(u)
        tau_c = out.tau_c.tolist()
        self._wrench_pub.publish(_wrench(msg.header.stamp, tau_c))
        self._reference_pub.publish(_pose(msg.header.stamp, out.reference.pos))
        u_c, u_aux = out.u_c.tolist(), out.u_aux.tolist()
        self._allocation_pub.publish([*u_c, *u_aux, *out.unattained.tolist(),
                                      1.0 if out.injection_saturated else 0.0, float(t)])
        self._record_step((float(t), psi, *v, *u_c, *u_aux, *tau_c), cmd)

    # ------------------------------------------------------------------ outputs
    def _record_step(self, row: tuple, cmd) -> None:
        """The isolator's row of this step: kept; sent while the command in force (`cmd`) holds the
        reference: the whole ring buffer at the first held step, then in batches of RECORD_BATCH_ROWS,
        and every step from RECORD_LIVE_S before the end of the injection on (the isolator decides at
        its last step); what is left at the release goes out with it."""
        held = cmd is not None and cmd.hold
        near_end = held and cmd.afd_active and row[0] >= cmd.t0 + cmd.duration - RECORD_LIVE_S
        for rows in self.record.add(row, held, near_end):
            self._send_record(rows)

    def _send_record(self, rows: list) -> None:
        for m in rows_msgs(rows, CONTROL_RECORD_LAYOUT):
            self._record_pub.publish(m)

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
