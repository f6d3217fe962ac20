"""
A scenario's events on ArduSub SITL (issue 25): which PARAM_SET or emulated efficiency, and when.

Pure (no middleware, no pymavlink). After ../shared/ardusub/README.md (ArduSub 4.5.0 SITL,
measured) and ArduPilot's libraries/SITL (SIM_Aircraft.cpp add_shove_forces, SIM_Submarine.cpp),
each event of a scenario goes to SITL by its `sitl:` method (rov_scenario.scenario), or by default
engine_fail for a failure, emulate for a partial fault, shove for an impulse:

* engine_fail (w = 0): SIM_ENGINE_FAIL = the thruster's output, then SIM_ENGINE_MUL = 0: a
  thruster off. ArduSub 4.5 takes the 0-based output index (SITL motor - 1, AP_Int8 [README]);
  4.6 and later a bitmask of outputs (AP_Int32, bit motor - 1: libraries/SITL/SITL.cpp
  ENGINE_FAIL, AP_HAL_SITL/SITL_State.cpp `engine_fail & (1<<i)`). `ENCODINGS`, `encoding_of`:
  which one, from the MAV_PARAM_TYPE of SIM_ENGINE_FAIL's PARAM_VALUE (INT8: index, else mask).
* engine_mul (0 < w < 1): the same with SIM_ENGINE_MUL = w; SITL then also shifts the output's
  neutral (pwm' = (pwm - 1000) MUL + 1000): a fault outside the paper's model, on purpose.
  SITL fails one output at a time: a second engine_* event on another thruster is refused.
* emulate (0 < w <= 1, abrupt or ramp): the fault emulator's thruster_efficiency (and
  thruster_efficiency_ramp_s for a ramp), between the controller and the driver.
* shove (an impulse of force [Tx, Ty, Mz] in the world frame, for its duration): SIM_SHOVE_X/Y
  (m/s^2, body FRD) = the force rotated into the body at the heading psi when applied, divided by
  the model's p1 (the vehicle profile's, ardusub_sitl.yaml, so the push accelerates SITL as the
  model's force would), then SIM_SHOVE_TIME (ms; setting it starts the push, SITL sets it back to
  0 when done). Measured on SITL (4.7.0-dev, 2026-12-25): SHOVE_X 2 m/s^2 for 1000 ms moved the
  floating sub 1.0 m. The moment Mz is NOT applied and is listed in `unsupported`: SITL's
  Submarine calls add_shove_forces but never add_twist_forces (SIM_Submarine.cpp, since 2019):
  SIM_TWIST_Z 2 rad/s^2 for 1000 ms turned it 0.16 deg and SIM_TWIST_TIME stayed 1000.

Steps, sinusoids and current changes have no SITL counterpart (no water current in SITL):
`unsupported` lists them. Every applied event is a FAULT_EVENTS_LAYOUT row (`Applied.row`) with
its source code (SOURCES): w = the scenario's W once the event is complete, ramp_s = its ramp or
the push's duration.
"""

from dataclasses import dataclass
import math
from typing import Sequence

from rov_scenario.fault_injection import event_row, HEALTHY
from rov_scenario.scenario import Scenario

MAV_PARAM_TYPE_INT8 = 2
MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9
"""MAVLink MAV_PARAM_TYPE of SIM_ENGINE_FAIL (AP_Int8 in 4.5), SIM_*_TIME, the rest (AP_Float)."""

ENCODINGS = ('index', 'mask')
"""SIM_ENGINE_FAIL's meaning: 'index' (ArduSub 4.5: the 0-based output) or 'mask' (4.6+: bits)."""


def encoding_of(param_type: int) -> str:
    """Return SIM_ENGINE_FAIL's encoding from its PARAM_VALUE type (AP_Int8 = 4.5's index)."""
    return 'index' if int(param_type) == MAV_PARAM_TYPE_INT8 else 'mask'


