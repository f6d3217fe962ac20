"""
The ArduSub driver's odometry and SITL-event steps, without middleware.

* `OdometryStep`: LOCAL_POSITION_NED and ATTITUDE (time_boot_ms, NED/FRD) in, the contract state
  (ENU/FLU, REP 103/105) out: each position paired with its attitude (`OdometryPairing`), stamped
  by `BootClock` (time_boot_ms -> ROS time) or, with publish_clock, by `AutopilotTime` (the
  autopilot's own clock, also given out for /clock), converted (`NavConverter`) and gated
  (`SampleGate`: NaN/inf, out of order, stale). Nothing comes out while the session may not
  publish (no live link, not configured, disarmed).
* `ScenarioEvents`: a scenario's events applied to SITL (`SitlEventApplier`: SIM_* PARAM_SETs,
  emulated losses of effectiveness) at their times, scenario time 0 at the first odometry out;
  SIM_ENGINE_FAIL's encoding (`sitl_engine_fail`: index, mask, or auto = from the type of its
  PARAM_VALUE, `engine_fail_type`).
After ../shared/ardusub/README.md (ArduSub 4.5.0 SITL, measured).
"""

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from rov_driver.ardusub import (
    Attitude,
    AutopilotTime,
    BootClock,
    nav_sample,
    OdometryPairing,
    Position,
)
from rov_driver.ardusub_mavlink import Log
from rov_driver.sitl_events import Applied, encoding_of, ParamSet, SitlEventApplier
from rov_driver.vehicle_driver import NavConverter, PlanarState, SampleGate, WorldOrigin
from rov_model.model import ModelParameters, vehicle_file
from rov_scenario.fault_injection import EfficiencyRamp
from rov_scenario.scenario import load_scenario


@dataclass
class OdomResult:
    """What one message gives: a new /clock time, a state to publish, or why one was not."""

    clock: float | None = None
    state: PlanarState | None = None
    rejected: str | None = None


class OdometryStep:
    """The module docstring's odometry: `attitude(m, ...)` and `position(m, ...)` per message."""

    def __init__(self, v: dict[str, Any]) -> None:
        self.publish_clock = bool(v['publish_clock'])
        self.boot_clock = BootClock(float(v['clock_window_s']))
        self.autopilot_time = AutopilotTime()
        self.pairing = OdometryPairing(float(v['pair_tolerance_s']))
        self.converter = NavConverter(
            'ned',
            WorldOrigin(v['world_origin.x_m'], v['world_origin.y_m'], v['world_origin.yaw_rad']),
            'world',
        )
        self.gate = SampleGate(float(v['max_odom_age_s']))
        self.clock_t = -1.0
        self._stamp = 0.0

    def reset(self) -> None:
        """Start the clock offset and the pairing again: a new session."""
        self.boot_clock.reset()
        self.pairing.reset()

    def now(self, ros_now: float) -> float:
        """Return the graph's time: ROS time, or the autopilot's (publish_clock)."""
        return self.clock_t if self.publish_clock else ros_now

    def _stamp_of(self, time_boot_ms: int, ros_now: float, out: OdomResult) -> float:
        if not self.publish_clock:
            return self.boot_clock.stamp(time_boot_ms, ros_now)
        t = self.autopilot_time.time(time_boot_ms)
        if t > self.clock_t:
            self.clock_t = t
            out.clock = t
        return t

    def attitude(self, m: Any, ros_now: float, may_publish: bool) -> OdomResult:
        """Take an ATTITUDE: its clock, and the state of the position waiting for it."""
        out = OdomResult()
        self._stamp_of(m.time_boot_ms, ros_now, out)
        att = Attitude(
            int(m.time_boot_ms),
            float(m.roll),
            float(m.pitch),
            float(m.yaw),
            float(m.rollspeed),
            float(m.pitchspeed),
            float(m.yawspeed),
        )
        self._convert(self.pairing.add_attitude(att), ros_now, may_publish, out)
        return out

    def position(self, m: Any, ros_now: float, may_publish: bool) -> OdomResult:
        """Take a LOCAL_POSITION_NED: its stamp, and its state once paired."""
        out = OdomResult()
        pos = Position(
            int(m.time_boot_ms),
            float(m.x),
            float(m.y),
            float(m.z),
            float(m.vx),
            float(m.vy),
            float(m.vz),
        )
        self._stamp = self._stamp_of(m.time_boot_ms, ros_now, out)
        self._convert(self.pairing.add_position(pos), ros_now, may_publish, out)
        return out

    def _convert(self, pair, ros_now: float, may_publish: bool, out: OdomResult) -> None:
        if pair is None or not may_publish:
            return
        sample = nav_sample(self._stamp, *pair)
        try:
            state = self.converter.convert(sample)
        except ValueError as exc:
            out.rejected = str(exc)
            return
        reason = self.gate.check(sample.values(), sample.t, self.now(ros_now))
        if reason is not None:
            out.rejected = reason
            return
        out.state = state


