"""
Simulation scenarios: initial state, marine current, faults W(t) and disturbances d(t).

A scenario is a plain YAML document (not a ROS parameter file) validated strictly: an
unknown key or a bad value raises `ScenarioError` naming the file, the key and the
expected form. Bundled scenarios live in `rov_scenario/scenarios/<name>.yaml`;
`load_scenario('paper')` loads one by name, `load_scenario('some/file.yaml')` by path.

Document (times in s, forces in N / N m, velocities in m/s, angles in rad)::

    name: paper                       # required, string
    description: ...                  # optional, string
    duration_s: 150.0                 # required, > 0
    initial_state: {x1: [x, y, psi], x2: [x_dot, y_dot, psi_dot]}   # required, world frame
    current:                          # optional (default: no current at all)
      nominal: [vx, vy]               # the estimate V_hat_c of (2) for the controller only
                                      # (its current_estimate.*; the observer takes fdd.yaml's
                                      # fdd.current_estimate)
      actual: [vx, vy]                # optional true baseline current (default: = nominal)
      changes:                        # optional unmeasured changes (C1), held on [t_start, t_end)
        - {t_start: 30.0, t_end: 60.0, value: [0.3, 0.1]}
    faults:                           # optional, health w_i of W in (3), thrusters 1..4 of Fig. 2
      - {thruster: 3, t: 70.0, kind: abrupt, w: 0.7}     # LOE, w in (0, 1] from sample t on
      - {thruster: 1, t: 20.0, kind: ramp, t_end: 40.0, w: 0.5}   # incipient: linear to w
      - {thruster: 4, t: 90.0, kind: failure}            # w = 0 from t on
      - {thruster: 2, t: 60.0, kind: abrupt, w: 0.5, sitl: emulate}   # optional sitl: how
        # ArduSub SITL gets it (rov_driver.sitl_events): engine_fail (w = 0: SIM_ENGINE_FAIL +
        # SIM_ENGINE_MUL = 0), emulate (the fault emulator scales the command), engine_mul
        # (SITL's own partial MUL = w, which also shifts the neutral: outside the paper's model)
    disturbances:                     # optional, additive world-frame force d of (3)
      - {kind: impulse, t_start: 40.0, duration: 0.5, force: [Tx, Ty, Mz]}   # optional
        # sitl: shove (impulse only): on ArduSub SITL SIM_SHOVE_X/Y + SIM_TWIST_Z for duration
      - {kind: step, t_start: 40.0, t_end: 60.0, force: [Tx, Ty, Mz]}   # t_end optional (forever)
      - {kind: sinusoid, t_start: 0.0, t_end: 100.0, force: [Tx, Ty, Mz], frequency_hz: 0.05,
         phase_rad: 0.0}                                  # force is the amplitude; phase optional
    noise: true                       # optional: true / false / {scale: s >= 0}; default true
    reference: {...}                  # optional: the controller's reference, keys by type
                                      # (_REFERENCE_KEYS): ellipse (controller.yaml's keys, scale,
                                      # from_current_pose), station_keeping, waypoints (waypoints
                                      # or waypoints_file, turn_rate), topic (topic, speed,
                                      # turn_rate: a mission layer's PoseStamped setpoints)
    timing:                           # optional: timing faults (rov_sim.sensor_link); default none
      odometry:                       # the link carrying the measurements to controller and FDD
        dropout_rate: 0.2             # in [0, 1): each sample lost with this probability
        burst_rate_hz: 0.5            # >= 0: loss bursts start at this rate (Poisson in time)
        burst_length_s: 0.05          # > 0 with bursts: a burst loses every sample for this long
        latency_s: 0.0                # >= 0: every delivered sample arrives this late
        jitter_s: 0.002               # >= 0: plus a delay uniform in [0, jitter_s]
        reorder_rate: 0.01            # in [0, 1): a sample held back by reorder_delay_s
        reorder_delay_s: 0.012        # > 0 with reordering
        gaps:                         # scheduled outages: every sample in [t, t + length_s) lost
          - {t: 20.0, length_s: 0.2}
        stalls:                       # scheduled stalls: the samples of [t, t + length_s) held and
          - {t: 0.0, length_s: 0.8}   #   delivered together at t + length_s (a start-up backlog)
      controller:                     # a slow controller: late commands
        command_delay_s: 0.01         # >= 0: each command reaches the thrusters this late
        command_jitter_s: 0.002       # >= 0: plus a delay uniform in [0, command_jitter_s]

Every time-varying input is sampled at the integration sample t_k and held over
[t_k, t_k + dt) (zero-order hold, like the commanded thrust), so an event at time t
takes effect at the first sample t_k >= t (within a 1e-9 s tolerance) exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any

from rov_model.model import MarineCurrent
import yaml

SCENARIO_DIR = Path(__file__).with_name('scenarios')

TIME_EPS = 1e-9
"""
s; tolerance so that an event at 70.0 s switches on at the sample computed as 14000 * (1/200).
"""

FAULT_KINDS = ('abrupt', 'ramp', 'failure')
DISTURBANCE_KINDS = ('impulse', 'step', 'sinusoid')
SITL_FAULT_METHODS = ('engine_fail', 'emulate', 'engine_mul')
"""How a fault is applied on ArduSub SITL (`sitl:` of a fault; rov_driver.sitl_events)."""
SITL_DISTURBANCE_METHODS = ('shove',)


class ScenarioError(ValueError):
    """A scenario file that is missing, malformed or has an unknown key or a bad value."""


@dataclass(frozen=True)
class CurrentChange:
    """The true current is `value` on [t_start, t_end) (condition C1 of the paper)."""

    t_start: float
    t_end: float
    value: MarineCurrent


@dataclass(frozen=True)
class Fault:
    """A change of one thruster's health w_i (3): abrupt LOE, linear ramp or failure."""

    thruster: int
    t: float
    kind: str
    w: float
    t_end: float | None = None
    sitl: str = ''


