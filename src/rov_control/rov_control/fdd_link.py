"""
Is the FDD chain answering the controller? (pure; wall times passed in, no middleware).

The supervisor answers every residual sample with a command (/rov/fdd/command), so while the
controller computes steps the commands keep coming. The link is unavailable once a step was
computed more than `timeout_s` of wall time after the last command (the supervisor, or the
detector before it, is missing or stalled), and available again at the next command. While
nothing computes (no odometry) a silent FDD chain is not reported: it has nothing to answer.
"""

from __future__ import annotations

import math


class FddLink:
    def __init__(self, timeout_s: float, now: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f'FddLink: timeout_s must be > 0 s, got {timeout_s!r}')
        self.timeout_s = float(timeout_s)
        self.last_command = float(now)
        self.available = True
        self.outages = 0

    def on_command(self, now: float) -> bool:
        """Note that a supervisor command arrived; True if the link was unavailable until now."""
        self.last_command = float(now)
        if self.available:
            return False
        self.available = True
        return True

    def on_step(self, now: float) -> bool:
        """Note that a step was computed; True if the link has just become unavailable."""
        if self.available and now - self.last_command > self.timeout_s:
            self.available = False
            self.outages += 1
            return True
        return False
