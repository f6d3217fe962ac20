"""
Isolator node (console script `isolator_node`): Goertzel isolation (15) and fault identification.

Inputs: the AFD records (node_common): /rov/control/afd_record from the controller (per step:
heading and velocities of the odometry it used, u_c and u_aux of the allocation, tau_c) and
/rov/fdd/afd_record from the supervisor (per residual sample: xi_eq and the commanded AFD phase,
t0, Delta t and the W_hat in force, which the phase's identification starts from). Both publishers
send only while a phase is pending or running, from the hold at detection: first their ring buffer
(the samples of the identification record before it, which reaches back before the detection), then
rows in batches, and every step near the end of the injection; so outside AFD phases this node
receives nothing. Rows are paired by stamp (within node_common.PAIR_TOLERANCE_NS, 1 us), in stamp
order (a row without its partner is dropped); u = u_c + u_aux within the thrust limits, as the
controller clips it (node_common.applied_thrust). At the first sample with t >= t0 + Delta t it
publishes /rov/fdd/isolation (ISOLATION_LAYOUT); with afd_timing.window sequential also at each
check point the supervisor commands as the phase's end, invalid while undecided (afd_timing.py;
logged at info, not a result for the diagnostics). A window with a non-finite or missing sample
gives valid = 0 (no decision); an identification record with one gives no new W_hat.
/diagnostics (rov_msgs_py.diagnostics): 'isolation' (the last result, samples paired and rows
dropped; WARN after a result without a valid decision; published at once with each result).
Parameters: config/fdd.yaml (+ `vehicle_file`).
"""

from collections import deque
import math

import numpy as np
from rov_fdd.config import build_isolator
from rov_fdd.isolation import IsolationResult
from rov_fdd.node_common import (
    applied_thrust,
    declare_parameters,
    PAIR_TOLERANCE_NS,
    record_samples,
    stamp_key,
    vehicle_model,
)
from rov_msgs_py import diagnostics, ros
from rov_msgs_py.codecs import CodecError, ResidualRecordRow
from rov_msgs_py.convert import array_msg
from rov_msgs_py.msg import Float64MultiArray
from rov_msgs_py.node_main import run_node, tunable_parameters
from rov_msgs_py.qos import COMMAND_QOS
from rov_msgs_py.records import msg_rows, record_qos
from rov_msgs_py.topics import (
    CONTROL_RECORD,
    CONTROL_RECORD_LAYOUT,
    ISOLATION,
    ISOLATION_LAYOUT,
    RESIDUAL_RECORD,
    RESIDUAL_RECORD_LAYOUT,
)

PARAMETERS = (
    'fdd.rate_hz',
    'lowpass.passband_hz',
    'lowpass.passband_attenuation_db',
    'lowpass.stopband_hz',
    'lowpass.stopband_attenuation_db',
    'afd.frequency_hz',
    'afd.duration_s',
    'isolation.window_s',
    'isolation.r_scale',
    'isolation.c3',
    'identification.thruster_time_constant_s',
    'identification.skip_s',
    'identification.preroll_s',
    'identification.w_min',
    'identification.min_fit',
    'identification.min_response_n',
    'supervisor.settle_s',
    'supervisor.w_hat_initial',
    'isolation.min_coverage',
    'isolation.max_gap_periods',
    'isolation.min_samples',
    'detection.max_gap_s',
    'detection.max_gap_periods',
    'identification.max_drift',
    'identification.pair_margin',
    'identification.consistent_fit',
    'afd_timing.window',
    'afd_timing.agree_tol',
    'afd_timing.quiet_ratio',
    'afd_timing.skip_s',
)
_CTL_W = len(CONTROL_RECORD_LAYOUT)
_RES_W = len(RESIDUAL_RECORD_LAYOUT)