class ScenarioEvents:
    """A scenario's events on SITL (module docstring); `applier` None: no scenario."""

    def __init__(self, applier: SitlEventApplier | None, engine_fail: str = 'index') -> None:
        self.applier = applier
        self.engine_fail = engine_fail
        self.log: Log | None = None
        self.t0: float | None = None
        self.psi = 0.0
        self.efficiency = EfficiencyRamp()
        self.changed = False

    @classmethod
    def from_values(cls, v: dict[str, Any], motors: list[int], log: Log) -> 'ScenarioEvents':
        """Return the events of parameter sitl_scenario ('' = none) on these motors, logged."""
        if not str(v['sitl_scenario']):
            return cls(None)
        scenario = load_scenario(str(v['sitl_scenario']))
        profile = vehicle_file(str(v['vehicle_file']) or 'ardusub_sitl')
        vehicle = ModelParameters.from_yaml(profile)
        encoding = str(v['sitl_engine_fail'])
        fixed = 'index' if encoding == 'auto' else encoding
        applier = SitlEventApplier(scenario, motors, vehicle.p1, vehicle.p6, fixed)
        for reason in applier.unsupported:
            log('warn', f'scenario {scenario.name}: not applied to SITL: {reason}')
        n = len(applier.events)
        when = 'from the first odometry on'
        log('info', f'scenario {scenario.name}: {n} events applied to SITL {when}')
        events = cls(applier, encoding)
        events.log = log
        return events

    @property
    def needs_engine_fail_type(self) -> bool:
        """Whether SIM_ENGINE_FAIL's PARAM_VALUE is to be read (auto, an engine event, unknown)."""
        return self.applier is not None and self.engine_fail == 'auto' and (
            self.applier.uses_engine_fail
        )

    def engine_fail_type(self, param_type: int) -> None:
        """SIM_ENGINE_FAIL's PARAM_VALUE had this MAV_PARAM_TYPE: auto picks its encoding."""
        if not self.needs_engine_fail_type or self.applier is None:
            return
        self.applier.engine_encoding = encoding_of(param_type)
        self.engine_fail = self.applier.engine_encoding
        if self.log is not None:
            self.log(
                'info',
                f'SIM_ENGINE_FAIL is MAV_PARAM_TYPE {param_type}: an output '
                f'{self.engine_fail} (4.5: index, 4.6+: mask)',
            )

    def on_odometry(self, psi: float, t: float) -> None:
        """Odometry went out at t (s) with heading psi (rad): scenario time starts at the first."""
        self.psi = float(psi)
        if self.t0 is None:
            self.t0 = float(t)

    def due(self, t: float) -> list[Applied]:
        """Return the events due at graph time t (s), their emulated losses in force from now."""
        if self.applier is None or self.t0 is None:
            return []
        if self.needs_engine_fail_type and self.applier.pending and self.log is not None:
            if self.applier.pending[0].t <= t - self.t0 + 1e-9:
                self.log('warn', 'SIM_ENGINE_FAIL not read yet: its 4.5 meaning (index) assumed')
        applied = self.applier.due(t - self.t0, self.psi)
        for a in applied:
            if a.efficiency is not None:
                self.efficiency.set(t, a.efficiency, a.ramp_s)
            self.changed = self.changed or bool(a.params)
        return applied

    def scale(self, forces: Sequence[float], t: float) -> np.ndarray:
        """Return the command with the emulated losses of effectiveness at t applied."""
        if not self.efficiency.active:
            return np.asarray(forces, dtype=float)
        return np.asarray(forces, dtype=float) * np.asarray(self.efficiency.at(t))

    def restore(self) -> list[ParamSet]:
        """Return the PARAM_SETs that undo SITL's fault and push parameters (if any was set)."""
        return SitlEventApplier.restore() if self.changed else []
