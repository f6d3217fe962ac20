"""
What the three FDD nodes share.

Parameter declaration from config/fdd.yaml, the vehicle model, pairing of messages by stamp, the
AFD record topics and fast Float64MultiArray helpers. Node-side only (imports the middleware
facade).
"""

import math
from pathlib import Path

import numpy as np
from rov_fdd.afd_timing import PAPER, STEADY
from rov_fdd.config import DEFAULT_FDD_FILE, SEQUENTIAL_TESTS
from rov_model.model import DEFAULT_VEHICLE_FILE, ModelParameters, ThrusterParameters, ThrustLimits
from rov_msgs_py import ros
from rov_msgs_py.convert import stamp_to_sec
from rov_msgs_py.node_main import declare_settings, Param

MODES = ('lockstep', 'realtime')
FDD_PARAMETERS = {
    p.name: p
    for p in (
        Param('fdd.rate_hz', 'sample rate of the SMO, LPF and Goertzel, Hz (paper 5.1)'),
        Param(
            'fdd.current_estimate',
            'nominal marine current (V_cx, V_cy) known to the observer, m/s (paper 5.1)',
        ),
        Param('observer.k', 'SMO sliding-surface gains K = diag(k1, k3, k5) of (6)-(7), 1/s'),
        Param('observer.rho', 'bound rho >= ||M^-1 (tau - tau_c)|| of section 3, m/s^2'),
        Param('observer.gamma', 'gamma_i > 0 of Gamma = diag(rho + gamma_i) in (7), m/s^2'),
        Param('lowpass.passband_hz', 'LPF (9) passband edge, Hz (paper 5.1)'),
        Param(
            'lowpass.passband_attenuation_db',
            'LPF (9) maximum passband attenuation, dB (paper 5.1)',
        ),
        Param('lowpass.stopband_hz', 'LPF (9) stopband edge, Hz (paper 5.1)'),
        Param(
            'lowpass.stopband_attenuation_db',
            'LPF (9) minimum stopband attenuation, dB (paper 5.1)',
        ),
        Param('detection.xi_gain', 'Xi = diag(xi_gain) M of (10), dimensionless gains'),
        Param('detection.c1', 'c1 of (10), N (Table 1)', range=(1.0e-3, 1.0e6), read_only=False),
        Param('detection.c2', 'c2 of (10), N/N (Table 1)', range=(1.0e-6, 10.0), read_only=False),
        Param('detection.warmup_s', 'no detection this long after start-up or a restart, s'),
        Param(
            'detection.max_gap_s',
            'a gap between samples longer than this restarts the observer, s',
        ),
        Param(
            'detection.max_gap_periods',
            'a gap over max_gap_s is bridged up to this many periods of the source',
        ),
        Param(
            'detection.hold_s',
            'an unanswered odometry sample is paired with the tau_c in force up to this long, s',
        ),
        Param('afd.amplitude_n', 'a of (11), N (Table 1)'),
        Param('afd.frequency_hz', 'f of (11), Hz (Table 1)'),
        Param('afd.duration_s', 'injection time Delta t, s (paper 5.1)'),
        Param('isolation.window_s', 'DFT window at the end of the injection, s (paper 5.1)'),
        Param('isolation.r_scale', 'R = diag(r_scale) of (15) (Table 1: I3)'),
        Param(
            'isolation.c3',
            'c3 of (15), m/s (amplitude of the velocity sinusoid at f)',
            range=(1.0e-9, 1.0),
            read_only=False,
        ),
        Param(
            'isolation.min_coverage',
            'an isolation window is valid with at least this fraction of its samples',
        ),
        Param(
            'isolation.max_gap_periods',
            'largest gap in an isolation window, in periods 1/f of (11)',
        ),
        Param('isolation.min_samples', 'fewest samples an isolation window needs'),
        Param(
            'identification.thruster_time_constant_s',
            'thruster lag assumed by the identification and the observer input, s',
        ),
        Param(
            'identification.skip_s', 'start of the injection skipped by the identification DFT, s'
        ),
        Param(
            'identification.preroll_s',
            'samples kept before a phase for the identification filter, s',
        ),
        Param('identification.w_min', 'lowest identified health w_i'),
        Param(
            'identification.min_fit',
            'fraction of the fault response the best hypothesis must explain',
        ),
        Param(
            'identification.max_drift',
            'healths of the two window halves differing more than this: the response changed',
        ),
        Param(
            'identification.pair_margin',
            'a two-thruster hypothesis is physical with healths in [-margin, 1 + margin]',
        ),
        Param(
            'identification.consistent_fit',
            'a single-thruster fit this good is taken; below it pairs are fitted',
        ),
        Param(
            'identification.min_response_n', 'smallest force amplitude at f worth identifying, N'
        ),
        Param('supervisor.w_hat_initial', 'diag(W_hat) at start-up'),
        Param('supervisor.settle_s', 'hold after detection before injecting, s'),
        Param('supervisor.identify_hold_s', 'hold after a new W_hat before resuming, s'),
        Param('supervisor.persistence_s', '(10) must hold this long before a detection, s'),
        Param('supervisor.rearm_s', 'residual under the threshold this long re-arms detection, s'),
        Param(
            'supervisor.rearm_delay_s', 're-arming is considered only this long after a release, s'
        ),
        Param(
            'supervisor.rearm_rise_n',
            'rise of the residual excess over its recent minimum that re-arms detection, N',
        ),
        Param(
            'supervisor.rearm_rise_window_s',
            'the rise is taken over the minimum of this long a window after a release, s',
        ),
        Param(
            'supervisor.decision_timeout_s', 'simulation time to wait for an isolation result, s'
        ),
        Param(
            'supervisor.rearm_max_s',
            'detection re-arms at the latest this long after a release, s',
        ),
        Param(
            'supervisor.scheduled_s',
            'a scheduled AFD phase once detection has been armed this long without one, s (0: '
            'off)',
            range=(0.0, 86400.0),
        ),
        Param(
            'supervisor.afd_tries',
            'AFD phases tried before a window without a decision is reported invalid',
            range=(1, 100),
        ),
        Param(
            'sequential.test',
            'the detector: paper = (10) alone; cusum = (10) and the CUSUM beside it (the '
            'supervisor runs it on the residual, the detector pairs the thrust u into it)',
            choices=SEQUENTIAL_TESTS,
        ),
        Param(
            'sequential.kappa', 'CUSUM: half the smallest loss of effectiveness it is built for'
        ),
        Param('sequential.floor_n', 'CUSUM: noise floor of the projection z_i, N'),
        Param('sequential.threshold_ns', 'CUSUM: alarm when max_i C_i exceeds this, N s'),
        Param('sequential.nuisance_s', 'CUSUM: time constant of the model-error nuisance fit, s'),
        Param('sequential.nuisance_max', 'CUSUM: bound on each axis gain D_a of the nuisance fit'),
        Param('sequential.nuisance_spread_n', 'CUSUM: ridge of the nuisance fit, N'),
        Param(
            'sequential.saturation_fraction',
            'CUSUM: C_i does not grow while thruster i is beyond this fraction of its limit',
        ),
        Param('afd_timing.window', 'paper (fixed Delta t) | sequential (stop when decided)'),
        Param('afd_timing.agree_tol', 'sequential: two check points agree on W_hat within this'),
        Param(
            'afd_timing.quiet_ratio',
            'sequential: a disturbance stops with r under this share of c3 (or of min_response_n)',
        ),
        Param('afd_timing.skip_s', 'sequential: check points start this long after t0, s'),
        Param(
            'afd_timing.settle',
            'paper (fixed settle_s) | steady (inject once the vehicle is steady: the velocity '
            'comes with each residual sample)',
            choices=(PAPER, STEADY),
        ),
        Param('afd_timing.min_settle_s', 'steady settle: shortest hold before injecting, s'),
        Param('afd_timing.steady_hold_s', 'steady settle: steady this long before injecting, s'),
        Param('afd_timing.steady_speed_mps', 'steady settle: planar speed at most this, m/s'),
        Param('afd_timing.steady_yaw_rate', 'steady settle: yaw rate at most this, rad/s'),
    )
}
"""The FDD parameters of config/fdd.yaml, each node declares those it uses. Read-only but the
detection thresholds c1, c2 of (10) and the isolation threshold c3 of (15), tunable at run time.
The AFD amplitude and frequency stay read-only: f is shared by the supervisor, the isolator's
Goertzel bin and the identification, and changing a or f on one node mid-run would desynchronise
them (a restart with -p changes both consistently)."""
NODE_PARAMETERS = (
    Param(
        'mode',
        'lockstep: simulation, reliable deep input queues, no sample may be lost; realtime: a '
        'vehicle driver, sensor-data QoS on /rov/odom',
        choices=MODES,
    ),
    Param(
        'vehicle_file',
        "ROS parameter file with vehicle.* and thrusters.*; '' = bundled rov_model vehicle.yaml",
    ),
    Param(
        'stale_timeout_s',
        'input older than this (s, node clock; supervisor: wall s without a residual) is stale',
        range=(0.001, 60.0),
    ),
    Param('log_throttle_s', 'wall s between repeated error messages', range=(0.01, 3600.0)),
    Param(
        'queue_depth',
        'history depth of the inputs of the detector and the supervisor, samples',
        range=(1, 100000),
    ),
    Param(
        'queue_depth_isolator',
        'history depth of the lockstep inputs of the isolator, samples',
        range=(1, 1000000),
    ),
    Param(
        'status_period_s',
        'residual time between periodic /rov/fdd/status messages, s',
        range=(0.01, 3600.0),
    ),
    Param(
        'isolation_timeout_wall_s',
        'wall s to wait for an isolation result before abandoning the phase',
        range=(0.01, 3600.0),
    ),
    Param(
        'w_hat_restore_wall_s',
        "wall s a starting supervisor waits for the controller's W_hat in force",
        range=(0.01, 3600.0),
    ),
    Param(
        'stamp_resync_s',
        's; a stamp this far behind the newest is a new time base (resynchronise)',
        range=(0.001, 3600.0),
    ),
)