@dataclass(frozen=True)
class Disturbance:
    """
    An additive world-frame force d (3).

    Rectangular impulse, step, or sinusoid of amplitude `force`.
    """

    kind: str
    t_start: float
    t_end: float
    force: tuple[float, float, float]
    frequency_hz: float = 0.0
    phase_rad: float = 0.0
    sitl: str = ''


@dataclass(frozen=True)
class OdometryTiming:
    """Faults of the odometry link (scenario key timing.odometry; sensor_link.SensorLink)."""

    dropout_rate: float = 0.0
    burst_rate_hz: float = 0.0
    burst_length_s: float = 0.0
    latency_s: float = 0.0
    jitter_s: float = 0.0
    reorder_rate: float = 0.0
    reorder_delay_s: float = 0.0
    gaps: tuple[tuple[float, float], ...] = ()
    """(t, t_end) s: every sample measured in [t, t_end) is lost (a sensor or link outage)."""
    stalls: tuple[tuple[float, float], ...] = ()
    """(t, t_end) s: the samples measured in [t, t_end) arrive together at t_end (a backlog)."""

    @property
    def perfect(self) -> bool:
        """Every sample delivered at once and in order."""
        return (
            self.dropout_rate == 0.0
            and self.burst_rate_hz == 0.0
            and self.latency_s == 0.0
            and self.jitter_s == 0.0
            and self.reorder_rate == 0.0
            and not self.gaps
            and not self.stalls
        )


@dataclass(frozen=True)
class ControllerTiming:
    """A slow controller (scenario key timing.controller; rov_sim.sensor_link.CommandLink)."""

    command_delay_s: float = 0.0
    command_jitter_s: float = 0.0

    @property
    def perfect(self) -> bool:
        return self.command_delay_s == 0.0 and self.command_jitter_s == 0.0


@dataclass(frozen=True)
class Timing:
    """The timing faults of a scenario; all zero (the default) is the ideal lockstep loop."""

    odometry: OdometryTiming = OdometryTiming()
    controller: ControllerTiming = ControllerTiming()


