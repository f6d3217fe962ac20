"""The simulator node's step without ROS: lockstep and real-time schedules, faults, commands."""

import math

import pytest
from rov_model.model import ModelParameters, ThrusterParameters
from rov_scenario.scenario import scenario_from_dict
from rov_sim.link_schedule import LinkSchedule
from rov_sim.plant import Plant
from rov_sim.sim_step import Lockstep, OK, Realtime, SimStep, WARN

DT = 1.0 / 200.0
DOC = {
    'name': 'step',
    'duration_s': 0.1,
    'noise': False,
    'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
    'faults': [{'thruster': 3, 't': 0.05, 'kind': 'abrupt', 'w': 0.7}],
}


class Sent:
    """An outbox that keeps what the step sends, in order."""

    def __init__(self) -> None:
        self.items: list[tuple[str, object]] = []
        for kind in ('clock', 'odometry', 'truth', 'fault_event', 'info', 'warn'):
            setattr(self, kind, lambda v, kind=kind: self.items.append((kind, v)))
        self.diagnostics = lambda: self.items.append(('diagnostics', None))
        self.complete = lambda: self.items.append(('complete', None))

    def log(self, level: str, text: str) -> None:
        self.items.append((level, text))

    def of(self, kind: str) -> list:
        return [v for k, v in self.items if k == kind]


class Wall:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def make(run, doc=DOC, odom_every=1, clock_every=10):
    scenario = scenario_from_dict(doc)
    plant = Plant(
        ModelParameters.from_yaml(), ThrusterParameters.from_yaml(), scenario, seed=0, dt=DT
    )
    idle = [0.0] * 4
    sent, wall = Sent(), Wall()
    sim = SimStep(
        plant,
        scenario,
        LinkSchedule.for_scenario(scenario, 0, idle),
        run,
        sent,
        wall,
        idle,
        odom_every=odom_every,
        clock_every=clock_every,
        exit_on_complete=True,
        log_throttle_s=1.0,
    )
    return sim, sent, wall


def test_lockstep_steps_on_each_answer_and_publishes_the_faults_as_they_act():
    sim, sent, _ = make(Lockstep(0.5))
    sim.publish(direct=True)
    assert len(sent.of('odometry')) == 1 and sent.of('clock') == [0.0]
    sim.run.on_startup(sim)
    assert len(sent.of('odometry')) == 2  # step 0 again: no command yet
    for _ in range(5):
        sim.on_command([1.0, 0.0, 0.0, 0.0])
    assert sim.plant.k == 5 and not sim.finished
    assert sent.of('fault_event') == []
    while not sim.finished:
        sim.on_command([1.0, 0.0, 0.0, 0.0])
    assert sim.plant.done
    row = sent.of('fault_event')[0]
    assert row[0] == pytest.approx(0.05) and row[1:5] == (1.0, 1.0, 0.7, 1.0)
    assert sent.of('complete') and sim.injected == [row]
    sim.on_command([1.0, 0.0, 0.0, 0.0])  # after the end: ignored
    assert sim.commands_received == round(0.1 / DT)


def test_a_malformed_command_is_rejected_and_the_last_one_held():
    sim, sent, wall = make(Lockstep(0.5))
    sim.publish(direct=True)
    sim.on_command([1.0, 2.0, 3.0, 4.0])
    sim.on_command([1.0, math.nan, 0.0, 0.0])
    sim.on_command([1.0])
    assert sim.rejected_commands == 2 and sim.command == [1.0, 2.0, 3.0, 4.0]
    assert len(sent.of('warn')) == 1  # throttled
    wall.t = 2.0
    sim.on_command([1.0])
    assert len(sent.of('warn')) == 2 and sim.plant.k == 1


def test_a_lockstep_timeout_steps_with_the_command_held():
    sim, sent, wall = make(Lockstep(0.5))
    sim.publish(direct=True)
    sim.run.on_watchdog(sim)
    assert sim.timeouts == 0  # no command yet: the start-up re-publication's job
    sim.on_command([1.0, 0.0, 0.0, 0.0])
    wall.t = 0.6
    sim.run.on_watchdog(sim)
    assert sim.timeouts == 1 and sim.plant.k == 2 and sent.of('diagnostics')
    level, message, _ = sim.report(commands_stale=False)
    assert level == WARN and '1 lockstep timeouts' in message
    assert sim.report(commands_stale=False)[0] == OK


def test_realtime_steps_on_the_tick_only():
    sim, sent, _ = make(Realtime())
    sim.publish(direct=True)
    sim.on_command([1.0, 0.0, 0.0, 0.0])
    assert sim.plant.k == 0
    sim.run.on_tick(sim)
    assert sim.plant.k == 1 and dict(sim.report(False)[2])['mode'] == 'realtime'


def test_a_lower_odometry_rate_advances_between_samples_at_once():
    sim, sent, _ = make(Lockstep(0.5), odom_every=4)
    sim.publish(direct=True)
    sim.on_command([1.0, 0.0, 0.0, 0.0])
    assert sim.plant.k == 4 and len(sent.of('odometry')) == 2


def test_thruster_efficiency_acts_from_the_next_step_and_is_refused_when_wrong():
    sim, sent, _ = make(Lockstep(0.5))
    with pytest.raises(ValueError, match='thruster_efficiency'):
        sim.start_efficiency([1.0, 2.0, 1.0, 1.0], 0.0)
    with pytest.raises(ValueError):
        sim.tune_efficiency([1.0, 1.0])
    sim.tune_ramp(0.0)()
    sim.publish(direct=True)
    sim.tune_efficiency([0.5, 1.0, 1.0, 1.0])()
    assert not sent.of('fault_event')
    sim.on_command([0.0] * 4)
    assert any('thruster_efficiency [0.5, 1.0, 1.0, 1.0]' in t for t in sent.of('info'))
    assert sent.of('fault_event')[0][1:5] == (0.5, 1.0, 1.0, 1.0)