SEQUENTIAL_PARAMETERS = (
    'sequential.test',
    'sequential.kappa',
    'sequential.floor_n',
    'sequential.threshold_ns',
    'sequential.nuisance_s',
    'sequential.nuisance_max',
    'sequential.nuisance_spread_n',
    'sequential.saturation_fraction',
    'detection.xi_gain',
    'lowpass.passband_hz',
    'lowpass.passband_attenuation_db',
    'lowpass.stopband_hz',
    'lowpass.stopband_attenuation_db',
    'identification.thruster_time_constant_s',
)
"""What rov_fdd.config.build_sequential_step reads besides fdd.rate_hz and detection.warmup_s:
the supervisor node declares them (rov_fdd/test/test_fdd_sequential_step.py checks that every
`sequential.*` key of fdd.yaml is here)."""


def record_samples(settings) -> int:
    """
    Return the number of samples of the isolator's identification record.

    Return the number of samples of the isolator's identification record
    (rov_fdd.config.build_isolator's ring buffer): ceil((preroll_s + settle_s + duration_s + 1 s)
    rate) + 1; the supervisor's ring holds as many.
    """
    span = (
        settings.identification_preroll_s
        + settings.supervisor_settle_s
        + settings.afd_duration_s
        + 1.0
    )
    return int(math.ceil(span * settings.fdd_rate_hz)) + 1


