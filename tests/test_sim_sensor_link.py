"""
Timing faults (rov_sim.sensor_link).

per-sample decisions, deterministic under a seed; the closed loop behind them gives the paper's
decisions.
"""

import math
from pathlib import Path
import sys

import numpy as np
import pytest
from rov_scenario.scenario import ControllerTiming, load_scenario, OdometryTiming
from rov_sim.sensor_link import CommandLink, SensorLink
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'scripts'))
import closed_loop  # noqa: E402, I100 (after the sys.path entry for closed_loop)

DT = 0.005
STAMPS = np.arange(20000) * DT


def fates(link):
    return [link.decide(t) for t in STAMPS]


def test_a_perfect_link_delivers_every_sample_at_once_in_order():
    link = SensorLink(OdometryTiming(), seed=0)
    assert link.perfect
    for t in STAMPS[:100]:
        link.send(t, t)
        assert link.receive(t) == [t]


def test_random_loss_and_bursts_at_their_rates():
    timing = OdometryTiming(dropout_rate=0.2, burst_rate_hz=0.5, burst_length_s=0.05)
    out = fates(SensorLink(timing, seed=1))
    random_lost = sum(d.cause == 'random' for d in out)
    burst_lost = [d.stamp for d in out if d.cause == 'burst']
    duration = STAMPS[-1]
    # binomial: 20 % of the samples outside bursts, within 4 standard deviations
    kept_out_of_bursts = len(out) - len(burst_lost)
    assert abs(random_lost - 0.2 * kept_out_of_bursts) < 4 * math.sqrt(kept_out_of_bursts * 0.16)
    starts = [t for i, t in enumerate(burst_lost) if i == 0 or t - burst_lost[i - 1] > DT * 1.5]
    assert abs(len(starts) - 0.5 * duration) < 4 * math.sqrt(0.5 * duration)  # Poisson
    runs = np.split(np.array(burst_lost), np.flatnonzero(np.diff(burst_lost) > 1.5 * DT) + 1)
    assert 9.5 <= np.median([len(r) for r in runs]) <= 11  # 50 ms = 10 samples (runs may touch)


def test_latency_jitter_and_reordering():
    timing = OdometryTiming(
        latency_s=0.003, jitter_s=0.002, reorder_rate=0.05, reorder_delay_s=0.012
    )
    link = SensorLink(timing, seed=2)
    received = []
    for t in STAMPS[:4000]:
        d = link.send(t, t)
        assert not d.dropped and t + 0.003 <= d.arrival <= t + 0.003 + 0.002 + (
            0.012 if d.reordered else 0.0
        )
        received += link.receive(t)
    assert len(received) < 4000 and sorted(received) == list(STAMPS[: len(received)])  # none lost
    late = sum(1 for i in range(1, len(received)) if received[i] < received[i - 1])
    assert abs(late - 0.05 * len(received)) < 4 * math.sqrt(len(received) * 0.05)
    assert link.stats.held_back > 0


def test_deterministic_under_a_seed_and_one_setting_does_not_reshuffle_another():
    timing = OdometryTiming(dropout_rate=0.2, jitter_s=0.002)
    a, b = fates(SensorLink(timing, seed=5)), fates(SensorLink(timing, seed=5))
    assert a == b
    assert a != fates(SensorLink(timing, seed=6))
    more_jitter = fates(SensorLink(OdometryTiming(dropout_rate=0.2, jitter_s=0.004), seed=5))
    assert [d.dropped for d in a] == [d.dropped for d in more_jitter]


def test_a_gap_loses_its_samples_and_a_stall_delivers_its_backlog_at_once_in_order():
    timing = OdometryTiming(gaps=((1.0, 1.2),), stalls=((0.0, 0.8),))
    link = SensorLink(timing, seed=3)
    assert not link.perfect
    arrived = {}
    for t in STAMPS[:400]:
        d = link.send(t, t)
        assert d.dropped == (1.0 <= t < 1.2) and (not d.dropped or d.cause == 'gap')
        for got in link.receive(t):
            arrived.setdefault(round(t, 9), []).append(got)
    # the 160 samples of the first 0.8 s arrive together, in order, at the first step after it
    assert arrived[0.8] == list(STAMPS[:161]) and min(arrived) == 0.8
    assert all(len(v) == 1 for k, v in arrived.items() if k != 0.8)
    delivered = [x for v in arrived.values() for x in v]
    assert len(delivered) == 400 - 40 and link.stats.dropped_gap == 40
    assert link.stats.stalled == 160
    # the same draws with or without the scheduled faults (one does not reshuffle another)
    plain = fates(SensorLink(OdometryTiming(dropout_rate=0.1), seed=3))
    both = fates(SensorLink(OdometryTiming(dropout_rate=0.1, stalls=((0.0, 0.8),)), seed=3))
    assert [d.dropped for d in plain] == [d.dropped for d in both]