@dataclass(frozen=True)
class Scenario:
    """A validated scenario; see the module docstring for the file format."""

    name: str
    duration_s: float
    initial_x1: tuple[float, float, float]
    initial_x2: tuple[float, float, float]
    nominal_current: MarineCurrent
    actual_current: MarineCurrent
    current_changes: tuple[CurrentChange, ...] = ()
    faults: tuple[Fault, ...] = ()
    disturbances: tuple[Disturbance, ...] = ()
    noise_scale: float = 1.0
    reference: dict[str, Any] = field(default_factory=dict)
    description: str = ''
    source: str = '<dict>'
    timing: Timing = Timing()

    def current_at(self, t: float) -> MarineCurrent:
        """Return the true marine current at sample time t (the last matching change wins)."""
        current = self.actual_current
        for change in self.current_changes:
            if change.t_start - TIME_EPS <= t < change.t_end - TIME_EPS:
                current = change.value
        return current

    def health_at(self, t: float) -> tuple[float, float, float, float]:
        """diag(W) of (3) at sample time t: 1 = healthy, (0, 1) = LOE, 0 = failed."""
        w = [1.0, 1.0, 1.0, 1.0]
        for fault in self.faults:
            i = fault.thruster - 1
            if t < fault.t - TIME_EPS:
                continue
            if fault.kind == 'ramp' and t < fault.t_end - TIME_EPS:
                w[i] = w[i] + (fault.w - w[i]) * (t - fault.t) / (fault.t_end - fault.t)
            else:
                w[i] = fault.w
        return w[0], w[1], w[2], w[3]

    def disturbance_at(self, t: float) -> tuple[float, float, float]:
        """Return the world-frame force d of (3) at sample time t: (T_x N, T_y N, M_z N m)."""
        dx = dy = dm = 0.0
        for dist in self.disturbances:
            if not (dist.t_start - TIME_EPS <= t < dist.t_end - TIME_EPS):
                continue
            gain = 1.0
            if dist.kind == 'sinusoid':
                gain = math.sin(
                    2.0 * math.pi * dist.frequency_hz * (t - dist.t_start) + dist.phase_rad
                )
            dx += gain * dist.force[0]
            dy += gain * dist.force[1]
            dm += gain * dist.force[2]
        return dx, dy, dm

    def breakpoints(self) -> list[float]:
        """Return the times at which a piecewise-constant input may change (sorted)."""
        times = {0.0}
        for c in self.current_changes:
            times.update((c.t_start, c.t_end))
        for f in self.faults:
            times.add(f.t)
            if f.t_end is not None:
                times.add(f.t_end)
        for d in self.disturbances:
            times.update((d.t_start, d.t_end))
        return sorted(t for t in times if math.isfinite(t))

    def varying_intervals(self) -> list[tuple[float, float]]:
        """Intervals over which an input changes continuously (ramps, sinusoids)."""
        spans = [(f.t, f.t_end) for f in self.faults if f.kind == 'ramp']
        spans += [(d.t_start, d.t_end) for d in self.disturbances if d.kind == 'sinusoid']
        return spans


# ---------------------------------------------------------------- validation helpers