def declare_parameters(node, names, class_name: str):
    """
    Declare the FDD parameters `names` (defaults from the bundled fdd.yaml) and the node ones.

    Return the typed settings (rov_msgs_py.node_main.declare_settings).
    """
    table = [FDD_PARAMETERS[name] for name in names] + list(NODE_PARAMETERS)
    return declare_settings(node, table, DEFAULT_FDD_FILE, class_name)


def input_qos(mode: str, depth: int, sensor: bool = False):
    """
    Return the QoS of an input topic.

    Keep last `depth` samples, volatile. lockstep: reliable, so a node that falls behind (the
    isolator is not in the lockstep chain) loses nothing. realtime: the same depth, best effort
    for /rov/odom (`sensor`: matches a best-effort driver), reliable otherwise. The detector and
    the supervisor work on every sample's stamp, and a sample taken late is still a valid one
    for them (unlike for the controller, qos.ODOM_LATEST_QOS): a busy host that delays them by
    less than `depth` samples makes them late, never blind (a lost sample is a gap, and a gap
    over detection.max_gap_s restarts the observer and its warm-up).
    """
    return ros.QoSProfile(
        history=ros.HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=(
            ros.ReliabilityPolicy.BEST_EFFORT
            if sensor and mode != 'lockstep'
            else ros.ReliabilityPolicy.RELIABLE
        ),
        durability=ros.DurabilityPolicy.VOLATILE,
    )


def vehicle_model(vehicle_file: str) -> tuple[ModelParameters, ThrusterParameters]:
    """Return the vehicle model of `vehicle_file` ('' = the bundled vehicle.yaml)."""
    path = Path(vehicle_file) if vehicle_file else DEFAULT_VEHICLE_FILE
    return ModelParameters.from_yaml(path), ThrusterParameters.from_yaml(path)


def stamp_key(t: float) -> int:
    """Integer nanoseconds of a stamp in seconds: the pairing key (integer ns on the wire)."""
    return int(round(t * 1e9))


