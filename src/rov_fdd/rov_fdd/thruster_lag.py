"""
A command held over a sample through the thrusters' first-order lag: its mean over the sample.

The derivation is detector.py's ("Thruster lag"): with f' = (u - f) / T and u held over
[t_k, t_k+1), F_k+1 = u_k + (F_k - u_k) e^(-h/T) and the mean over the step is
u_k + (F_k - u_k) (T/h) (1 - e^(-h/T)). The detector applies it to tau_c, the sequential test to
the four thruster commands; F starts at the first command (thrusters settled) and after `reset`.
"""

import math
from typing import Sequence


class ThrusterLag:
    """The lag of the module docstring over any number of channels; T = 0: no lag."""

    def __init__(self, dt: float, time_constant_s: float) -> None:
        tc = float(time_constant_s)
        # (decay over a step, weight of the initial gap in the step's mean); None: no lag
        self._lag = (
            (math.exp(-dt / tc), tc / dt * (1.0 - math.exp(-dt / tc))) if tc > 0.0 else None
        )
        self._state: tuple[float, ...] | None = None

    def reset(self) -> None:
        """Forget the delivered force: the next command starts settled."""
        self._state = None

    def step(self, command: Sequence[float]) -> tuple[float, ...]:
        """Return the mean force delivered over the step with `command` held."""
        command = tuple(command)
        if self._lag is None:
            return command
        decay, mean = self._lag
        f = self._state or command
        gaps = [b - a for a, b in zip(command, f)]
        self._state = tuple([a + g * decay for a, g in zip(command, gaps)])
        return tuple([a + g * mean for a, g in zip(command, gaps)])