class _Checker:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str, got: Any) -> ScenarioError:
        return ScenarioError(
            f"scenario {self.source}: key '{key}': expected {expected}, got {got!r}"
        )

    def mapping(
        self, value: Any, key: str, required: set[str], optional: set[str]
    ) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key or '<document>', 'a mapping', value)
        for k in value:
            if k not in required and k not in optional:
                allowed = ', '.join(sorted(required | optional))
                raise ScenarioError(
                    f"scenario {self.source}: unknown key '{_join(key, str(k))}' "
                    f'(allowed here: {allowed})'
                )
        for k in sorted(required):
            if k not in value:
                raise ScenarioError(
                    f"scenario {self.source}: missing required key '{_join(key, k)}'"
                )
        return value

    def number(
        self,
        value: Any,
        key: str,
        lo: float = -math.inf,
        hi: float = math.inf,
        lo_open: bool = False,
        what: str = 'a finite number',
    ) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise self.fail(key, what, value)
        v = float(value)
        if v < lo or v > hi or (lo_open and v == lo):
            raise self.fail(key, what, value)
        return v

    def vector(self, value: Any, key: str, n: int, what: str) -> tuple[float, ...]:
        if not isinstance(value, (list, tuple)) or len(value) != n:
            raise self.fail(key, f'a list of {n} finite numbers {what}', value)
        return tuple(
            self.number(v, f'{key}[{i}]', what=f'a finite number ({what})')
            for i, v in enumerate(value)
        )

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(key, 'a non-empty string', value)
        return value

    def choice(self, value: Any, key: str, choices: tuple[str, ...]) -> str:
        if value not in choices:
            raise self.fail(key, 'one of ' + ' | '.join(choices), value)
        return value


def _join(prefix: str, key: str) -> str:
    return f'{prefix}.{key}' if prefix else key


def _current(
    chk: _Checker, doc: Any
) -> tuple[MarineCurrent, MarineCurrent, tuple[CurrentChange, ...]]:
    if doc is None:
        zero = MarineCurrent(0.0, 0.0)
        return zero, zero, ()
    doc = chk.mapping(doc, 'current', {'nominal'}, {'actual', 'changes'})
    nominal = MarineCurrent(*chk.vector(doc['nominal'], 'current.nominal', 2, '[vx, vy] m/s'))
    actual = nominal
    if 'actual' in doc:
        actual = MarineCurrent(*chk.vector(doc['actual'], 'current.actual', 2, '[vx, vy] m/s'))
    changes_doc = doc.get('changes', [])
    if not isinstance(changes_doc, list):
        raise chk.fail('current.changes', 'a list of {t_start, t_end, value}', changes_doc)
    changes = []
    for i, item in enumerate(changes_doc):
        key = f'current.changes[{i}]'
        item = chk.mapping(item, key, {'t_start', 't_end', 'value'}, set())
        t0 = chk.number(item['t_start'], key + '.t_start', lo=0.0, what='a time >= 0 s')
        t1 = chk.number(
            item['t_end'], key + '.t_end', lo=t0, lo_open=True, what=f'a time > t_start ({t0} s)'
        )
        value = MarineCurrent(*chk.vector(item['value'], key + '.value', 2, '[vx, vy] m/s'))
        changes.append(CurrentChange(t0, t1, value))
    return nominal, actual, tuple(changes)


def _faults(chk: _Checker, doc: Any) -> tuple[Fault, ...]:
    if doc is None:
        return ()
    if not isinstance(doc, list):
        raise chk.fail('faults', 'a list of {thruster, t, kind, w[, t_end]}', doc)
    faults = []
    for i, item in enumerate(doc):
        key = f'faults[{i}]'
        if not isinstance(item, dict):
            raise chk.fail(key, 'a mapping {thruster, t, kind, w[, t_end]}', item)
        kind = chk.choice(item.get('kind'), key + '.kind', FAULT_KINDS)
        required = {'thruster', 't', 'kind'} | ({'w'} if kind != 'failure' else set())
        required |= {'t_end'} if kind == 'ramp' else set()
        optional = ({'w'} if kind == 'failure' else set()) | {'sitl'}
        chk.mapping(item, key, required, optional)
        thruster = item['thruster']
        if (
            isinstance(thruster, bool)
            or not isinstance(thruster, int)
            or thruster not in (1, 2, 3, 4)
        ):
            raise chk.fail(key + '.thruster', 'an integer 1..4 (Fig. 2 numbering)', thruster)
        t = chk.number(item['t'], key + '.t', lo=0.0, what='a time >= 0 s')
        t_end = None
        if kind == 'failure':
            w = chk.number(
                item.get('w', 0.0), key + '.w', lo=0.0, hi=0.0, what='0 (a failure has w = 0)'
            )
        else:
            w = chk.number(
                item['w'],
                key + '.w',
                lo=0.0,
                hi=1.0,
                lo_open=True,
                what='a health in (0, 1] (use kind: failure for w = 0)',
            )
        if kind == 'ramp':
            t_end = chk.number(
                item['t_end'], key + '.t_end', lo=t, lo_open=True, what=f'a time > t ({t} s)'
            )
        sitl = _sitl_fault(chk, item, key, kind, w)
        faults.append(Fault(int(thruster), t, kind, w, t_end, sitl))
    faults.sort(key=lambda f: f.t)
    for a in faults:
        for b in faults:
            if (
                a is not b
                and a.thruster == b.thruster
                and a.kind == 'ramp'
                and a.t < b.t < a.t_end
            ):
                raise ScenarioError(
                    f"scenario {chk.source}: key 'faults': thruster {a.thruster} has an event at "
                    f'{b.t} s inside its ramp [{a.t}, {a.t_end}] s; expected non-overlapping '
                    'events'
                )
    return tuple(faults)