def engine_fail_param(motor: int, encoding: str) -> 'ParamSet':
    """Return the SIM_ENGINE_FAIL PARAM_SET that fails SITL motor (1..16) in this encoding."""
    if encoding not in ENCODINGS:
        raise ValueError(f'SIM_ENGINE_FAIL encoding: expected index | mask, got {encoding!r}')
    if encoding == 'index':
        return ParamSet('SIM_ENGINE_FAIL', float(motor - 1), MAV_PARAM_TYPE_INT8)
    return ParamSet('SIM_ENGINE_FAIL', float(1 << (motor - 1)), MAV_PARAM_TYPE_INT32)

SOURCE_ENGINE_FAIL = 2.0
SOURCE_ENGINE_MUL = 3.0
SOURCE_EMULATE = 4.0
SOURCE_SHOVE = 5.0
SOURCES = {2: 'sitl_engine_fail', 3: 'sitl_engine_mul', 4: 'sitl_emulate', 5: 'sitl_shove'}
"""FAULT_EVENTS_LAYOUT 'source' codes of events applied to SITL and their summary.json names."""

METHOD_SOURCES = {
    'engine_fail': SOURCE_ENGINE_FAIL,
    'engine_mul': SOURCE_ENGINE_MUL,
    'emulate': SOURCE_EMULATE,
    'shove': SOURCE_SHOVE,
}

RESTORE = (
    ('SIM_ENGINE_MUL', 1.0, MAV_PARAM_TYPE_REAL32),
    ('SIM_ENGINE_FAIL', 0.0, MAV_PARAM_TYPE_INT32),
    ('SIM_SHOVE_X', 0.0, MAV_PARAM_TYPE_REAL32),
    ('SIM_SHOVE_Y', 0.0, MAV_PARAM_TYPE_REAL32),
)
"""What undoes the events: MUL 1 first (no change to any output, either encoding), then FAIL 0
(no output in 4.6+; output 0 unchanged at MUL 1 in 4.5), no push."""


@dataclass(frozen=True)
class ParamSet:
    """One MAVLink PARAM_SET: name, value, MAV_PARAM_TYPE."""

    name: str
    value: float
    param_type: int


@dataclass(frozen=True)
class Planned:
    """An event of the scenario at t (s), applied by `method`."""

    t: float
    method: str
    thruster: int = 0
    w: float = 1.0
    ramp_s: float = 0.0
    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    duration_s: float = 0.0


@dataclass(frozen=True)
class Applied:
    """What was applied at scenario time t for a Planned event, and how."""

    t: float
    event: Planned
    params: tuple[ParamSet, ...]
    efficiency: tuple[float, float, float, float] | None
    ramp_s: float
    row: tuple[float, ...]

    def describe(self) -> str:
        e = self.event
        what = f'thruster {e.thruster} w = {e.w:g}' if e.thruster else f'push {list(e.force)}'
        how = ', '.join(f'{p.name} = {p.value:g}' for p in self.params)
        if self.efficiency is not None:
            how = f'thruster_efficiency = {list(self.efficiency)}, ramp {self.ramp_s:g} s'
        return f'{e.method} at {self.t:.3f} s (event {e.t:g} s): {what}: {how}'


def plan(scenario: Scenario) -> tuple[list[Planned], list[str]]:
    """Return the scenario's SITL events in time order, and what SITL cannot apply (reasons)."""
    events, unsupported = [], []
    engine: int | None = None
    for f in scenario.faults:
        method = f.sitl or ('engine_fail' if f.kind == 'failure' else 'emulate')
        if method != 'emulate':
            if engine is not None and engine != f.thruster:
                raise ValueError(
                    f'scenario {scenario.source}: thruster {f.thruster} at {f.t:g} s by '
                    f'{method}: SITL 4.5 fails one output (SIM_ENGINE_FAIL), thruster {engine} '
                    'already; use sitl: emulate'
                )
            engine = f.thruster
        ramp = (f.t_end - f.t) if f.kind == 'ramp' and f.t_end is not None else 0.0
        events.append(Planned(f.t, method, f.thruster, f.w, ramp))
    for d in scenario.disturbances:
        if d.kind == 'impulse':
            span = d.t_end - d.t_start
            events.append(Planned(d.t_start, 'shove', force=d.force, duration_s=span))
            if d.force[2]:
                unsupported.append(
                    f'disturbance impulse at {d.t_start:g} s: its moment {d.force[2]:g} N m '
                    "(SITL's Submarine applies no SIM_TWIST); its force is applied"
                )
        else:
            unsupported.append(f'disturbance {d.kind} at {d.t_start:g} s: SITL has only pushes')
    for c in scenario.current_changes:
        unsupported.append(f'current change at {c.t_start:g} s: SITL has no water current')
    events.sort(key=lambda e: e.t)
    return events, unsupported


