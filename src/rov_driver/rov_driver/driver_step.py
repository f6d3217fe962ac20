"""
The vehicle driver node's step: navigation in, thruster channels out, the watchdog; no middleware.

`DriverStep` holds the algorithms of rov_driver.vehicle_driver and decides what
vehicle_driver_node's docstring says: a navigation sample is converted (NavConverter) and gated
(SampleGate), else counted and logged (throttled); a thruster command of 4 finite forces is mapped
to the channels (ThrusterMap: clamping counted and logged), else rejected and the last good output
kept; no valid command for the watchdog's timeout gives neutral on every channel until commands
return. It returns what the node publishes and sends its logs and /diagnostics updates to an
`Outbox`; `wall` is the node's steady clock, `now` its ROS clock (s).
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np
from rov_driver.vehicle_driver import (
    CommandWatchdog,
    NavConverter,
    NavSample,
    PlanarState,
    SampleGate,
    THRUSTER_COUNT,
    thruster_forces,
    ThrusterMap,
)
from rov_msgs_py.log_throttle import LogThrottle

OK, WARN, ERROR = 0, 1, 2
"""Levels of the driver's statuses, as diagnostic_msgs/DiagnosticStatus numbers them."""

Report = tuple[int, str, list[tuple[str, object]]]
"""A /diagnostics status: level, message, its (key, value) pairs."""


class Outbox(Protocol):
    """Where the step sends its logs and asks for /diagnostics at once."""

    def diagnostics(self) -> None: ...

    def log(self, level: str, text: str) -> None: ...


class DriverStep:
    """The vehicle driver's per-sample rules; see the module docstring."""

    def __init__(
        self,
        converter: NavConverter,
        gate: SampleGate,
        thruster_map: ThrusterMap,
        watchdog: CommandWatchdog,
        log_throttle_s: float,
        outbox: Outbox,
        command_topic: str,
    ) -> None:
        self.converter, self.gate = converter, gate
        self.thruster_map, self.watchdog = thruster_map, watchdog
        self.out = outbox
        self.command_topic = command_topic
        self.throttle = LogThrottle(log_throttle_s)
        self.rejected_commands = 0
        self.rejected_quaternions = 0
        self.odom_forwarded = 0
        self.outputs_published = 0
        self.neutral_published = 0
        self.neutral = False  # the watchdog holds neutral after commands came
        self.last_output = thruster_map.neutral()

    # ------------------------------------------------------------------ navigation
    def on_nav(self, sample: NavSample | str, now: float, wall: float) -> PlanarState | None:
        """Return the contract state of a navigation sample, or None (rejected, logged)."""
        if isinstance(sample, str):
            self._reject_nav(f'unreadable message ({sample})', wall)
            return None
        try:
            state = self.converter.convert(sample)
        except ValueError as exc:
            self.rejected_quaternions += 1
            self._reject_nav(str(exc), wall)
            return None
        reason = self.gate.check(sample.values(), sample.t, now)
        if reason is not None:
            self._reject_nav(reason, wall)
            return None
        self.odom_forwarded += 1
        return state

    @property
    def rejected_odometry(self) -> int:
        """Navigation samples not forwarded: non-finite, out-of-order, stale, bad quaternion."""
        return self.gate.rejected + self.rejected_quaternions

    def _reject_nav(self, reason: str, wall: float) -> None:
        if self.throttle.due('navigation', wall):
            self.out.log(
                'warn',
                f'navigation sample not forwarded: {reason} '
                f'({self.rejected_odometry} rejected so far)',
            )

    # ------------------------------------------------------------------ thrusters
    def on_command(self, data: Sequence[float], wall: float) -> np.ndarray | None:
        """Return the channel output of a thruster command, or None (rejected, logged)."""
        forces = thruster_forces(data)
        if forces is None:
            self.rejected_commands += 1
            if self.throttle.due('command', wall):
                self.out.log(
                    'warn',
                    f'rejected thruster command {list(data)!r} (expected {THRUSTER_COUNT} '
                    'finite forces, N); keeping the last good output until the watchdog '
                    f'({self.rejected_commands} rejected so far)',
                )
            return None
        first = self.watchdog.last_feed is None
        if self.watchdog.feed(wall) and self.watchdog.expirations:
            self.out.log('info', 'thruster commands returned: watchdog cleared')
        if self.neutral or first:
            self.neutral = False
            self.out.diagnostics()
        output, clamped = self.thruster_map.map(forces)
        if clamped and self.throttle.due('clamped', wall):
            self.out.log(
                'warn',
                f'thrusters {clamped} clamped to their thrust-curve range (command '
                f'{forces.tolist()} N; {self.thruster_map.clamped_commands} clamped commands so '
                'far)',
            )
        self.last_output = output
        self.outputs_published += 1
        return output

    def on_tick(self, wall: float) -> np.ndarray | None:
        """Return neutral while the watchdog has expired (logged, throttled), else None."""
        if not self.watchdog.expired(wall):
            return None
        out = self.neutral_output()
        if not self.neutral and self.watchdog.last_feed is not None:
            self.neutral = True
            self.out.diagnostics()
        if self.watchdog.last_feed is None:
            if self.throttle.due('no command yet', wall):
                self.out.log(
                    'warn',
                    f'no thruster command received yet on {self.command_topic}: neutral on '
                    'every channel',
                )
        elif self.throttle.due('watchdog', wall):
            self.out.log(
                'error',
                f'no valid thruster command for {self.watchdog.timeout_s:g} s: neutral on every '
                f'channel ({self.watchdog.expirations} watchdog expirations)',
            )
        return out

    def neutral_output(self) -> np.ndarray:
        """Return neutral on every channel, counted as published."""
        self.last_output = self.thruster_map.neutral()
        self.neutral_published += 1
        return self.last_output

    # ------------------------------------------------------------------ /diagnostics
    def command_report(self) -> Report:
        """Return the 'commands' status (ERROR neutral after commands, WARN before any)."""
        if self.neutral:
            level = ERROR
            message = f'no valid thruster command for {self.watchdog.timeout_s:g} s: neutral'
        elif self.watchdog.last_feed is None:
            level, message = WARN, 'no thruster command yet: neutral'
        else:
            level, message = OK, 'commanding'
        items: list[tuple[str, object]] = [
            ('outputs published', self.outputs_published),
            ('neutral published', self.neutral_published),
            ('rejected commands', self.rejected_commands),
            ('clamped commands', self.thruster_map.clamped_commands),
            ('watchdog expirations', self.watchdog.expirations),
        ]
        return level, message, items

    def nav_report(self, stale: bool) -> Report:
        """Return the 'navigation' status (WARN while the input is stale)."""
        items: list[tuple[str, object]] = [
            ('forwarded', self.odom_forwarded),
            ('rejected', self.rejected_odometry),
        ]
        if stale:
            return WARN, 'no navigation samples', items
        return OK, 'forwarding', items