def _sitl_fault(chk: _Checker, item: dict, key: str, kind: str, w: float) -> str:
    """Return the fault's `sitl` method ('' if none), checked against its kind and w."""
    if 'sitl' not in item:
        return ''
    sitl = chk.choice(item['sitl'], key + '.sitl', SITL_FAULT_METHODS)
    if sitl == 'engine_fail' and kind != 'failure':
        raise chk.fail(
            key + '.sitl', 'emulate or engine_mul for a partial fault (engine_fail is w = 0)', sitl
        )
    if sitl != 'engine_fail' and kind == 'failure':
        raise chk.fail(key + '.sitl', 'engine_fail for a failure (w = 0)', sitl)
    if sitl == 'engine_mul' and (kind != 'abrupt' or not w < 1.0):
        raise chk.fail(
            key + '.sitl', 'emulate (engine_mul is an abrupt fault with w < 1)', sitl
        )
    return sitl


def _disturbances(chk: _Checker, doc: Any) -> tuple[Disturbance, ...]:
    if doc is None:
        return ()
    if not isinstance(doc, list):
        raise chk.fail('disturbances', 'a list of {kind, t_start, ..., force}', doc)
    out = []
    for i, item in enumerate(doc):
        key = f'disturbances[{i}]'
        if not isinstance(item, dict):
            raise chk.fail(key, 'a mapping {kind, t_start, ..., force}', item)
        kind = chk.choice(item.get('kind'), key + '.kind', DISTURBANCE_KINDS)
        if kind == 'impulse':
            chk.mapping(item, key, {'kind', 't_start', 'duration', 'force'}, {'sitl'})
        elif kind == 'step':
            chk.mapping(item, key, {'kind', 't_start', 'force'}, {'t_end'})
        else:
            chk.mapping(
                item, key, {'kind', 't_start', 't_end', 'force', 'frequency_hz'}, {'phase_rad'}
            )
        t0 = chk.number(item['t_start'], key + '.t_start', lo=0.0, what='a time >= 0 s')
        force = chk.vector(
            item['force'], key + '.force', 3, '[Tx N, Ty N, Mz N m] in the world frame'
        )
        freq = phase = 0.0
        if kind == 'impulse':
            t1 = t0 + chk.number(
                item['duration'], key + '.duration', lo=0.0, lo_open=True, what='a duration > 0 s'
            )
        elif kind == 'step':
            t1 = math.inf
            if 't_end' in item:
                t1 = chk.number(
                    item['t_end'],
                    key + '.t_end',
                    lo=t0,
                    lo_open=True,
                    what=f'a time > t_start ({t0} s)',
                )
        else:
            t1 = chk.number(
                item['t_end'],
                key + '.t_end',
                lo=t0,
                lo_open=True,
                what=f'a time > t_start ({t0} s)',
            )
            freq = chk.number(
                item['frequency_hz'],
                key + '.frequency_hz',
                lo=0.0,
                lo_open=True,
                what='a frequency > 0 Hz',
            )
            phase = chk.number(
                item.get('phase_rad', 0.0), key + '.phase_rad', what='a phase in rad'
            )
        sitl = ''
        if 'sitl' in item:
            sitl = chk.choice(item['sitl'], key + '.sitl', SITL_DISTURBANCE_METHODS)
        out.append(Disturbance(kind, t0, t1, force, freq, phase, sitl))
    return tuple(out)


