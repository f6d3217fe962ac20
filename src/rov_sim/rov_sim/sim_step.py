"""
The simulator node's step: the plant, its schedule and the run-time faults, without middleware.

`SimStep` holds rov_sim.plant.Plant and rov_sim.link_schedule.LinkSchedule and decides what
sim_node's docstring says: which thruster commands are taken (4 finite forces, else rejected and
the last one held), when the plant steps (`Lockstep`: on the commands answering the delivered
samples, on a wall-clock timeout with the command held, step 0 re-published until the first
command; `Realtime`: on each tick of a wall-clock timer), what goes out at a step (/clock on its
steps, the odometry sample through the link, the truth, the faults that act from it), and the
`thruster_efficiency` parameter's rules (checked, applied from the next step, logged, published).
What it sends goes to a `SimOutbox` at once; `wall` is the node's steady clock (s).
"""

from __future__ import annotations

from typing import Callable, Protocol, Sequence

from rov_msgs_py.log_throttle import LogThrottle
from rov_scenario.fault_injection import (
    check_efficiency,
    check_ramp,
    command_forces,
    event_row,
    HEALTHY,
    scenario_events,
    SOURCE_PARAMETER,
)
from rov_scenario.scenario import Scenario
from rov_sim.link_schedule import LinkSchedule
from rov_sim.plant import Measurement, Plant

OK, WARN = 0, 1
"""Levels of the 'simulation' status, as diagnostic_msgs/DiagnosticStatus numbers them."""


class SimOutbox(Protocol):
    """Where the step sends what the node publishes (each call at once, in order)."""

    def clock(self, t: float) -> None: ...

    def odometry(self, sample: Measurement) -> None: ...

    def truth(self, values: list[float]) -> None: ...

    def fault_event(self, row: tuple[float, ...]) -> None: ...

    def diagnostics(self) -> None: ...

    def complete(self) -> None: ...

    def log(self, level: str, text: str) -> None: ...


class Lockstep:
    """Step on the commands answering the delivered samples; time out; re-publish step 0."""

    name = 'lockstep'

    def __init__(self, timeout_s: float) -> None:
        self.timeout_s = float(timeout_s)

    def on_command(self, sim: SimStep, complete: bool) -> None:
        if complete:
            sim.advance()

    def keeps_stepping(self, sim: SimStep) -> bool:
        """Return True to step again at once (no sample of this step was delivered)."""
        return sim.schedule.expected == 0 and not sim.finished

    def on_startup(self, sim: SimStep) -> None:
        """Re-publish step 0 while no command came (start order does not matter)."""
        if sim.commands_received == 0 and not sim.finished:
            sim.publish(direct=True)

    def on_watchdog(self, sim: SimStep) -> None:
        """Step with the command held when none came `timeout_s` (wall) after the sample."""
        if sim.commands_received == 0 or sim.finished:
            return
        if sim.wall() - sim.published_wall > self.timeout_s:
            sim.timeouts += 1
            if sim.throttle.due('timeout', sim.wall()):
                sim.out.log(
                    'warn',
                    f'no thruster command for {self.timeout_s:g} s after odom at t = '
                    f'{sim.plant.t:.3f} s; stepping with the last command held '
                    f'({sim.timeouts} timeouts)',
                )
            if sim.timeouts == sim.timeouts_reported + 1:
                sim.out.diagnostics()
            sim.advance()


class Realtime:
    """Step on each tick of a wall-clock timer at the physics rate, with the latest command."""

    name = 'realtime'

    def on_command(self, sim: SimStep, complete: bool) -> None:
        pass

    def keeps_stepping(self, sim: SimStep) -> bool:
        return False

    def on_tick(self, sim: SimStep) -> None:
        if not sim.finished:
            sim.advance()