def test_gaps_and_stalls_from_a_scenario_and_their_errors():
    from rov_scenario.scenario import scenario_from_dict, ScenarioError

    doc = yaml.safe_load(
        (
            Path(__file__).resolve().parents[1]
            / 'src/rov_scenario/rov_scenario/scenarios/nominal.yaml'
        )
        .read_text()
    )
    doc['timing'] = {
        'odometry': {
            'gaps': [{'t': 20.0, 'length_s': 0.2}],
            'stalls': [{'t': 0.0, 'length_s': 0.8}],
        }
    }
    odo = scenario_from_dict(doc).timing.odometry
    assert odo.gaps == ((20.0, 20.2),) and odo.stalls == ((0.0, 0.8),) and not odo.perfect
    for bad, needle in (
        ({'gaps': {'t': 1.0}}, 'a list of'),
        ({'gaps': [{'t': 1.0}]}, r'timing.odometry.gaps\[0\]'),
        ({'stalls': [{'t': 1.0, 'length_s': 0.0}]}, 'a duration > 0 s'),
        ({'stalls': [{'t': -1.0, 'length_s': 0.5}]}, 'a time >= 0 s'),
    ):
        doc['timing'] = {'odometry': bad}
        with pytest.raises(ScenarioError, match=needle):
            scenario_from_dict(doc)


def test_late_commands_arrive_late_and_in_order():
    link = CommandLink(ControllerTiming(command_delay_s=0.01, command_jitter_s=0.004), seed=0)
    assert link.command_at(0.0) is None
    arrivals = [link.send(k * DT, k) for k in range(200)]
    assert all(a >= k * DT + 0.01 for k, a in enumerate(arrivals)) and arrivals == sorted(arrivals)
    assert link.command_at(0.0099) is None and link.command_at(0.0145) == 0
    assert link.command_at(2.0) == 199
    ideal = CommandLink(ControllerTiming(), seed=0)
    assert ideal.perfect and ideal.send(0.5, 'u') == 0.5 and ideal.command_at(0.5) == 'u'


def paper_decisions(summary):
    phases = summary['afd_phases']
    assert [ph['decision'] for ph in phases] == ['disturbance', 'fault', 'fault']
    c1, c2, c3 = phases
    assert 30.0 <= c1['t_detect'] <= 60.0 and c1['w_hat'] == [1.0, 1.0, 1.0, 1.0]
    assert c2['t_detect'] > 70.0 and c2['isolated_thruster'] == 3
    assert c2['w_hat'][2] == pytest.approx(0.7, abs=0.05)
    assert c3['t_detect'] > 110.0 and c3['isolated_thruster'] == 2
    assert c3['w_hat'][1] == pytest.approx(0.4, abs=0.05)
    assert summary['w_hat_final'][0] == summary['w_hat_final'][3] == 1.0
    assert all(ph['tries'] == 1 for ph in phases)


@pytest.mark.slow
@pytest.mark.parametrize('scenario', ['paper_lossy', 'paper_late'])
def test_closed_loop_on_real_timing_gives_the_papers_decisions(scenario):
    sc = load_scenario(scenario)
    assert not sc.timing.odometry.perfect
    paper_decisions(closed_loop.run(scenario, 0))


def test_closed_loop_repeats_an_injection_whose_window_lost_its_samples(tmp_path, monkeypatch):
    """
    A link that loses 70 % of the samples from 44 s to 50 s (the C1 phase's isolation window).

    The supervisor repeats the injection, the repeat decides (disturbance, as in the paper).
    """
    doc = yaml.safe_load(
        (
            Path(closed_loop.__file__).parents[1]
            / 'src'
            / 'rov_scenario'
            / 'rov_scenario'
            / 'scenarios'
            / 'paper.yaml'
        ).read_text()
    )
    doc['name'] = 'paper_starved'
    doc['duration_s'] = 65.0
    path = tmp_path / 'paper_starved.yaml'
    path.write_text(yaml.safe_dump(doc))
    original = SensorLink.decide

    def starved(self, stamp):
        d = original(self, stamp)
        if 44.0 <= stamp < 50.0 and (round(stamp / DT) % 10) < 7:
            return type(d)(stamp, True, 'test')
        return d

    monkeypatch.setattr(SensorLink, 'decide', starved)
    # the closed loop skips the link of a scenario without timing faults: this one has its own
    monkeypatch.setattr(OdometryTiming, 'perfect', property(lambda self: False))
    s = closed_loop.run(str(path), 0)
    assert len(s['afd_phases']) == 1
    c1 = s['afd_phases'][0]
    assert c1['tries'] == 2 and c1['decision'] == 'disturbance' and max(c1['r']) < 7.0e-4
    assert c1['t_start'] == pytest.approx(c1['t_detect'] + 8.0 + 10.0, abs=0.1)  # the repeat's t0