def _noise(chk: _Checker, doc: Any) -> float:
    if doc is None or doc is True:
        return 1.0
    if doc is False:
        return 0.0
    if isinstance(doc, dict):
        chk.mapping(doc, 'noise', {'scale'}, set())
        return chk.number(doc['scale'], 'noise.scale', lo=0.0, what='a scale factor >= 0')
    raise chk.fail('noise', 'true | false | {scale: s >= 0}', doc)


def _spans(chk: _Checker, doc: Any, key: str) -> tuple[tuple[float, float], ...]:
    """Return the (t, t_end) of a list of {t, length_s} (t >= 0 s, length_s > 0 s), sorted."""
    if not isinstance(doc, list):
        raise chk.fail(key, 'a list of {t, length_s}', doc)
    spans = []
    for i, item in enumerate(doc):
        item = chk.mapping(item, f'{key}[{i}]', {'t', 'length_s'}, set())
        t = chk.number(item['t'], f'{key}[{i}].t', lo=0.0, what='a time >= 0 s')
        length = chk.number(
            item['length_s'], f'{key}[{i}].length_s', lo=0.0, lo_open=True, what='a duration > 0 s'
        )
        spans.append((t, t + length))
    return tuple(sorted(spans))


def _timing(chk: _Checker, doc: Any) -> Timing:
    if doc is None:
        return Timing()
    doc = chk.mapping(doc, 'timing', set(), {'odometry', 'controller'})
    odo_doc = chk.mapping(
        doc.get('odometry', {}),
        'timing.odometry',
        set(),
        {
            'dropout_rate',
            'burst_rate_hz',
            'burst_length_s',
            'latency_s',
            'jitter_s',
            'reorder_rate',
            'reorder_delay_s',
            'gaps',
            'stalls',
        },
    )

    def value(
        d: dict,
        group: str,
        name: str,
        hi: float = math.inf,
        hi_open: bool = False,
        what: str = 'a value >= 0',
    ) -> float:
        v = chk.number(d.get(name, 0.0), f'timing.{group}.{name}', lo=0.0, hi=hi, what=what)
        if hi_open and v == hi:
            raise chk.fail(f'timing.{group}.{name}', what, d.get(name))
        return v

    rate = 'a probability in [0, 1)'
    odo = OdometryTiming(
        dropout_rate=value(odo_doc, 'odometry', 'dropout_rate', 1.0, True, rate),
        burst_rate_hz=value(odo_doc, 'odometry', 'burst_rate_hz', what='a rate >= 0 Hz'),
        burst_length_s=value(odo_doc, 'odometry', 'burst_length_s', what='a duration >= 0 s'),
        latency_s=value(odo_doc, 'odometry', 'latency_s', what='a delay >= 0 s'),
        jitter_s=value(odo_doc, 'odometry', 'jitter_s', what='a delay >= 0 s'),
        reorder_rate=value(odo_doc, 'odometry', 'reorder_rate', 1.0, True, rate),
        reorder_delay_s=value(odo_doc, 'odometry', 'reorder_delay_s', what='a delay >= 0 s'),
        gaps=_spans(chk, odo_doc.get('gaps', []), 'timing.odometry.gaps'),
        stalls=_spans(chk, odo_doc.get('stalls', []), 'timing.odometry.stalls'),
    )
    if (odo.burst_rate_hz > 0.0) != (odo.burst_length_s > 0.0):
        raise ScenarioError(
            f"scenario {chk.source}: keys 'timing.odometry.burst_rate_hz' and 'burst_length_s': "
            f'expected both > 0 (bursts) or both 0, got {odo.burst_rate_hz} and '
            f'{odo.burst_length_s}'
        )
    if (odo.reorder_rate > 0.0) != (odo.reorder_delay_s > 0.0):
        raise ScenarioError(
            f"scenario {chk.source}: keys 'timing.odometry.reorder_rate' and 'reorder_delay_s': "
            f'expected both > 0 (reordering) or both 0, got {odo.reorder_rate} and '
            f'{odo.reorder_delay_s}'
        )
    ctl_doc = chk.mapping(
        doc.get('controller', {}),
        'timing.controller',
        set(),
        {'command_delay_s', 'command_jitter_s'},
    )
    ctl = ControllerTiming(
        command_delay_s=value(ctl_doc, 'controller', 'command_delay_s', what='a delay >= 0 s'),
        command_jitter_s=value(ctl_doc, 'controller', 'command_jitter_s', what='a delay >= 0 s'),
    )
    return Timing(odo, ctl)


