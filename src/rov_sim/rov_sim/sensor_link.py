"""
Timing faults between the plant and the controller: a lossy, late odometry link and late commands.

Pure and deterministic under a seed (no middleware, no wall clock): the simulator node and the
pure closed loop both ask these classes what happens to each sample and each command.

`SensorLink` decides per odometry sample, in measurement order (scenario key timing.odometry):
  - dropped: independently with probability dropout_rate ('random'), or inside a burst: bursts
    start as a Poisson process of rate burst_rate_hz (per sample with probability
    1 - exp(-burst_rate_hz (t - t_previous))) and lose every sample for burst_length_s ('burst');
  - dropped in a scheduled gap (cause 'gap'): every sample measured in [t, t + length_s) of
    timing.odometry.gaps;
  - otherwise delivered at t + latency_s + U[0, jitter_s], plus reorder_delay_s with probability
    reorder_rate (then it arrives after newer samples: out of order); a sample measured in a
    scheduled stall [t, t + length_s) of timing.odometry.stalls arrives no sooner than its end,
    with the others of the stall, in order: the backlog a stalled publisher or a link that
    comes up late delivers at once.
Every sample draws the same four uniform numbers whatever the settings, so changing one fault does
not reshuffle the others. Samples come out of `receive(now)` in arrival order (stamp order on
ties).

`CommandLink` delays each command by command_delay_s + U[0, command_jitter_s] (timing.controller),
never letting a command overtake an earlier one (a slow controller finishes its steps in order);
`command_at(now)` is the command in force at the thrusters.

`LinkedPlant` runs a `rov_sim.plant.Plant` behind both links for scripts/closed_loop.py: one
iteration per fresh delivered sample (a sample older than one already delivered is discarded, as
a stamp-checking subscriber does), the thrusters holding the last command that arrived.

Hooks for a lockstep simulator node (one step at time t, measurement message `msg` of that step):
    link = SensorLink.for_scenario(scenario, seed); commands = CommandLink.for_scenario(scenario,
    seed)
    link.send(t, msg); for m in link.receive(t): publish(m)            # instead of publish(msg)
    commands.send(t, u) on each thruster command; u = commands.command_at(t) before integrating
(`SensorLink.perfect` / `CommandLink.perfect`: nothing to do, and lockstep can keep waiting for
the command answering every sample; with losses it must wait only for the delivered ones).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import heapq
import math
from typing import Any, Iterator

import numpy as np
from rov_scenario.scenario import ControllerTiming, OdometryTiming, Scenario

ODOMETRY_STREAM = 0x0D0
"""Sub-stream of the run seed for the odometry link (the plant's noise uses its own)."""
COMMAND_STREAM = 0xC0D
"""Sub-stream of the run seed for the command link."""


@dataclass(frozen=True)
class Delivery:
    """What the link does with a sample: dropped (cause 'random' or 'burst'), or its arrival."""

    stamp: float
    dropped: bool
    cause: str = ''
    arrival: float = math.inf
    reordered: bool = False


@dataclass
class LinkStats:
    sent: int = 0
    dropped_random: int = 0
    dropped_burst: int = 0
    dropped_gap: int = 0
    held_back: int = 0
    stalled: int = 0
    delivered: int = 0


class SensorLink:
    """The odometry link of the module docstring."""

    def __init__(self, timing: OdometryTiming, seed: int) -> None:
        self.timing = timing
        self._rng = np.random.default_rng([int(seed), ODOMETRY_STREAM])
        self._t_previous: float | None = None
        self._burst_end = -math.inf
        self._queue: list[tuple[float, float, int, Any]] = []
        self._order = 0
        self.stats = LinkStats()

    @classmethod
    def for_scenario(cls, scenario: Scenario, seed: int) -> 'SensorLink':
        return cls(scenario.timing.odometry, seed)

    @property
    def perfect(self) -> bool:
        return self.timing.perfect

    def decide(self, stamp: float) -> Delivery:
        """Return the fate of the next sample (stamps in measurement order)."""
        tm = self.timing
        u_loss, u_burst, u_jitter, u_reorder = self._rng.random(4).tolist()
        dt = 0.0 if self._t_previous is None else max(stamp - self._t_previous, 0.0)
        self._t_previous = stamp
        self.stats.sent += 1
        if (
            stamp >= self._burst_end
            and tm.burst_rate_hz > 0.0
            and u_burst < -math.expm1(-tm.burst_rate_hz * dt)
        ):
            self._burst_end = stamp + tm.burst_length_s
        if stamp < self._burst_end:
            self.stats.dropped_burst += 1
            return Delivery(stamp, True, 'burst')
        if any(t0 <= stamp < t1 for t0, t1 in tm.gaps):
            self.stats.dropped_gap += 1
            return Delivery(stamp, True, 'gap')
        if u_loss < tm.dropout_rate:
            self.stats.dropped_random += 1
            return Delivery(stamp, True, 'random')
        reordered = u_reorder < tm.reorder_rate
        delay = tm.latency_s + tm.jitter_s * u_jitter + (tm.reorder_delay_s if reordered else 0.0)
        self.stats.held_back += int(reordered)
        arrival = stamp + delay
        for t0, t1 in tm.stalls:
            if t0 <= stamp < t1:
                self.stats.stalled += 1
                arrival = max(arrival, t1)
        return Delivery(stamp, False, '', arrival, reordered)

    def send(self, stamp: float, payload: Any) -> Delivery:
        """Decide the sample's fate and queue it for `receive` unless dropped."""
        d = self.decide(stamp)
        if not d.dropped:
            heapq.heappush(self._queue, (d.arrival, stamp, self._order, payload))
            self._order += 1
        return d

    def receive(self, now: float) -> list:
        """Return the payloads that have arrived by `now` (s), in arrival order."""
        out = []
        while self._queue and self._queue[0][0] <= now:
            out.append(heapq.heappop(self._queue)[3])
        self.stats.delivered += len(out)
        return out


class CommandLink:
    """Late commands (a slow controller), module docstring."""

    def __init__(self, timing: ControllerTiming, seed: int) -> None:
        self.timing = timing
        self._rng = np.random.default_rng([int(seed), COMMAND_STREAM])
        self._pending: list[tuple[float, Any]] = []
        self._last_arrival = -math.inf
        self._current: Any = None

    @classmethod
    def for_scenario(cls, scenario: Scenario, seed: int) -> 'CommandLink':
        return cls(scenario.timing.controller, seed)

    @property
    def perfect(self) -> bool:
        return self.timing.perfect

    def send(self, t: float, command: Any) -> float:
        """Send a command issued at t (s); return when it reaches the thrusters."""
        tm = self.timing
        arrival = t + tm.command_delay_s + tm.command_jitter_s * float(self._rng.random())
        arrival = max(arrival, self._last_arrival)
        self._last_arrival = arrival
        self._pending.append((arrival, command))
        return arrival

    def command_at(self, now: float) -> Any:
        """Return the newest command that has arrived by `now`, or None before the first."""
        while self._pending and self._pending[0][0] <= now:
            self._current = self._pending.pop(0)[1]
        return self._current


@dataclass
class LinkedPlant:
    """
    A Plant seen through a SensorLink and a CommandLink.

    For the pure closed loop (module docstring).

    Same calls as the Plant inside the loop: `measure()` (the delivered sample), `truth()` (the
    true state at that sample's time), `step(u)` (the command computed on it).
    """

    plant: Any
    odometry: SensorLink
    commands: CommandLink
    odom_every: int = 1  # odometry on every n-th physics step (rov_sim.link_schedule)
    stale: int = 0
    _sample: Any = None
    _truth: Any = None
    _now: float = 0.0
    _newest: float = -math.inf
    _idle: np.ndarray = field(default_factory=lambda: np.zeros(4))

    @classmethod
    def for_scenario(
        cls, plant, scenario: Scenario, seed: int, odom_every: int = 1
    ) -> 'LinkedPlant':
        return cls(
            plant,
            SensorLink.for_scenario(scenario, seed),
            CommandLink.for_scenario(scenario, seed),
            odom_every,
        )

    def deliveries(self, n_steps: int) -> Iterator[int]:
        """Run n_steps plant steps; yield the step index once per fresh delivered sample."""
        for k in range(n_steps):
            self._now = t = self.plant.t
            if k % self.odom_every == 0:
                m = self.plant.measure()
                self.odometry.send(m.t, (m, self.plant.truth()))
            for sample, truth in self.odometry.receive(t):
                if not sample.t > self._newest:
                    self.stale += 1
                    continue
                self._newest = sample.t
                self._sample, self._truth = sample, truth
                yield k
            u = self.commands.command_at(t)
            self.plant.step(self._idle if u is None else u)

    def measure(self):
        return self._sample

    def truth(self):
        return self._truth

    def step(self, u) -> None:
        self.commands.send(self._now, np.array(u, dtype=float))
