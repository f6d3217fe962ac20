"""
Run-time fault injection: `thruster_efficiency` of `rov_sim` and of `rov_fault_emulator`.

No middleware. `check_efficiency` and `check_ramp` validate a parameter value (ValueError with the
one-line reason the parameter callback returns); `EfficiencyRamp` is the efficiency in force at a
time: abrupt (ramp 0 s) or a linear ramp from the value in force when it was set to the new one
(an incipient fault). The simulator multiplies the scenario's W(t) by it (rov_sim.plant), the
fault emulator each thruster command (rov_driver.fault_emulator_node).

`scenario_events` and `event_row` give the rows of FAULT_EVENTS_LAYOUT (rov_msgs_py.topics) that
the simulator and the emulator publish on FAULT_EVENTS for the recorder (summary.json
`injected_faults`).
"""

from __future__ import annotations

import math
from typing import Sequence

from rov_scenario.scenario import Scenario, TIME_EPS

THRUSTERS = 4
HEALTHY = (1.0, 1.0, 1.0, 1.0)

SOURCE_SCENARIO = 0.0
SOURCE_PARAMETER = 1.0
SOURCES = {0: 'scenario', 1: 'parameter'}
"""FAULT_EVENTS_LAYOUT 'source' codes and their summary.json names."""


def check_efficiency(value) -> tuple[float, float, float, float]:
    """Return `value` as 4 floats in [0, 1]; ValueError with a one-line reason otherwise."""
    if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
        raise ValueError(f'expected {THRUSTERS} numbers in [0, 1], got {value!r}')
    if len(value) != THRUSTERS:
        raise ValueError(
            f'expected {THRUSTERS} numbers in [0, 1] (one per thruster), got {len(value)}: '
            f'{list(value)!r}'
        )
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f'thruster {i + 1}: {v!r} is not a number')
        v = float(v)
        if not math.isfinite(v):
            raise ValueError(f'thruster {i + 1}: {v} is not a finite number in [0, 1]')
        if not 0.0 <= v <= 1.0:
            raise ValueError(f'thruster {i + 1}: {v} is outside [0, 1]')
        out.append(v)
    return out[0], out[1], out[2], out[3]


def check_ramp(value) -> float:
    """Return a ramp time >= 0 s (finite); ValueError with a one-line reason otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'expected a ramp time in s >= 0, got {value!r}')
    v = float(value)
    if not (math.isfinite(v) and v >= 0.0):
        raise ValueError(f'expected a finite ramp time in s >= 0, got {v}')
    return v


class EfficiencyRamp:
    """
    The run-time efficiency e(t) per thruster (1 = no effect), the last setting in force.

    `set(t, w, ramp_s)` from time t on: abrupt (ramp_s 0: e = w from t on) or linear from the e(t)
    of the previous setting at t to w at t + ramp_s. Times within TIME_EPS of an edge count as
    reached, as the scenario's faults do.
    """

    def __init__(self) -> None:
        self.active = False  # never set: e(t) = 1 and the plant does not multiply at all
        self.t_start = 0.0
        self.t_end = 0.0
        self.w_from: tuple[float, ...] = HEALTHY
        self.w_to: tuple[float, ...] = HEALTHY

    def set(self, t: float, w: Sequence[float], ramp_s: float = 0.0) -> None:
        w = check_efficiency(list(w))
        ramp_s = check_ramp(ramp_s)
        self.w_from = self.at(t)
        self.w_to = w
        self.t_start, self.t_end = float(t), float(t) + ramp_s
        self.active = True

    def at(self, t: float) -> tuple[float, ...]:
        """Return e(t), 4 floats."""
        if not self.active or t < self.t_start - TIME_EPS:
            return self.w_from
        if t < self.t_end - TIME_EPS:
            s = (t - self.t_start) / (self.t_end - self.t_start)
            return tuple(a + (b - a) * s for a, b in zip(self.w_from, self.w_to))
        return self.w_to

    def varying(self, t: float) -> bool:
        """Return True while a ramp is under way at t (e changes from sample to sample)."""
        return self.active and self.t_start - TIME_EPS <= t < self.t_end - TIME_EPS

    def breakpoints(self) -> list[float]:
        """Return the times at which e may change next (start and end of the last setting)."""
        return [self.t_start, self.t_end] if self.active else []


def scenario_events(scenario: Scenario) -> list[tuple[float, ...]]:
    """
    Return a FAULT_EVENTS_LAYOUT row per scenario fault, in time order.

    w is the scenario's W once the fault is complete (every earlier fault complete too),
    ramp_s its ramp (t_end - t; 0 for abrupt and failure).
    """
    w = list(HEALTHY)
    rows = []
    for f in sorted(scenario.faults, key=lambda f: f.t):
        w[f.thruster - 1] = f.w
        ramp = (f.t_end - f.t) if f.kind == 'ramp' and f.t_end is not None else 0.0
        rows.append(event_row(f.t, w, ramp, SOURCE_SCENARIO))
    return rows


def event_row(t: float, w: Sequence[float], ramp_s: float, source: float) -> tuple[float, ...]:
    """Return one FAULT_EVENTS_LAYOUT row: stamp_s, w1..w4, ramp_s, source."""
    return (float(t), *(float(x) for x in w), float(ramp_s), float(source))


def command_forces(data) -> list[float] | None:
    """Return the 4 thruster forces of a command, or None if it is not 4 finite numbers."""
    try:
        values = [float(v) for v in data]
    except (TypeError, ValueError):
        return None
    if len(values) != THRUSTERS or not all(math.isfinite(v) for v in values):
        return None
    return values