_REFERENCE_KEYS = {
    'ellipse': {
        'center_x',
        'center_y',
        'semi_axis_x',
        'semi_axis_y',
        'period_s',
        'heading',
        'heading_rad',
        'ramp_s',
        'scale',
        'from_current_pose',
    },
    'station_keeping': set(),
    'waypoints': {'waypoints', 'waypoints_file', 'turn_rate'},
    'topic': {'topic', 'path_topic', 'speed', 'turn_rate'},
}
"""Keys of the controller's reference types (rov_control.reference.make_reference) besides type."""
_POSITIVE = {'semi_axis_x', 'semi_axis_y', 'period_s', 'scale', 'turn_rate', 'speed'}


def _waypoint_rows(chk: _Checker, value: Any) -> list[float]:
    """Waypoints as rows (x, y, psi, speed) or mappings, flattened; psi null -> NaN (along)."""
    if not isinstance(value, list) or not value:
        raise chk.fail('reference.waypoints', 'a non-empty list of (x, y, psi, speed)', value)
    flat: list[float] = []
    for k, row in enumerate(value):
        key = f'reference.waypoints[{k}]'
        if isinstance(row, dict):
            chk.mapping(row, key, {'x', 'y', 'speed'}, {'psi'})
            row = [row['x'], row['y'], row.get('psi'), row['speed']]
        if not isinstance(row, list) or len(row) != 4:
            raise chk.fail(key, '[x m, y m, psi rad or null (along the leg), speed m/s]', row)
        x, y = chk.number(row[0], f'{key}.x'), chk.number(row[1], f'{key}.y')
        psi = math.nan if row[2] is None else chk.number(row[2], f'{key}.psi')
        speed = chk.number(row[3], f'{key}.speed', lo=0.0, lo_open=True, what='a speed > 0 m/s')
        flat.extend((x, y, psi, speed))
    return flat


def _reference(chk: _Checker, doc: Any) -> dict[str, Any]:
    """
    Validate the `reference` block against its type's keys (_REFERENCE_KEYS).

    Keys left out keep controller.yaml's values (type too: ellipse). waypoints are returned flat
    (the controller's double-array parameter) and waypoints_file as an absolute path, relative
    ones taken from the scenario file's directory.
    """
    if not isinstance(doc, dict):
        raise chk.fail('reference', "a mapping (the controller's reference parameters)", doc)
    kind = doc.get('type', 'ellipse')
    if kind not in _REFERENCE_KEYS:
        raise chk.fail('reference.type', f'one of {sorted(_REFERENCE_KEYS)}', kind)
    chk.mapping(doc, 'reference', set(), {'type'} | _REFERENCE_KEYS[kind])
    out: dict[str, Any] = dict(doc)
    for key, value in doc.items():
        if key in _POSITIVE:
            chk.number(value, f'reference.{key}', lo=0.0, lo_open=True, what='a number > 0')
        elif key in ('center_x', 'center_y', 'heading_rad'):
            chk.number(value, f'reference.{key}')
        elif key == 'ramp_s':
            chk.number(value, 'reference.ramp_s', lo=0.0, what='a duration >= 0 s')
        elif key == 'heading' and value not in ('tangent', 'fixed'):
            raise chk.fail('reference.heading', "'tangent' or 'fixed'", value)
        elif key == 'from_current_pose' and not isinstance(value, bool):
            raise chk.fail('reference.from_current_pose', 'true or false', value)
        elif key in ('topic', 'path_topic') and not (
            isinstance(value, str) and value.startswith('/')
        ):
            raise chk.fail(f'reference.{key}', "an absolute topic name ('/...')", value)
    if kind == 'waypoints':
        if ('waypoints' in doc) == ('waypoints_file' in doc):
            raise ScenarioError(
                f"scenario {chk.source}: reference type waypoints needs exactly one of "
                "'waypoints' (a list) and 'waypoints_file' (a path)"
            )
        if 'waypoints' in doc:
            out['waypoints'] = _waypoint_rows(chk, doc['waypoints'])
        else:
            path = Path(chk.string(doc['waypoints_file'], 'reference.waypoints_file'))
            source = Path(chk.source)
            if not path.is_absolute() and source.is_file():
                path = source.parent / path
            if not path.is_file():
                raise chk.fail('reference.waypoints_file', 'a readable file', str(path))
            out['waypoints_file'] = str(path.resolve())
    return out