PAIR_TOLERANCE_NS = 1000
"""Keys of one sample in two AFD records may differ by this much (ns). The records carry stamps
as float64 seconds, and on a vehicle's wall clock (~1.8e9 s) float64 seconds are 2^-22 s = 238 ns
apart: the controller's and the supervisor's rows of one odometry sample, converted on two paths,
came one such step apart on ArduSub SITL (1798193538.0579934 and ...37), and were dropped as
unpaired. Derivation: 4 steps of 238 ns, and 1/1000 of the 1 ms period of a 1 kHz source, so two
samples never pair."""


class StampSync:
    """
    Pairs the messages of several topics by stamp; emits each complete set once, in stamp order.

    A set older than the newest complete one can never be emitted any more (time order): it is
    dropped and counted in `dropped`, unless all it lacks are `held` streams whose last value is
    at most `hold_s` older than it. Such a set is emitted with those values (a zero-order hold,
    counted in `filled`): a real-time controller that dropped a late sample answered nothing for
    its stamp, and its thrusters kept the last command. A set more than `resync_s` older is a new
    time base (a restarted vehicle or simulator): the pending sets are cleared and pairing starts
    again from it (`resyncs`).
    """

    def __init__(
        self,
        names,
        max_pending: int = 400,
        resync_s: float = math.inf,
        held=(),
        hold_s: float = 0.0,
    ) -> None:
        self.names = tuple(names)
        self.held = tuple(held)
        if not set(self.held) < set(self.names):
            raise ValueError(f'held streams {self.held} must be some of {self.names}')
        self.max_pending = int(max_pending)
        self.resync_ns = resync_s * 1e9
        self.hold_ns = hold_s * 1e9
        self._pending: dict[int, dict] = {}
        self._last: int | None = None
        self._last_held: dict[str, tuple[int, object]] = {}
        self.dropped = 0
        self.filled = 0
        self.resyncs = 0

    def add(self, name: str, t: float, value) -> list[tuple[float, dict]]:
        key = stamp_key(t)
        if self._last is not None and key <= self._last:
            if self._last - key <= self.resync_ns:
                self.dropped += 1
                return []
            self.resyncs += 1
            self._last = None
            self._pending.clear()
            self._last_held.clear()
        entry = self._pending.setdefault(key, {})
        entry[name] = value
        if len(entry) < len(self.names):
            if len(self._pending) > self.max_pending:
                oldest = min(self._pending)
                self._keep_held(oldest, self._pending.pop(oldest))
                self.dropped += 1
            return []
        out = []
        for k in sorted(self._pending):
            if k > key:
                break
            e = self._pending.pop(k)
            self._keep_held(k, e)  # before the fill: a held value keeps the stamp it came with
            if k < key and not self._fill(k, e):
                self.dropped += 1
                continue
            out.append((k * 1e-9, e))
        self._last = key
        return out

    def _fill(self, key: int, entry: dict) -> bool:
        """Complete `entry` from the held streams' last values if they are recent; True if so."""
        missing = [n for n in self.names if n not in entry]
        if not all(n in self.held for n in missing):
            return False
        last = [self._last_held[n] for n in missing if n in self._last_held]
        if len(last) < len(missing) or any(key - h[0] > self.hold_ns for h in last):
            return False
        for n, h in zip(missing, last):
            entry[n] = h[1]
        self.filled += 1
        return True

    def _keep_held(self, key: int, entry: dict) -> None:
        for n in self.held:
            if n in entry:
                self._last_held[n] = (key, entry[n])


def applied_thrust(u_c, u_aux, limits: ThrustLimits) -> tuple[float, float, float, float]:
    """
    Return u = u_c + u_aux clipped to the thrust limits, N: what the controller commanded.

    From the controller's allocation or AFD record (rov_control.core: the same sum and clip).
    """
    (a0, a1, a2, a3), (b0, b1, b2, b3) = limits.lower, limits.upper
    u = [float(c) + float(x) for c, x in zip(u_c, u_aux)]
    return (
        min(max(u[0], a0), b0),
        min(max(u[1], a1), b1),
        min(max(u[2], a2), b2),
        min(max(u[3], a3), b3),
    )


def read_wrench(msg):
    """/rov/wrench/cmd -> (stamp s, tau_c = [T_x, T_y, M_z]); raises ValueError if unreadable."""
    try:
        t = stamp_to_sec(msg.header.stamp)
        tau = np.array([msg.wrench.force.x, msg.wrench.force.y, msg.wrench.torque.z], dtype=float)
    except (AttributeError, TypeError, ValueError) as exc:
        raise ValueError(f'unreadable wrench ({exc})') from None
    return t, tau
