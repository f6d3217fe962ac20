"""The supervisor's state machine on scripted residual and isolation inputs."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_supervisor
from rov_fdd.supervisor import Phase, Supervisor
from test_fdd_support import DT, FDD

SETTLE = FDD['supervisor.settle_s']
DURATION = FDD['afd.duration_s']


class Script:
    """Feeds residual samples at 200 Hz; `level(t)` gives ||Xi xi_eq||, the threshold is 400 N."""

    def __init__(self, sup: Supervisor):
        self.sup = sup
        self.k = 0
        self.commands = []
        self.phases = []

    def run(self, until, level, valid=lambda t: True, on_deciding=None):
        while self.k * DT < until - 1e-9:
            t = self.k * DT
            self.k += 1
            out = self.sup.step(t, level(t), 400.0, valid(t))
            if self.sup.waiting_for_isolation:
                assert out == []
                if on_deciding is not None:
                    out = on_deciding(self.sup, t)
            self.commands.extend(out)
            self.phases.append((t, self.sup.phase))


def disturbance(sup, t):
    return sup.on_isolation(
        sup.current_t0, 'disturbance', [1e-4, 2e-4, 1e-4], None, sup.w_hat, True
    )


def fault_on_3(sup, t):
    w = sup.w_hat.copy()
    w[2] = 0.7
    return sup.on_isolation(sup.current_t0, 'fault', [3e-4, 2e-3, 3e-3], 3, w, True)


def test_full_cycle_detect_settle_inject_decide_resume_and_commands():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(40.0, lambda t: 800.0 if 10.0 <= t < 25.0 else 100.0, on_deciding=disturbance)
    assert len(sup.phases) == 1
    ph = sup.phases[0]
    assert ph.t_detect == pytest.approx(10.0 + FDD['supervisor.persistence_s'], abs=2 * DT)
    assert ph.t_start == pytest.approx(ph.t_detect + SETTLE, abs=2 * DT)
    assert ph.t_end == pytest.approx(ph.t_start + DURATION, abs=2 * DT)
    assert ph.decision == 'disturbance' and ph.w_hat == [1.0, 1.0, 1.0, 1.0]
    # one command per residual sample, in order, answering its stamp
    assert [c.stamp for c in s.commands] == pytest.approx([k * DT for k in range(len(s.commands))])
    by_t = {round(c.stamp, 6): c for c in s.commands}
    assert not by_t[round(5.0, 6)].hold
    c = by_t[round(ph.t_start + 1.0, 6)]
    assert c.hold and c.afd_active and c.t0 == ph.t_start
    assert (c.amplitude, c.frequency, c.duration) == (
        FDD['afd.amplitude_n'],
        FDD['afd.frequency_hz'],
        DURATION,
    )
    assert (
        by_t[round(ph.t_detect + 1.0, 6)].hold and not by_t[round(ph.t_detect + 1.0, 6)].afd_active
    )
    assert not by_t[round(ph.t_end + 0.5, 6)].hold
    # the residual stayed high until 25 s: no second phase (detection re-armed only after it fell)
    events = [e.message for e in sup.drain_events()]
    assert any('re-armed' in m for m in events)
    assert sum('nominal -> detected' in m for m in events) == 1


def test_persistent_disturbance_gives_one_phase_then_rearms_and_detects_again():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(
        80.0,
        lambda t: 800.0 if (10.0 <= t < 40.0 or t >= 60.0) else 100.0,
        on_deciding=disturbance,
    )
    assert len(sup.phases) == 2
    assert sup.phases[1].t_detect == pytest.approx(
        60.0 + FDD['supervisor.persistence_s'], abs=2 * DT
    )


def test_fault_identification_publishes_w_hat_once_and_holds_for_identify_hold():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(40.0, lambda t: 900.0 if 20.0 <= t < 34.0 else 100.0, on_deciding=fault_on_3)
    ph = sup.phases[0]
    assert ph.decision == 'fault' and ph.isolated_thruster == 3
    assert ph.w_hat == [1.0, 1.0, 0.7, 1.0]
    np.testing.assert_allclose(sup.take_w_hat_update(), [1.0, 1.0, 0.7, 1.0])
    assert sup.take_w_hat_update() is None
    identifying = [t for t, p in s.phases if p is Phase.IDENTIFYING]
    assert identifying and identifying[-1] - identifying[0] == pytest.approx(
        FDD['supervisor.identify_hold_s'], abs=2 * DT
    )
    resume = {round(c.stamp, 6): c for c in s.commands}
    assert (
        resume[round(identifying[0], 6)].hold and not resume[round(identifying[-1] + DT, 6)].hold
    )


def test_fault_during_the_hold_of_a_disturbance_phase():
    """A fault appears while the vehicle is held for a disturbance: the same phase diagnoses it."""
    sup = build_supervisor(FDD)
    s = Script(sup)
    # disturbance from 10 s; at 12 s (during the settle hold) a fault adds to it; the script's
    # residual stays high, so it ends before the re-arm bound rearm_max_s after the release (29.1
    # s) would start a new phase
    s.run(
        29.1 + FDD['supervisor.rearm_max_s'] - 1.0,
        lambda t: 100.0 if t < 10.0 else (700.0 if t < 12.0 else 1200.0),
        on_deciding=fault_on_3,
    )
    assert len(sup.phases) == 1
    assert sup.phases[0].decision == 'fault' and sup.phases[0].isolated_thruster == 3
    assert sup.w_hat[2] == 0.7


def test_new_fault_on_top_of_a_persistent_disturbance_rearms_on_the_rise():
    sup = build_supervisor(FDD)
    s = Script(sup)
    rise = FDD['supervisor.rearm_rise_n']
    s.run(60.0, lambda t: 800.0 if t < 40.0 else 800.0 + rise + 200.0, on_deciding=disturbance)
    assert len(sup.phases) == 2 and sup.phases[1].t_detect >= 40.0


def test_deferral_buffers_samples_until_the_isolation_result():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(5.0 + SETTLE + DURATION + 0.6, lambda t: 800.0 if t >= 5.0 else 100.0)
    assert sup.waiting_for_isolation
    n_buffered = s.k - len(s.commands)
    assert n_buffered > 0
    out = sup.on_isolation(sup.current_t0 + 1.0, 'fault', [1, 1, 1], 3, [1, 1, 0.7, 1], True)
    assert out == [] and sup.waiting_for_isolation  # a result for another phase is ignored
    out = disturbance(sup, 0.0)
    assert len(out) == n_buffered and not sup.waiting_for_isolation
    assert [c.stamp for c in out] == pytest.approx([k * DT for k in range(len(s.commands), s.k)])


TRIES = FDD['supervisor.afd_tries']


def invalid_window(sup, t):
    return sup.on_isolation(
        sup.current_t0,
        None,
        [2e-4, 1e-4, 1e-4],
        None,
        sup.w_hat,
        False,
        'isolation window invalid: 310 of 800 samples',
    )


def test_an_invalid_window_is_repeated_then_the_decision_is_invalid():
    sup = build_supervisor(FDD)
    s = Script(sup)
    t_detect = 5.0 + FDD['supervisor.persistence_s']
    s.run(
        t_detect + SETTLE + TRIES * DURATION + 5.0,
        lambda t: 800.0 if t >= 5.0 else 100.0,
        on_deciding=invalid_window,
    )
    assert TRIES >= 2 and len(sup.phases) == 1
    ph = sup.phases[0]
    assert ph.decision == 'invalid' and ph.tries == TRIES and '310 of 800' in ph.reason
    assert (
        ph.isolated_thruster is None
        and np.all(sup.w_hat == 1.0)
        and sup.take_w_hat_update() is None
    )
    d = ph.as_dict()
    assert d['decision'] == 'invalid' and d['tries'] == TRIES and d['reason'] == ph.reason
    # each retry injects again at once, from the sample the invalid result answered
    starts = sorted({c.t0 for c in s.commands if c.afd_active})
    assert len(starts) == TRIES
    np.testing.assert_allclose(np.diff(starts), DURATION, atol=2 * DT)
    assert ph.t_start == pytest.approx(starts[-1]) and ph.t_resume >= starts[-1] + DURATION - DT
    events = sup.drain_events()
    retries = [e for e in events if e.code == 'afd_retry']
    assert len(retries) == TRIES - 1 and all(
        e.level == 'warn' and '310 of 800' in e.message for e in retries
    )
    final = [e for e in events if e.code == 'afd_invalid']
    assert len(final) == 1 and final[0].level == 'error'
    assert s.k == len(s.commands)  # every residual sample answered


def test_a_repeated_injection_that_decides_ends_the_phase_with_that_decision():
    sup = build_supervisor(FDD)
    s = Script(sup)
    answers = iter([invalid_window, fault_on_3])
    s.run(
        60.0,
        lambda t: 800.0 if 5.0 <= t < 30.0 else 100.0,
        on_deciding=lambda sup, t: next(answers)(sup, t),
    )
    ph = sup.phases[0]
    assert ph.decision == 'fault' and ph.isolated_thruster == 3 and ph.tries == 2
    assert sup.w_hat[2] == 0.7


def test_isolation_timeout_is_an_invalid_result_and_never_changes_w_hat():
    sup = build_supervisor(FDD)
    s = Script(sup)
    timeout = FDD['supervisor.decision_timeout_s']
    s.run(
        5.0 + SETTLE + TRIES * (DURATION + timeout + 0.1) + 1.0,
        lambda t: 800.0 if t >= 5.0 else 100.0,
    )
    assert not sup.waiting_for_isolation and sup.phases[0].decision == 'invalid'
    assert sup.phases[0].tries == TRIES and 'no isolation result' in sup.phases[0].reason
    assert any(
        e.level == 'error' and 'no isolation result' in e.message for e in sup.drain_events()
    )
    assert s.k == len(s.commands) and np.all(sup.w_hat == 1.0)


def test_a_fault_that_is_not_identified_repeats_the_injection_then_stays_unidentified():
    """
    R over c3 without a consistent fault: the held vehicle is injected again.

    R over c3 without a consistent fault (a current change ending in the window, issue 15 run 57's
    kind; a fault beginning inside the injection): the held vehicle is injected again, up to
    afd_tries in all.
    """
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(
        5.0 + SETTLE + TRIES * DURATION + 2.0,
        lambda t: 800.0 if t >= 5.0 else 100.0,
        on_deciding=lambda sup, t: sup.on_isolation(
            sup.current_t0, 'fault', [1e-2] * 3, None, sup.w_hat, True, 'not identified'
        ),
    )
    ph = sup.phases[0]
    # after the last try: 'invalid' (a disturbance at f or several faults), never a guess
    assert ph.decision == 'invalid' and ph.tries == TRIES and sup.take_w_hat_update() is None
    assert ph.isolated_thruster is None and 'not identified' in ph.reason
    assert len(ph.invalid_reasons) == TRIES and all(
        'not identified' in r for r in ph.invalid_reasons
    )
    # the repeat that decides 'disturbance' (the disturbance is over) ends the phase so
    sup2 = build_supervisor(FDD)
    answers = iter([('fault', None), ('disturbance', None)])

    def answer(sup, t):
        decision, thruster = next(answers)
        return sup.on_isolation(
            sup.current_t0, decision, [1e-2] * 3, thruster, sup.w_hat, True, 'not identified'
        )

    Script(sup2).run(
        5.0 + SETTLE + 2 * DURATION + 2.0,
        lambda t: 800.0 if 5.0 <= t < 20.0 else 100.0,
        on_deciding=answer,
    )
    assert sup2.phases[0].decision == 'disturbance' and sup2.phases[0].tries == 2


def test_one_try_keeps_the_old_behaviour_and_old_calls_work():
    """The positional constructor of before (no warm-up, one try) still works."""
    sup = Supervisor([1.0] * 4, 500.0, 0.5, DURATION, SETTLE, 1.0, 0.1, 1.0, 10.0, 300.0, 1.0)
    s = Script(sup)
    s.run(40.0, lambda t: 800.0 if t >= 0.5 else 100.0, on_deciding=invalid_window)
    assert sup.phases[0].t_detect == pytest.approx(0.6, abs=2 * DT)  # no warm-up
    assert sup.phases[0].decision == 'invalid' and sup.phases[0].tries == 1


def test_warmup_from_the_first_stamp_on_a_vehicle_clock():
    """
    Stamps from a wall clock (1.7e9 s).

    a residual over the threshold from the start is not a detection until warmup_s after the
    first sample; after invalid samples the warm-up starts again.
    """
    warm = FDD['detection.warmup_s']
    t0 = 1.7e9
    sup = build_supervisor(FDD)
    first = None
    for k in range(int((warm + 2.0) / DT)):
        sup.step(t0 + k * DT, 800.0, 400.0, True)
        if sup.phases and first is None:
            first = sup.phases[0].t_detect
    assert first is not None
    assert first - t0 == pytest.approx(warm + FDD['supervisor.persistence_s'], abs=2 * DT)
    sup = build_supervisor(FDD)
    t = t0
    for k in range(int((warm + 1.0) / DT)):
        t = t0 + k * DT
        sup.step(t, 100.0, 400.0, True)
    sup.step(t + DT, math.nan, 400.0, False)
    restart = t + 2 * DT
    for k in range(int((warm - 0.5) / DT)):
        sup.step(restart + k * DT, 800.0, 400.0, True)
    assert sup.phases == []
    for k in range(int((warm - 0.5) / DT), int((warm + 1.0) / DT)):
        sup.step(restart + k * DT, 800.0, 400.0, True)
    assert len(sup.phases) == 1
    assert sup.phases[0].t_detect - restart == pytest.approx(
        warm + FDD['supervisor.persistence_s'], abs=2 * DT
    )


def test_a_gap_in_the_residual_stamps_restarts_the_warm_up():
    """
    A gap over detection.max_gap_s is a restart of the detector's observer.

    On a busy host the detector's invalid sample that marks its restart can be lost on the way;
    the gap in the stamps it leaves is enough: no detection for warmup_s after it. A gap up to
    max_gap_s (a lost sample or a few) changes nothing.
    """
    warm, gap = FDD['detection.warmup_s'], FDD['detection.max_gap_s']
    persist = FDD['supervisor.persistence_s']
    sup = build_supervisor(FDD)
    t = 0.0
    for k in range(int((warm + 1.0) / DT)):
        t = k * DT
        sup.step(t, 100.0, 400.0, True)
    short = t + gap  # not over max_gap_s: detection stays armed
    for k in range(int(1.0 / DT)):
        sup.step(short + k * DT, 800.0, 400.0, True)
    assert len(sup.phases) == 1
    assert sup.phases[0].t_detect - short == pytest.approx(persist, abs=2 * DT)
    sup = build_supervisor(FDD)
    for k in range(int((warm + 1.0) / DT)):
        t = k * DT
        sup.step(t, 100.0, 400.0, True)
    restart = t + gap + 0.05
    for k in range(int((warm - 0.5) / DT)):
        sup.step(restart + k * DT, 800.0, 400.0, True)
    assert sup.phases == []
    assert any('without a residual sample' in e.message for e in sup.drain_events())
    for k in range(int((warm - 0.5) / DT), int((warm + 1.0) / DT)):
        sup.step(restart + k * DT, 800.0, 400.0, True)
    assert len(sup.phases) == 1
    assert sup.phases[0].t_detect - restart == pytest.approx(warm + persist, abs=2 * DT)


def test_invalid_residual_never_detects_and_is_reported():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(
        20.0, lambda t: 5000.0 if 5.0 <= t < 10.0 else 100.0, valid=lambda t: not (5.0 <= t < 10.0)
    )
    assert sup.phases == []
    events = sup.drain_events()
    assert sum(e.level == 'error' for e in events) == 1
    assert any('resumed' in e.message for e in events)
    s.run(21.0, lambda t: math.nan)
    assert sup.phases == [] and not sup.input_ok


def test_bad_configuration_is_rejected():
    with pytest.raises(ValueError):
        Supervisor([1.0, 1.0, 0.0, 1.0], 500.0, 0.5, 10.0, 3.0, 1.0, 0.1, 1.0, 10.0, 300.0, 1.0)
    with pytest.raises(ValueError):
        Supervisor([1.0] * 4, 500.0, 0.5, -10.0, 3.0, 1.0, 0.1, 1.0, 10.0, 300.0, 1.0)
    with pytest.raises(ValueError, match='rearm_rise_window_s'):
        Supervisor(
            [1.0] * 4,
            500.0,
            0.5,
            10.0,
            3.0,
            1.0,
            0.1,
            1.0,
            10.0,
            300.0,
            1.0,
            rearm_rise_window_s=0.0,
        )


def test_no_rearm_while_the_vehicle_re_accelerates_after_the_release():
    """
    C1-like: no re-arm while the vehicle re-accelerates.

    The residual of a drag-borne disturbance vanishes while held and grows back with speed over
    the resume ramp: under the threshold for a few seconds (the under rule waits rearm_delay_s)
    and a rise slower than rearm_rise_n in rearm_rise_window_s (the rise rule does not fire).
    """
    sup = build_supervisor(FDD)
    s = Script(sup)
    t_resume = 10.0 + FDD['supervisor.persistence_s'] + SETTLE + DURATION
    ramp_s = 0.8 * FDD['supervisor.rearm_delay_s']
    # the growth over one rise window stays under the rise that re-arms
    assert 700.0 / ramp_s * FDD['supervisor.rearm_rise_window_s'] < FDD['supervisor.rearm_rise_n']
    t_gone = (
        t_resume + FDD['supervisor.rearm_max_s'] - 2.0
    )  # the disturbance ends before the re-arm bound

    def level(t):
        if t < 10.0 or t >= t_gone:
            return 100.0
        if t < t_resume:
            return 800.0
        return 100.0 + 700.0 * min(1.0, (t - t_resume) / ramp_s)

    s.run(t_gone + 10.0, level, on_deciding=disturbance)
    assert len(sup.phases) == 1
    assert any('re-armed' in e.message and e.t > t_gone for e in sup.drain_events())


def test_requested_afd_phase_without_detection():
    sup = build_supervisor(FDD)
    sup.detection_enabled = False
    sup.request_afd(3.0)
    s = Script(sup)
    s.run(3.0 + SETTLE + DURATION + 1.0, lambda t: 5000.0, on_deciding=disturbance)
    assert len(sup.phases) == 1 and sup.phases[0].t_detect == pytest.approx(3.0)
    assert sup.phases[0].decision == 'disturbance'


def test_a_fault_in_the_rearm_blackout_is_detected_on_its_rise():
    """
    Issue 15: faults after a phase's release, before the re-arm.

    Run 54 of `campaign --runs 200 --seed 1` (fault_in_rearm): the fault lands after the
    disturbance decision; the residual then stays ~1300 N over the threshold, never under it.
    With the rise measured against a reference taken at the end of rearm_delay_s (the fault
    already in it) detection waited for the rearm_max_s bound: 150 of the 188 abrupt faults
    detected later than 2 s in `campaign --runs 1000 --seed 1` (f9b4afa0b7639276) began in the
    20 s after a release. The rise over the window's minimum re-arms within persistence_s.
    """
    sup = build_supervisor(FDD)
    s = Script(sup)
    t_resume = 10.0 + FDD['supervisor.persistence_s'] + SETTLE + DURATION
    t_fault = t_resume + 0.5 * FDD['supervisor.rearm_delay_s']
    s.run(
        t_resume + FDD['supervisor.rearm_max_s'] + 5.0,
        lambda t: 100.0 if t < 10.0 else (800.0 if t < t_fault else 1700.0),
        on_deciding=disturbance,
    )
    assert len(sup.phases) == 2
    assert sup.phases[1].t_detect == pytest.approx(
        t_fault + FDD['supervisor.persistence_s'], abs=3 * DT
    )


def test_a_fault_on_the_regrowth_after_a_release_rearms_the_regrowth_alone_does_not():
    """
    A decided disturbance grows back with speed at 1.5 rearm_rise_n per window: no re-arm.

    Campaign seed 1 run 128 (fault_in_disturbance): with the rise taken over the minimum of the
    last 2 s a current change growing back after the release re-armed detection 7 s after it, and
    the extra phase named a healthy thruster. The rule compares the change over the last window
    with the change over the window before, so a steady growth does not re-arm and a fault's step
    on top of it does.
    """
    rise, w = FDD['supervisor.rearm_rise_n'], FDD['supervisor.rearm_rise_window_s']
    t_resume = 10.0 + FDD['supervisor.persistence_s'] + SETTLE + DURATION
    k = 1.5 * rise / w  # N/s, after a smooth start (a quadratic over the first 2 s)

    def regrowth(t):
        tau = t - t_resume
        return min(3000.0, k * tau * tau / 4.0 if tau < 2.0 else k * (tau - 1.0))

    def run(step_at):
        sup = build_supervisor(FDD)
        Script(sup).run(
            t_resume + FDD['supervisor.rearm_max_s'] + 2.0,
            lambda t: (
                100.0
                if t < 10.0
                else 800.0
                if t < t_resume
                else 100.0 + regrowth(t) + (1.2 * rise if t >= step_at else 0.0)
            ),
            on_deciding=disturbance,
        )
        return sup.phases

    alone = run(math.inf)
    assert len(alone) == 2  # the second from the rearm_max_s bound
    assert alone[1].t_detect == pytest.approx(
        t_resume + FDD['supervisor.rearm_max_s'] + FDD['supervisor.persistence_s'], abs=3 * DT
    )
    t_fault = t_resume + 4.0
    with_fault = run(t_fault)
    assert len(with_fault) == 2
    assert with_fault[1].t_detect == pytest.approx(
        t_fault + FDD['supervisor.persistence_s'], abs=3 * DT
    )


def test_a_slow_rise_in_the_rearm_period_rearms_at_the_bound():
    """An incipient change over the release (no step, never under): the rearm_max_s bound."""
    sup = build_supervisor(FDD)
    s = Script(sup)
    t_resume = 10.0 + FDD['supervisor.persistence_s'] + SETTLE + DURATION
    slope = 0.5 * FDD['supervisor.rearm_rise_n'] / FDD['supervisor.rearm_rise_window_s']
    s.run(
        t_resume + FDD['supervisor.rearm_max_s'] + 5.0,
        lambda t: 100.0 if t < 10.0 else 800.0 + slope * max(0.0, t - t_resume),
        on_deciding=disturbance,
    )
    assert len(sup.phases) == 2
    assert sup.phases[1].t_detect == pytest.approx(
        t_resume + FDD['supervisor.rearm_max_s'] + FDD['supervisor.persistence_s'], abs=3 * DT
    )
    # without the bound the slow rise is never seen
    old = build_supervisor({**FDD, 'supervisor.rearm_max_s': math.inf})
    Script(old).run(
        t_resume + FDD['supervisor.rearm_max_s'] + 5.0,
        lambda t: 100.0 if t < 10.0 else 800.0 + slope * max(0.0, t - t_resume),
        on_deciding=disturbance,
    )
    assert len(old.phases) == 1


def test_a_failed_thruster_is_taken_and_stops_afd():
    """
    w_hat_i = 0 (a total failure) is a valid identification.

    a later detection decides 'invalid' at once, without holding the vehicle: null(B W_hat) =
    span(e_i) holds no injection exciting the other three.
    """
    sup = build_supervisor(FDD)
    s = Script(sup)

    def failed_3(sup, t):
        w = sup.w_hat.copy()
        w[2] = 0.0
        return sup.on_isolation(sup.current_t0, 'fault', [3e-4, 2e-3, 3e-3], 3, w, True)

    s.run(
        60.0, lambda t: 900.0 if (10.0 <= t < 25.0 or t >= 50.0) else 100.0, on_deciding=failed_3
    )
    assert sup.phases[0].decision == 'fault' and sup.phases[0].w_hat == [1.0, 1.0, 0.0, 1.0]
    assert not sup.afd_possible
    second = sup.phases[1]
    assert (
        second.decision == 'invalid' and 'failed' in second.reason and math.isnan(second.t_start)
    )
    late = [c for c in s.commands if c.stamp > second.t_detect]
    assert late and not any(c.hold or c.afd_active for c in late)
    assert any(e.code == 'afd_unavailable' for e in sup.drain_events())


def test_a_scheduled_test_starts_a_phase_after_that_long_armed_without_one():
    """supervisor.scheduled_s: a phase with no detection once armed that long; 0 (paper): none."""
    quiet = lambda t: 100.0  # noqa: E731 (the residual stays under the threshold)
    sup = build_supervisor({**FDD, 'supervisor.scheduled_s': 20.0})
    s = Script(sup)
    s.run(80.0, quiet, on_deciding=disturbance)
    warmup = FDD['detection.warmup_s']
    assert sup.phases[0].t_detect == pytest.approx(warmup + 20.0, abs=2 * DT)
    assert sup.phases[0].decision == 'disturbance'  # the last may still be under way at 80 s
    # the next one 20 s after detection re-armed following the release
    released = sup.phases[0].t_resume
    assert len(sup.phases) >= 2 and sup.phases[1].t_detect >= released + 20.0 - 2 * DT
    paper = build_supervisor(FDD)
    Script(paper).run(80.0, quiet, on_deciding=disturbance)
    assert FDD['supervisor.scheduled_s'] == 0.0 and paper.phases == []
    with pytest.raises(ValueError, match='scheduled_s'):
        build_supervisor({**FDD, 'supervisor.scheduled_s': -1.0})