class IsolatorNode(ros.Node):
    """Thin node around `rov_fdd.isolation.ActiveFaultIsolator`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_fdd_isolator', **kwargs)
        settings = declare_parameters(self, PARAMETERS, 'IsolatorSettings')
        depth = settings.queue_depth_isolator
        vehicle, thrusters = vehicle_model(settings.vehicle_file)
        self.limits = thrusters.bounds
        self.isolator = build_isolator(settings.as_dict(), vehicle)
        self.log_throttle_s = settings.log_throttle_s
        self.record_samples = record_samples(settings)
        # rows waiting for their partner, oldest first: (stamp key, row); bounded (a stream whose
        # partner never comes cannot grow without limit)
        self._ctl: deque = deque(maxlen=2 * self.record_samples)
        self._res: deque = deque(maxlen=2 * self.record_samples)
        self.last_key: int | None = None  # stamp (ns) of the last sample given to the isolator
        self.samples = 0  # samples given to the isolator
        self.dropped = 0  # rows without a partner
        self.results: list[IsolationResult] = []
        self._pub = self.create_publisher(Float64MultiArray, ISOLATION, COMMAND_QOS)
        # not in the lockstep chain: it may fall behind, so its queues are deep (messages of 1-500
        # rows)
        self.create_subscription(
            Float64MultiArray, CONTROL_RECORD, self._on_control_record, record_qos(depth)
        )
        self.create_subscription(
            Float64MultiArray, RESIDUAL_RECORD, self._on_residual_record, record_qos(depth)
        )
        tunable_parameters(self, {'isolation.c3': self._tune_c3})
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('isolation', self._isolation_diagnostics)

    def _tune_c3(self, c3: float):
        """Run-time c3 of (15), m/s: checked now, used by the next decision."""
        if not c3 > 0.0:
            raise ValueError(f'c3 of (15) must be > 0 m/s, got {c3}')
        return lambda: self.isolator.set_c3(c3)

    def _error(self, text: str) -> None:
        self.get_logger().error(text, throttle_duration_sec=self.log_throttle_s)

    # ------------------------------------------------------------------ inputs
    def _on_control_record(self, msg) -> None:
        try:
            rows = msg_rows(msg, _CTL_W)
        except ValueError as exc:
            self._error(f'malformed controller AFD record ({exc}); dropped')
            return
        self._queue(self._ctl, rows)
        self._pair()

    def _on_residual_record(self, msg) -> None:
        try:
            rows = msg_rows(msg, _RES_W)
        except ValueError as exc:
            self._error(f'malformed residual AFD record ({exc}); dropped')
            return
        for values in rows:
            try:
                row = ResidualRecordRow.from_values(values)
            except CodecError as exc:
                self._error(f'rejected residual record row: {exc}')
                continue
            if row.afd_active:
                if not all(0.0 <= v <= 1.0 for v in row.w_hat):
                    self._error(
                        f'rejected AFD phase: W_hat {list(row.w_hat)} needs 4 values in [0, 1]'
                    )
                    continue
                try:
                    self.isolator.announce(row.t0, row.duration, np.array(row.w_hat))
                except ValueError as exc:
                    self._error(f'rejected AFD phase: {exc}')
        self._queue(self._res, rows)
        self._pair()

    # ------------------------------------------------------------------ processing
    def _queue(self, queue: deque, rows) -> None:
        """
        Append the rows newer than this stream gave and than the last sample processed.

        Append the rows newer than what this stream already gave (a ring buffer re-sent at the next
        phase overlaps the rows of the last one) and than the last sample processed.
        """
        newest = queue[-1][0] if queue else self.last_key
        if newest is None or (self.last_key is not None and self.last_key > newest):
            newest = self.last_key
        for row in rows:
            if not math.isfinite(row[0]):
                continue
            key = stamp_key(row[0])
            if newest is not None and key <= newest:
                continue
            queue.append((key, row))
            newest = key

    def _pair(self) -> None:
        ctl, res = self._ctl, self._res
        while ctl and res:
            kc, kr = ctl[0][0], res[0][0]
            if abs(kc - kr) <= PAIR_TOLERANCE_NS:  # one sample (float64 seconds of its stamp)
                c, r = ctl.popleft()[1], res.popleft()[1]
                self._step(kc, c, r)
            elif kc < kr:
                ctl.popleft()
                self.dropped += 1
            else:
                res.popleft()
                self.dropped += 1

    def _step(self, key: int, c: tuple, r: tuple) -> None:
        self.last_key = key
        self.samples += 1
        u = np.array(applied_thrust(c[5:9], c[9:13], self.limits))
        result = self.isolator.step(key * 1e-9, c[2:5], c[1], u, c[13:16], r[1:4])
        if result is None:
            return
        if self.isolator.active:  # a sequential window's undecided check point: it injects on
            self.get_logger().info(f'AFD phase t0 = {result.t0:.3f} s: {result.reason}')
            self._pub.publish(array_msg(result.message().to_values(), ISOLATION_LAYOUT))
            return
        self.results.append(result)
        ident = result.identification
        self.get_logger().info(
            f'AFD phase t0 = {result.t0:.3f} s: decision {result.decision}, r = '
            f'{np.round(result.r, 7).tolist()}, isolated thruster {result.isolated_thruster}, '
            'W_hat = '
            f'{np.round(result.w_hat, 4).tolist()}'
            + (f', fits {np.round(ident.fit, 3).tolist()}' if ident is not None else '')
        )
        if result.reason:
            self.get_logger().warn(f'AFD phase t0 = {result.t0:.3f} s: {result.reason}')
        self._pub.publish(array_msg(result.message().to_values(), ISOLATION_LAYOUT))
        self.diagnostics.force_update()

    def _isolation_diagnostics(self, st: diagnostics.Status) -> None:
        last = self.results[-1] if self.results else None
        if last is None:
            st.summary(diagnostics.OK, 'no AFD phase yet')
        elif not last.valid or last.decision is None:
            st.summary(
                diagnostics.WARN,
                f'AFD phase t0 = {last.t0:.3f} s without a valid decision: {last.reason}',
            )
        else:
            st.summary(diagnostics.OK, f'AFD phase t0 = {last.t0:.3f} s: {last.decision}')
        st.add('results', len(self.results))
        st.add('samples paired', self.samples)
        st.add('rows dropped', self.dropped)
        st.add('rows waiting', len(self._ctl) + len(self._res))
        if last is not None:
            st.add('last t0 (s)', f'{last.t0:.3f}')
            st.add('last decision', str(last.decision))
            st.add('last r', ', '.join(f'{v:.4e}' for v in last.r))
            st.add('last isolated thruster', last.isolated_thruster or 'none')
            st.add('last w_hat', ', '.join(f'{v:.4f}' for v in last.w_hat))
            st.add('last reason', last.reason or 'none')


def main(args=None) -> int:
    """Console script `isolator_node`: spin until interrupted."""
    return run_node(IsolatorNode, 'isolator_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
