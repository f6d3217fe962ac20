"""The shorter AFD phase (rov_fdd.afd_timing): check points, the sequential rule, steady settle."""

import math

import numpy as np
import pytest
from rov_fdd.afd_timing import check_points, SequentialRule, Steadiness, SteadyRule, Verdict
from rov_fdd.config import build_supervisor, DEFAULT_FDD_FILE, load_fdd_params
from rov_fdd.supervisor import Phase
from test_fdd_supervisor import fault_on_3, Script
from test_fdd_support import DT, FDD

SHORT = {**FDD, **load_fdd_params(DEFAULT_FDD_FILE.with_name('fdd_short_afd.yaml'))}
RULE = SequentialRule(agree_tol=FDD['afd_timing.agree_tol'], quiet_ratio=0.5)
C3, FLOOR = 7e-4, 20.0


def verdict(decision, thrusters=(), w4=1.0, r_norm=1e-3, response_n=math.nan):
    return Verdict(decision, thrusters, np.array([1.0, 1.0, 1.0, w4]), r_norm, response_n)


def test_check_points_are_whole_periods_after_the_skip_and_end_at_delta_t():
    assert check_points(2.0, 0.5, 10.0) == pytest.approx((4.0, 6.0, 8.0, 10.0))
    assert check_points(0.0, 0.5, 3.0) == pytest.approx((2.0, 3.0))
    assert check_points(2.0, 0.5, 4.0) == pytest.approx((4.0,))
    with pytest.raises(ValueError):
        check_points(2.0, 0.0, 10.0)


def test_a_fault_stops_only_when_two_check_points_name_it_with_close_healths():
    tol = RULE.agree_tol
    now = verdict('fault', (4,), 0.50)
    assert not RULE.accepts(None, now, C3, FLOOR)
    assert RULE.accepts(verdict('fault', (4,), 0.50 + 0.9 * tol), now, C3, FLOOR)
    assert not RULE.accepts(verdict('fault', (4,), 0.50 + 1.1 * tol), now, C3, FLOOR)
    assert not RULE.accepts(verdict('fault', (3,), 0.50), now, C3, FLOOR)
    assert not RULE.accepts(verdict('fault', (), 0.50), verdict('fault', (), 0.50), C3, FLOOR)
    assert not RULE.accepts(verdict('disturbance'), now, C3, FLOOR)


def test_a_disturbance_stops_only_when_both_check_points_are_quiet():
    quiet = verdict('disturbance', r_norm=0.4 * C3)
    loud = verdict('disturbance', r_norm=0.6 * C3)
    weak_response = verdict('disturbance', r_norm=5.0 * C3, response_n=0.4 * FLOOR)
    strong_response = verdict('disturbance', r_norm=5.0 * C3, response_n=0.6 * FLOOR)
    assert RULE.accepts(quiet, quiet, C3, FLOOR)
    assert RULE.accepts(quiet, weak_response, C3, FLOOR)
    assert not RULE.accepts(quiet, loud, C3, FLOOR)
    assert not RULE.accepts(strong_response, quiet, C3, FLOOR)
    assert not RULE.accepts(verdict(None), verdict(None), C3, FLOOR)


def test_steadiness_needs_the_hold_the_speed_and_the_yaw_rate():
    rule = SteadyRule(min_settle_s=1.0, steady_hold_s=0.5, steady_speed_mps=0.3,
                      steady_yaw_rate=0.1)
    s = Steadiness(rule)
    s.note(0.0, [0.2, 0.2, 0.0])  # 0.28 m/s: steady
    assert not s.settled(0.4, 2.0)  # steady for 0.4 s only
    assert s.settled(0.5, 2.0) and not s.settled(0.5, 0.9)  # the hold is too short
    s.note(0.6, [0.0, 0.0, 0.2])  # turning: not steady
    assert not s.settled(1.0, 2.0)
    s.note(0.7, [0.0, 0.0, 0.0])
    s.note(1.0, [math.nan, 0.0, 0.0])  # no valid velocity: not steady
    assert not s.settled(1.5, 2.0)
    with pytest.raises(ValueError):
        SteadyRule(-1.0, 0.5, 0.3, 0.1)


def undecided(sup, t):
    return sup.on_isolation(
        sup.current_t0, None, [math.nan] * 3, None, sup.w_hat, False, 'undecided'
    )


def test_an_undecided_check_point_injects_on_with_the_same_t0_then_a_fault_ends_it_early():
    sup = build_supervisor(SHORT)
    points = sup.check_points
    assert points == pytest.approx((3.0, 5.0, 7.0, 9.0, 10.0))  # afd_timing.skip_s 1 s
    answers = [undecided, fault_on_3]

    def on_deciding(s, t):
        return answers.pop(0)(s, t)

    script = Script(sup)
    script.run(40.0, lambda t: 900.0 if 20.0 <= t < 34.0 else 100.0, on_deciding=on_deciding)
    ph = sup.phases[0]
    assert ph.decision == 'fault' and ph.isolated_thruster == 3 and ph.tries == 1
    assert ph.t_end - ph.t_start == pytest.approx(points[1], abs=2 * DT)
    injecting = [c for c in script.commands if c.afd_active]
    assert {c.t0 for c in injecting} == {ph.t_start}  # one injection, its phase unbroken
    durations = sorted({c.duration for c in injecting})
    assert durations == pytest.approx(list(points[:2]))
    assert answers == []  # one answer at each of the two check points