class SitlEventApplier:
    """
    The scenario's events, applied once each when due: `due(t, psi)` -> what to apply now.

    motors: SITL motor (1..8 = SERVOn) of thrusters 1..4 of Fig. 2 (the driver's map); p1, p6 the
    model's mass and yaw inertia (the vehicle profile) for the pushes; `engine_encoding`: how
    SIM_ENGINE_FAIL names the output (ENCODINGS; the driver sets it once SITL has told it).
    """

    def __init__(
        self,
        scenario: Scenario,
        motors: Sequence[int],
        p1: float,
        p6: float,
        engine_encoding: str = 'index',
    ) -> None:
        if len(motors) != 4 or any(not 1 <= int(m) <= 16 for m in motors):
            raise ValueError(f'motors: expected 4 SITL motors 1..16, got {list(motors)!r}')
        if not (p1 > 0.0 and p6 > 0.0):
            raise ValueError(f'p1, p6: expected inertias > 0, got {p1!r}, {p6!r}')
        self.events, self.unsupported = plan(scenario)
        self.motors = tuple(int(m) for m in motors)
        self.p1, self.p6 = float(p1), float(p6)
        engine_fail_param(1, engine_encoding)  # ValueError for an unknown encoding
        self.engine_encoding = engine_encoding
        self.applied: list[Applied] = []
        self._w = list(HEALTHY)
        self._efficiency = list(HEALTHY)
        self._next = 0

    @property
    def pending(self) -> list[Planned]:
        return self.events[self._next:]

    @property
    def uses_engine_fail(self) -> bool:
        """Whether an event sets SIM_ENGINE_FAIL (its encoding then matters)."""
        return any(e.method in ('engine_fail', 'engine_mul') for e in self.events)

    def due(self, t: float, psi: float) -> list[Applied]:
        """Apply every event with time <= t (scenario time, s) at heading psi (rad, world)."""
        out = []
        while self._next < len(self.events) and self.events[self._next].t <= t + 1e-9:
            out.append(self._apply(self.events[self._next], t, psi))
            self._next += 1
        self.applied.extend(out)
        return out

    def _apply(self, e: Planned, t: float, psi: float) -> Applied:
        params: tuple[ParamSet, ...] = ()
        efficiency = None
        ramp = e.ramp_s
        if e.method == 'shove':
            c, s = math.cos(psi), math.sin(psi)
            fx, fy, _ = e.force
            ms = float(round(1000.0 * e.duration_s))
            params = (
                ParamSet('SIM_SHOVE_X', (c * fx + s * fy) / self.p1, MAV_PARAM_TYPE_REAL32),
                ParamSet('SIM_SHOVE_Y', -(-s * fx + c * fy) / self.p1, MAV_PARAM_TYPE_REAL32),
                ParamSet('SIM_SHOVE_TIME', ms, MAV_PARAM_TYPE_INT32),
            )
            ramp = e.duration_s
        else:
            self._w[e.thruster - 1] = e.w
            if e.method == 'emulate':
                self._efficiency[e.thruster - 1] = e.w
                efficiency = (*self._efficiency,)
            else:
                params = (
                    engine_fail_param(self.motors[e.thruster - 1], self.engine_encoding),
                    ParamSet('SIM_ENGINE_MUL', e.w, MAV_PARAM_TYPE_REAL32),
                )
        row = event_row(t, self._w, ramp, METHOD_SOURCES[e.method])
        return Applied(float(t), e, params, efficiency, ramp, row)

    @staticmethod
    def restore() -> list[ParamSet]:
        """PARAM_SETs that undo every SITL change (MUL first: then FAIL's index is harmless)."""
        return [ParamSet(*p) for p in RESTORE]
