"""
The simulator node's schedule behind a SensorLink and a CommandLink (rov_sim.sensor_link), pure.

Per plant step at time t (lockstep or real time), `outputs(t, payload)` sends the step's
measurement into the odometry link and returns what arrives by t, in arrival order, and how many of
those the controller will answer: a controller discards a sample not newer than one it already got
(a stamp-checking subscriber, as in LinkedPlant), so only the fresh ones count. In lockstep the
simulator waits for exactly that many commands (`answered` counts them down; none expected: it
steps at once, so a dropped sample never deadlocks the loop). Each command goes through the
CommandLink, issued at the time of the step it answers; `command(t)` is the command in force at the
thrusters (the last one held before the first arrives).

With perfect links this is the plain lockstep protocol: one sample out per step, one command
awaited.
"""

from __future__ import annotations

import math
from typing import Any

from rov_sim.sensor_link import CommandLink, SensorLink


class LinkSchedule:
    """See the module docstring."""

    def __init__(self, odometry: SensorLink, commands: CommandLink, idle_command) -> None:
        self.odometry = odometry
        self.commands = commands
        self._held = list(idle_command)
        self._newest = -math.inf
        self.expected = 0
        self.stale = 0

    @classmethod
    def for_scenario(cls, scenario, seed: int, idle_command) -> 'LinkSchedule':
        return cls(
            SensorLink.for_scenario(scenario, seed),
            CommandLink.for_scenario(scenario, seed),
            idle_command,
        )

    @property
    def perfect(self) -> bool:
        return self.odometry.perfect and self.commands.perfect

    def outputs(self, t: float, stamp: float, payload: Any) -> list:
        """
        Take the step at plant time t with its measurement (stamp, payload).

        The payloads to publish now. Set `expected`, the commands that will answer them.
        """
        self.odometry.send(stamp, (stamp, payload))
        out = []
        self.expected = 0
        for s, p in self.odometry.receive(t):
            out.append(p)
            if s > self._newest:
                self._newest = s
                self.expected += 1
            else:
                self.stale += 1
        return out

    def answered(self, t: float, command) -> bool:
        """
        Take a command issued while the step at t is current.

        True once the step has all its answers.
        """
        self.commands.send(t, list(command))
        self.expected = max(self.expected - 1, 0)
        return self.expected == 0

    def command(self, t: float) -> list:
        """Return the command in force at the thrusters at t."""
        u = self.commands.command_at(t)
        if u is not None:
            self._held = u
        return self._held