class SimStep:
    """The simulator node's per-step rules; see the module docstring."""

    def __init__(
        self,
        plant: Plant,
        scenario: Scenario,
        schedule: LinkSchedule,
        run: Lockstep | Realtime,
        outbox: SimOutbox,
        wall: Callable[[], float],
        idle_command: list[float],
        odom_every: int,
        clock_every: int,
        exit_on_complete: bool,
        log_throttle_s: float,
    ) -> None:
        self.plant, self.scenario, self.schedule, self.run = plant, scenario, schedule, run
        self.out, self.wall = outbox, wall
        self.odom_every, self.clock_every = odom_every, clock_every
        self.exit_on_complete = exit_on_complete
        self.throttle = LogThrottle(log_throttle_s)
        self.efficiency_ramp_s = 0.0
        self._pending_efficiency: tuple[float, ...] | None = None
        self._events = scenario_events(scenario)  # published as each takes effect
        self.injected: list[tuple[float, ...]] = []  # the FAULT_EVENTS_LAYOUT rows published
        self.finished = False
        self.rejected_commands = 0
        self.timeouts = 0
        self.timeouts_reported = 0
        self.commands_received = 0
        self.command = idle_command  # the last valid command (held when one is rejected)
        self.published_wall = wall()
        self.clock_published = 0
        self._final_clock_sent = False

    # ------------------------------------------------------------------ run-time faults
    def start_efficiency(self, value: Sequence[float], ramp_s: float) -> None:
        """Take the start-up thruster_efficiency and ramp (ValueError: the reason)."""
        self.efficiency_ramp_s = check_ramp(ramp_s)
        try:
            w = check_efficiency(value)
        except ValueError as exc:
            raise ValueError(f'thruster_efficiency: {exc}') from None
        if w != HEALTHY:
            self._inject(w, from_current=True)

    def tune_efficiency(self, value) -> Callable[[], None]:
        """Validate a thruster_efficiency (ValueError: the reason); it acts at the next step."""
        w = check_efficiency(value)

        def apply() -> None:
            self._pending_efficiency = w

        return apply

    def tune_ramp(self, value) -> Callable[[], None]:
        """Validate a thruster_efficiency_ramp_s (ValueError: the reason); it acts at once."""
        ramp = check_ramp(value)
        return lambda: setattr(self, 'efficiency_ramp_s', ramp)

    def _inject(self, w: tuple[float, ...], from_current: bool = False) -> None:
        """Give a thruster_efficiency to the plant (next step on), log it, queue its event."""
        ramp = self.efficiency_ramp_s
        t = self.plant.set_efficiency(w, ramp, from_current=from_current)
        self._events.append(event_row(t, w, ramp, SOURCE_PARAMETER))
        self._events.sort(key=lambda row: row[0])
        self.out.log(
            'info',
            f'thruster_efficiency {list(w)} from t = {t:.3f} s'
            + (f', ramp {ramp:g} s' if ramp > 0.0 else ', abrupt')
            + f' (W = scenario W x efficiency; set at t = {self.plant.t:.3f} s)',
        )

    def _publish_events(self) -> None:
        """Publish (and log, for the scenario's) the faults that act from the current step."""
        t = self.plant.t
        while self._events and self._events[0][0] <= t + 1e-9:
            row = self._events.pop(0)
            if row[-1] != SOURCE_PARAMETER:
                ramp = row[5]
                self.out.log(
                    'info',
                    f'scenario fault from t = {row[0]:.3f} s: W -> {list(row[1:5])}'
                    + (f', ramp {ramp:g} s' if ramp > 0.0 else ''),
                )
            self.injected.append(row)
            self.out.fault_event(row)

    # ------------------------------------------------------------------ inputs
    def on_command(self, data: Sequence[float]) -> None:
        """Take one /rov/thrusters/cmd (its data); a malformed one is rejected, counted."""
        if self.finished:
            return
        values = command_forces(data)
        if values is None:
            self.rejected_commands += 1
            if self.throttle.due('rejected', self.wall()):
                self.out.log(
                    'warn',
                    f'rejected thruster command {list(data)!r} (expected 4 finite forces, N); '
                    f'holding {self.command}; {self.rejected_commands} rejected so far',
                )
            return
        self.command = values
        self.commands_received += 1
        self.run.on_command(self, self.schedule.answered(self.plant.t, values))

    # ------------------------------------------------------------------ plant and outputs
    def advance(self) -> None:
        """Do one step (lockstep: and the next ones while no sample of theirs was delivered)."""
        while not (self.plant.done and self.exit_on_complete):
            if self._pending_efficiency is not None:
                w, self._pending_efficiency = self._pending_efficiency, None
                self._inject(w)
            self.plant.step(self.schedule.command(self.plant.t))
            self.publish()
            if not self.run.keeps_stepping(self):
                return

    def publish(self, direct: bool = False) -> None:
        """Send /clock (on its steps), the odometry (through the link unless `direct`), truth."""
        plant = self.plant
        final = plant.done and not self._final_clock_sent
        if final or plant.k % self.clock_every == 0:
            self._final_clock_sent = self._final_clock_sent or final
            self.clock_published += 1
            self.out.clock(plant.t)
        if plant.k % self.odom_every == 0:
            self._publish_sample(direct)
        else:
            self.schedule.expected = 0  # a physics step between samples: the command is held
        if self._events:
            self._publish_events()
        self.published_wall = self.wall()
        if plant.done and self.exit_on_complete and not self.finished:
            self._complete()

    def _publish_sample(self, direct: bool) -> None:
        m = self.plant.measure()
        tr = self.plant.truth()
        if direct:
            self.schedule.expected = 1
            self.out.odometry(m)
        else:
            for sample in self.schedule.outputs(self.plant.t, m.t, m):
                self.out.odometry(sample)
        self.out.truth(
            [
                *tr.x1.tolist(),
                *tr.x2.tolist(),
                *tr.w.tolist(),
                *tr.d.tolist(),
                float(tr.current.vx),
                float(tr.current.vy),
                float(tr.t),
            ]
        )

    def _complete(self) -> None:
        self.finished = True
        self.out.complete()
        link = '' if self.schedule.perfect else f', odometry link {self.schedule.odometry.stats}'
        self.out.log(
            'info',
            f'scenario complete at t = {self.plant.t:.3f} s ({self.plant.k} steps, '
            f'{self.rejected_commands} rejected commands, {self.timeouts} lockstep timeouts'
            f'{link})',
        )

    def report(self, commands_stale: bool) -> tuple[int, str, list[tuple[str, object]]]:
        """Return the 'simulation' status: level, message, values (timeouts since the last)."""
        stale = commands_stale and self.commands_received > 0 and not self.finished
        timeouts = self.timeouts - self.timeouts_reported
        self.timeouts_reported = self.timeouts
        if stale:
            level, message = WARN, 'no thruster command'
        elif timeouts:
            level, message = WARN, f'{timeouts} lockstep timeouts since the last update'
        else:
            level, message = OK, 'finished' if self.finished else 'running'
        items: list[tuple[str, object]] = [
            ('scenario', self.scenario.name),
            ('mode', self.run.name),
            ('sim time (s)', f'{self.plant.t:.3f}'),
            ('steps', self.plant.k),
            ('true w', ', '.join(f'{w:.4f}' for w in self.plant.truth().w)),
            ('rejected commands', self.rejected_commands),
            ('lockstep timeouts', self.timeouts),
        ]
        return level, message, items
