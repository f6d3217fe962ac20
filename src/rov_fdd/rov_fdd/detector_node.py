"""
Detector node (console script `detector_node`).

The SMO (6)-(7), LPF (9) and threshold (10) on the graph.

Subscribes /rov/odom (x1, x2) and /rov/wrench/cmd (tau_c), pairs them by stamp (lockstep step 3;
`mode` lockstep: reliable inputs, realtime: sensor-data QoS on odometry; an odometry sample the
real-time controller dropped as late is paired with the tau_c in force, `detection.hold_s`) and
publishes /rov/fdd/residual (RESIDUAL_LAYOUT: xi_eq, ||Xi xi_eq||, threshold, the sample's heading,
world-frame rates and thrust u, stamp) for every pair. With `sequential.test` cusum it also pairs
/rov/control/allocation by stamp (held as tau_c is: a dropped sample's thrusters kept the last
command), u = u_c + u_aux within the thrust limits, for the supervisor's sequential test; else u
is NaN. Bad input (unreadable or non-finite values, stale odometry) gives a residual of NaN for
that stamp, so the supervisor answers the step and reports it, never a detection; the observer
restarts on the next valid sample (after `detection.warmup_s`). Parameters: config/fdd.yaml (+
`vehicle_file`). /diagnostics (rov_msgs_py.diagnostics): 'residual' (the inputs' rates and ages,
samples, invalid samples; WARN on an invalid sample, at once, or a stale input).
"""

import math

from rov_fdd.config import build_detector
from rov_fdd.node_common import (
    applied_thrust,
    declare_parameters,
    input_qos,
    read_wrench,
    StampSync,
    vehicle_model,
)
from rov_msgs_py import diagnostics, ros
from rov_msgs_py.codecs import Allocation, CodecError
from rov_msgs_py.convert import ArrayPublisher, odometry_to_state
from rov_msgs_py.msg import Float64MultiArray, Odometry, WrenchStamped
from rov_msgs_py.node_main import run_node, tunable_parameters
from rov_msgs_py.qos import COMMAND_QOS
from rov_msgs_py.topics import ALLOCATION, ODOM, RESIDUAL, RESIDUAL_LAYOUT, WRENCH_CMD

PARAMETERS = (
    'fdd.rate_hz',
    'fdd.current_estimate',
    'observer.k',
    'observer.rho',
    'observer.gamma',
    'lowpass.passband_hz',
    'lowpass.passband_attenuation_db',
    'lowpass.stopband_hz',
    'lowpass.stopband_attenuation_db',
    'detection.xi_gain',
    'detection.c1',
    'detection.c2',
    'detection.warmup_s',
    'detection.max_gap_s',
    'detection.max_gap_periods',
    'detection.hold_s',
    'identification.thruster_time_constant_s',
    'sequential.test',
)
NO_THRUST = (math.nan,) * 4


