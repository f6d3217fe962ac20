"""Isolator node (console script `isolator_node`): Goertzel isolation (15) and fault identification.

Subscribes /rov/odom (velocities, heading), /rov/fdd/residual (xi_eq), /rov/control/allocation
(u = u_c + u_aux, clipped to +-u_max as the thrusters are), /rov/wrench/cmd (tau_c), all paired by
stamp (lockstep step 4), plus /rov/fdd/command (the AFD phase: t0, Delta t) and /rov/fdd/w_hat
(latched). At the first sample with t >= t0 + Delta t it publishes /rov/fdd/isolation
(ISOLATION_LAYOUT). A window with a non-finite or missing sample gives valid = 0 (no decision); an
identification record with one gives no new W_hat. Parameters: config/fdd.yaml (+ `vehicle_file`).
"""
import math

import numpy as np

from rov_fdd.config import build_isolator
from rov_fdd.node_common import StampSync, declare_parameters, input_qos, read_wrench, vehicle_model
from rov_msgs_py import ros
from rov_msgs_py.node_main import run_node
from rov_msgs_py.convert import array_msg, array_values, odometry_to_state
from rov_msgs_py.msg import Float64MultiArray, Odometry, WrenchStamped
from rov_msgs_py.qos import COMMAND_QOS, LATCHED_QOS
from rov_msgs_py.topics import (ALLOCATION, ALLOCATION_LAYOUT, FDD_COMMAND, FDD_COMMAND_LAYOUT, ISOLATION,
                                ISOLATION_LAYOUT, ODOM, RESIDUAL, RESIDUAL_LAYOUT, W_HAT, WRENCH_CMD)

PARAMETERS = ('fdd.rate_hz', 'lowpass.passband_hz', 'lowpass.passband_attenuation_db', 'lowpass.stopband_hz',
              'lowpass.stopband_attenuation_db', 'afd.frequency_hz', 'afd.duration_s', 'isolation.window_s',
              'isolation.r_scale', 'isolation.c3', 'identification.thruster_time_constant_s',
              'identification.skip_s', 'identification.preroll_s', 'identification.w_min',
              'identification.min_fit', 'identification.min_response_n', 'supervisor.settle_s',
              'supervisor.w_hat_initial')
_ALLOC = {name: i for i, name in enumerate(ALLOCATION_LAYOUT)}
_RES = {name: i for i, name in enumerate(RESIDUAL_LAYOUT)}


class IsolatorNode(ros.Node):
    """Thin node around `rov_fdd.isolation.ActiveFaultIsolator`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_fdd_isolator', **kwargs)
        values = declare_parameters(self, PARAMETERS)
        depth = int(values['queue_depth_isolator'])
        vehicle, thrusters = vehicle_model(values)
        self.u_max = thrusters.u_max
        self.isolator = build_isolator(values, vehicle)
        self.log_throttle_s = float(values['log_throttle_s'])
        self.w_hat = np.array(values['supervisor.w_hat_initial'], dtype=float)
        self.sync = StampSync(('odom', 'residual', 'allocation', 'wrench'), max_pending=depth)
        self.results = []
        self._pub = self.create_publisher(Float64MultiArray, ISOLATION, COMMAND_QOS)
        # not in the lockstep chain: in lockstep it may fall behind, so its queues hold 10 s of samples
        mode = values['mode']
        self.create_subscription(Odometry, ODOM, self._on_odom, input_qos(mode, depth, sensor=True))
        self.create_subscription(Float64MultiArray, RESIDUAL, self._on_residual, input_qos(mode, depth))
        self.create_subscription(Float64MultiArray, ALLOCATION, self._on_allocation, input_qos(mode, depth))
        self.create_subscription(WrenchStamped, WRENCH_CMD, self._on_wrench, input_qos(mode, depth))
        self.create_subscription(Float64MultiArray, FDD_COMMAND, self._on_command, LATCHED_QOS)
        self.create_subscription(Float64MultiArray, W_HAT, self._on_w_hat, LATCHED_QOS)

    def _error(self, text: str) -> None:
        self.get_logger().error(text, throttle_duration_sec=self.log_throttle_s)

    # ------------------------------------------------------------------ inputs
    def _on_odom(self, msg) -> None:
        try:
            t, x1, x2 = odometry_to_state(msg)
        except (AttributeError, TypeError, ValueError) as exc:
            self._error(f"unreadable odometry ({exc}); sample dropped")
            return
        self._emit(self.sync.add('odom', t, (float(x1[2]), x2)))

    def _on_residual(self, msg) -> None:
        try:
            v = array_values(msg, len(RESIDUAL_LAYOUT))
        except ValueError as exc:
            self._error(f"malformed residual: {exc}")
            return
        if math.isfinite(v[_RES['stamp_s']]):
            self._emit(self.sync.add('residual', float(v[_RES['stamp_s']]), v[:3]))

    def _on_allocation(self, msg) -> None:
        try:
            v = array_values(msg, len(ALLOCATION_LAYOUT))
        except ValueError as exc:
            self._error(f"malformed allocation diagnostics: {exc}")
            return
        u = np.clip(v[0:4] + v[4:8], -self.u_max, self.u_max)
        if math.isfinite(v[_ALLOC['stamp_s']]):
            self._emit(self.sync.add('allocation', float(v[_ALLOC['stamp_s']]), u))

    def _on_wrench(self, msg) -> None:
        try:
            t, tau = read_wrench(msg)
        except ValueError as exc:
            self._error(f"{exc}; sample dropped")
            return
        self._emit(self.sync.add('wrench', t, tau))

    def _on_w_hat(self, msg) -> None:
        try:
            w = array_values(msg, 4)
        except ValueError as exc:
            self._error(f"malformed W_hat: {exc}")
            return
        if np.all(np.isfinite(w)) and np.all((w > 0.0) & (w <= 1.0)):
            self.w_hat = w
        else:
            self._error(f"rejected W_hat {w.tolist()}: needs 4 values in (0, 1]")

    def _on_command(self, msg) -> None:
        try:
            cmd = dict(zip(FDD_COMMAND_LAYOUT, array_values(msg, len(FDD_COMMAND_LAYOUT)).tolist()))
        except ValueError as exc:
            self._error(f"malformed FDD command: {exc}")
            return
        if cmd['afd_active'] >= 0.5:
            try:
                self.isolator.announce(cmd['afd_t0_s'], cmd['afd_duration_s'], self.w_hat)
            except ValueError as exc:
                self._error(f"rejected AFD phase: {exc}")

    # ------------------------------------------------------------------ processing
    def _emit(self, samples) -> None:
        for t, parts in samples:
            psi, x2 = parts['odom']
            result = self.isolator.step(t, x2, psi, parts['allocation'], parts['wrench'], parts['residual'])
            if result is None:
                continue
            self.results.append(result)
            ident = result.identification
            self.get_logger().info(
                f"AFD phase t0 = {result.t0:.3f} s: decision {result.decision}, r = "
                f"{np.round(result.r, 7).tolist()}, isolated thruster {result.isolated_thruster}, W_hat = "
                f"{np.round(result.w_hat, 4).tolist()}"
                + (f", fits {np.round(ident.fit, 3).tolist()}" if ident is not None else ''))
            if result.reason:
                self.get_logger().warn(f"AFD phase t0 = {result.t0:.3f} s: {result.reason}")
            self._pub.publish(array_msg(result.as_list(), ISOLATION_LAYOUT))


def main(args=None) -> int:
    """Console script `isolator_node`: spin until interrupted."""
    return run_node(IsolatorNode, 'isolator_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