def test_the_last_check_point_decides_as_the_paper_does():
    sup = build_supervisor(SHORT)
    script = Script(sup)
    # detection at 20.1 s, injection from 28.1 s (no motion fed: the full settle), check points
    # to 38.1 s; the retry's first check point would come at 41.1 s
    script.run(40.0, lambda t: 900.0 if 20.0 <= t < 21.0 else 100.0, on_deciding=undecided)
    ph = sup.phases[0]
    # undecided at Delta t is an invalid result: the paper's repeat (afd_tries) starts
    assert ph.tries == 2 and ph.invalid_reasons == ['undecided']
    assert sup.phase is Phase.INJECTING and sup.injection_s == sup.check_points[0]


def settle_time(speed: float) -> float:
    """Hold before the injection of the first phase, the vehicle moving at `speed` m/s."""
    sup = build_supervisor(SHORT)
    for k in range(int(40.0 / DT)):
        t = k * DT
        sup.note_motion(t, [speed, 0.0, 0.0])
        sup.step(t, 900.0 if t >= 20.0 else 100.0, 400.0)
        if sup.phases and math.isfinite(sup.phases[0].t_start):
            return sup.phases[0].t_start - sup.phases[0].t_detect
    raise AssertionError('no injection')


def test_the_steady_settle_starts_the_injection_once_the_vehicle_is_still():
    assert settle_time(1.0) == pytest.approx(SHORT['supervisor.settle_s'], abs=2 * DT)
    assert settle_time(0.0) == pytest.approx(SHORT['afd_timing.min_settle_s'], abs=2 * DT)


def test_the_paper_configuration_keeps_one_check_point_and_ignores_motion():
    sup = build_supervisor(FDD)
    assert sup.check_points == (FDD['afd.duration_s'],)
    sup.note_motion(0.0, [0.0, 0.0, 0.0])  # no steady settle: nothing to feed
    assert FDD['afd_timing.window'] == 'paper' and FDD['afd_timing.settle'] == 'paper'
    with pytest.raises(ValueError):
        build_supervisor({**FDD, 'afd_timing.window': 'fast'})


class _Outbox:
    """The supervisor step's outputs, kept (rov_fdd.supervisor_io.Outbox)."""

    def __init__(self):
        self.commands, self.logs, self.statuses = [], [], []

    def command(self, cmd):
        self.commands.append(cmd)

    def w_hat(self, w_hat):
        pass

    def status(self, report):
        self.statuses.append(report)

    def record_rows(self, rows):
        pass

    def diagnostics(self):
        pass

    def log(self, level, text):
        self.logs.append((level, text))


def test_the_node_step_injects_on_at_an_undecided_check_point_without_an_error():
    from rov_fdd.supervisor_io import ERROR, OK, StepSettings
    from rov_fdd.supervisor_step import SupervisorStep
    from rov_msgs_py.codecs import Isolation, Residual

    out = _Outbox()
    step = SupervisorStep(
        lambda: build_supervisor(SHORT), StepSettings(1.0, 1.0, 1.0, 1.0, 10.0, 5.0, 100),
        lambda w: 'healthy', out, 0.0,
    )
    step.on_control_w_hat([1.0] * 4, 0.0)
    sup = step.supervisor
    k = 0
    while sup.phase is not Phase.DECIDING:
        t = k * DT
        level = 900.0 if t >= 20.0 else 100.0
        step.on_residual(Residual((0.0, 0.0, 0.0), level, 400.0, t).to_values(), 0.0)
        k += 1
    t0 = sup.current_t0
    undecided_result = Isolation(k * DT, t0, None, (0.0,) * 3, None, (1.0,) * 4, False)
    step.on_isolation(undecided_result.to_values(), 0.0)
    assert sup.phase is Phase.INJECTING and sup.current_t0 == t0
    assert sup.injection_s == sup.check_points[1]
    assert step.level == OK and out.commands[-1].duration == sup.check_points[1]
    # at Delta t an invalid result is the paper's: a problem, and the injection is repeated
    while sup.injection_s < sup.check_points[-1] or sup.phase is not Phase.DECIDING:
        if sup.phase is Phase.DECIDING:
            step.on_isolation(undecided_result.to_values(), 0.0)
            continue
        step.on_residual(Residual((0.0,) * 3, 900.0, 400.0, k * DT).to_values(), 0.0)
        k += 1
    step.on_isolation(undecided_result.to_values(), 0.0)
    assert step.level == ERROR and sup.current_t0 != t0