def scenario_from_dict(doc: Any, source: str = '<dict>') -> Scenario:
    """Validate a parsed scenario document; raise ScenarioError on an unknown key or bad value."""
    chk = _Checker(source)
    chk.mapping(
        doc,
        '',
        {'name', 'duration_s', 'initial_state'},
        {'description', 'current', 'faults', 'disturbances', 'noise', 'reference', 'timing'},
    )
    name = chk.string(doc['name'], 'name')
    description = doc.get('description', '')
    if not isinstance(description, str):
        raise chk.fail('description', 'a string', description)
    duration = chk.number(
        doc['duration_s'], 'duration_s', lo=0.0, lo_open=True, what='a duration > 0 s'
    )
    init = chk.mapping(doc['initial_state'], 'initial_state', {'x1', 'x2'}, set())
    x1 = chk.vector(init['x1'], 'initial_state.x1', 3, '[x m, y m, psi rad]')
    x2 = chk.vector(init['x2'], 'initial_state.x2', 3, '[x_dot m/s, y_dot m/s, psi_dot rad/s]')
    nominal, actual, changes = _current(chk, doc.get('current'))
    reference = _reference(chk, doc.get('reference', {}))
    return Scenario(
        name=name,
        duration_s=duration,
        initial_x1=x1,
        initial_x2=x2,
        nominal_current=nominal,
        actual_current=actual,
        current_changes=changes,
        faults=_faults(chk, doc.get('faults')),
        disturbances=_disturbances(chk, doc.get('disturbances')),
        noise_scale=_noise(chk, doc.get('noise')),
        reference=dict(reference),
        description=description,
        source=source,
        timing=_timing(chk, doc.get('timing')),
    )


def bundled_scenarios() -> list[str]:
    """Names of the scenarios shipped in rov_scenario/scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob('*.yaml'))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a bundled scenario by name ('paper', 'nominal', ...) or a scenario YAML by path."""
    text_name = str(name_or_path)
    if not text_name:
        raise ScenarioError(
            'scenario: expected a bundled name ('
            + ', '.join(bundled_scenarios())
            + ") or a YAML path, got ''"
        )
    path = Path(text_name)
    if not (text_name.endswith(('.yaml', '.yml')) or path.parent != Path('.')):
        bundled = SCENARIO_DIR / f'{text_name}.yaml'
        if not bundled.is_file():
            raise ScenarioError(
                f"scenario '{text_name}': no such bundled scenario; expected one of "
                + ', '.join(bundled_scenarios())
                + ' or a path to a YAML file'
            )
        path = bundled
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f'scenario {path}: cannot read file: {exc.strerror}') from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f'scenario {path}: malformed YAML: {exc}') from None
    return scenario_from_dict(doc, str(path))