class DetectorNode(ros.Node):
    """Thin node around `rov_fdd.detector.FaultDetector`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_fdd_detector', **kwargs)
        settings = declare_parameters(self, PARAMETERS, 'DetectorSettings')
        vehicle, thrusters = vehicle_model(settings.vehicle_file)
        self.detector = build_detector(settings.as_dict(), vehicle)
        self.stale_timeout_s = settings.stale_timeout_s
        self.log_throttle_s = settings.log_throttle_s
        self.limits = thrusters.bounds
        # the thrust u of each sample for the supervisor's sequential test (cusum only)
        self.thrust_input = settings.sequential_test == 'cusum'
        held = ('wrench', 'allocation') if self.thrust_input else ('wrench',)
        self.sync = StampSync(
            ('odom', *held),
            resync_s=settings.stamp_resync_s,
            held=held,
            hold_s=settings.detection_hold_s,
        )
        self.samples = 0
        self.invalid_samples = 0
        self.detections = 0
        self._resyncs = 0
        self._filled = 0
        self._pub = ArrayPublisher(
            self.create_publisher(Float64MultiArray, RESIDUAL, COMMAND_QOS), RESIDUAL_LAYOUT
        )
        mode, depth = settings.mode, settings.queue_depth
        self.create_subscription(
            Odometry, ODOM, self._on_odom, input_qos(mode, depth, sensor=True)
        )
        self.create_subscription(
            WrenchStamped, WRENCH_CMD, self._on_wrench, input_qos(mode, depth)
        )
        if self.thrust_input:
            self.create_subscription(
                Float64MultiArray, ALLOCATION, self._on_allocation, input_qos(mode, depth)
            )
        tunable_parameters(self, {'detection.c1': self._tune_c1, 'detection.c2': self._tune_c2})
        self._inputs = {
            'odom': diagnostics.InputMonitor('odometry'),
            'wrench': diagnostics.InputMonitor('wrench'),
        }
        self._invalid_reported = 0
        self._detections_reported = 0
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('residual', self._residual_diagnostics)
        self.get_logger().info(
            f'SMO + order-{self.detector.lowpass.sos.shape[0] * 2} LPF, c1 = '
            f'{self.detector.c1:g} N, c2 = {self.detector.c2:g}'
        )

    def _tune_c1(self, c1: float):
        """Run-time c1 of (10), N: checked now, applied from the next sample on."""
        if not c1 > 0.0:
            raise ValueError(f'c1 of (10) must be > 0 N, got {c1}')
        return lambda: self.detector.set_threshold(c1, self.detector.c2)

    def _tune_c2(self, c2: float):
        """Run-time c2 of (10): checked now, applied from the next sample on."""
        if not c2 > 0.0:
            raise ValueError(f'c2 of (10) must be > 0, got {c2}')
        return lambda: self.detector.set_threshold(self.detector.c1, c2)

    def _error(self, text: str) -> None:
        self.get_logger().error(text, throttle_duration_sec=self.log_throttle_s)

    def _on_odom(self, msg) -> None:
        self._inputs['odom'].tick()
        try:
            t, x1, x2 = odometry_to_state(msg)
        except (AttributeError, TypeError, ValueError) as exc:
            self._error(f'unreadable odometry ({exc}); sample dropped')
            return
        if not math.isfinite(t):
            self._error('odometry with a non-finite stamp; sample dropped')
            return
        self._emit(self.sync.add('odom', t, (x1, x2)))

    def _on_wrench(self, msg) -> None:
        self._inputs['wrench'].tick()
        try:
            t, tau = read_wrench(msg)
        except ValueError as exc:
            self._error(f'{exc}; sample dropped')
            return
        self._emit(self.sync.add('wrench', t, tau))

    def _on_allocation(self, msg) -> None:
        try:
            a = Allocation.from_values(msg.data)
        except CodecError as exc:
            self._error(f'unreadable allocation ({exc}); sample dropped')
            return
        self._emit(
            self.sync.add('allocation', a.stamp, applied_thrust(a.u_c, a.u_aux, self.limits))
        )

    def _emit(self, pairs) -> None:
        if self.sync.resyncs != self._resyncs:
            self._resyncs = self.sync.resyncs
            self.detector.reset()
            self.get_logger().warn(
                'odometry stamps jumped back: a new time base (vehicle or simulator restarted); '
                'observer restarted'
            )
        if pairs and self.sync.filled != self._filled:
            self._filled = self.sync.filled
            self.get_logger().info(
                f'{self._filled} odometry samples without their tau_c so far (the controller '
                'dropped them as late) paired with the tau_c in force',
                throttle_duration_sec=self.log_throttle_s,
            )
        for t, parts in pairs:
            x1, x2 = parts['odom']
            tau = parts['wrench']
            age = self.get_clock().now().nanoseconds * 1e-9 - t
            if age > self.stale_timeout_s:
                self.detector.reset()
                out = self.detector.step(math.nan, x1, x2, tau)
                out.t = t
                out.reason = f'stale input ({age:.3f} s old > {self.stale_timeout_s:g} s)'
            else:
                out = self.detector.step(t, x1, x2, tau)
            self.samples += 1
            if not out.valid:
                self.invalid_samples += 1
                if self.invalid_samples == self._invalid_reported + 1:
                    self.diagnostics.force_update()
                self._error(
                    f'invalid input at t = {t:.3f} s ({out.reason}): detection stopped, residual '
                    'NaN'
                )
            elif out.reason.startswith('restarted'):
                self.get_logger().warn(
                    f't = {t:.3f} s: observer {out.reason}',
                    throttle_duration_sec=self.log_throttle_s,
                )
            if out.detected:
                self.detections += 1
            u = parts.get('allocation', NO_THRUST)
            self._pub.publish(out.message().with_sample(x1[2], x2, u).to_values())

    def _residual_diagnostics(self, st: diagnostics.Status) -> None:
        stale = [m.name for m in self._inputs.values() if m.fill(st)]
        invalid = self.invalid_samples - self._invalid_reported
        self._invalid_reported = self.invalid_samples
        detections = self.detections - self._detections_reported
        self._detections_reported = self.detections
        if invalid:
            st.summary(diagnostics.WARN, f'{invalid} invalid samples since the last update')
        elif stale:
            st.summary(diagnostics.WARN, f'no {" or ".join(stale)}')
        else:
            st.summary(diagnostics.OK, 'detecting')
        st.add('samples', self.samples)
        st.add('invalid samples', self.invalid_samples)
        st.add('samples over the threshold since the last update', detections)
        st.add('paired with the tau_c in force', self._filled)
        st.add('c1 (N)', self.detector.c1)
        st.add('c2', self.detector.c2)


def main(args=None) -> int:
    """Console script `detector_node`: spin until interrupted."""
    return run_node(DetectorNode, 'detector_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
