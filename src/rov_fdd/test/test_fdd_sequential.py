"""The sequential test (rov_fdd.sequential_test) and the supervisor's use of its alarm."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_sequential_test, build_supervisor, load_fdd_params
from rov_fdd.supervisor import Phase
from rov_model.model import effectiveness_matrix, ModelParameters, ThrusterParameters
from test_fdd_support import DT, FDD

MODEL = ModelParameters.from_yaml()
THRUSTERS = ThrusterParameters.from_yaml()
LIMITS = (THRUSTERS.bounds.lower, THRUSTERS.bounds.upper)


def cusum_test(**overrides):
    p = dict(FDD, **{'sequential.test': 'cusum'}, **overrides)
    return build_sequential_test(p, MODEL, LIMITS)


def thrust(t):
    """Return a slowly varying allocation, in the range of the paper's ellipse (N)."""
    a = 1500.0 + 500.0 * math.sin(0.2 * t)
    return np.array([a, 0.9 * a, 1.3 * a, 1.2 * a])


def run(test, until, residual, u=thrust, hold=lambda t: (False, False), psi=0.3, every=1):
    """Feed the test; return the first alarm time (None: no alarm) and the largest statistic."""
    first, peak = None, 0.0
    for k in range(0, int(round(until / DT)), every):
        t = k * DT
        held, injecting = hold(t)
        alarm = test.step(t, residual(t, u(t), psi), psi, u(t), [1.0] * 4, held, injecting)
        peak = max(peak, test.statistic)
        if alarm and first is None:
            first = t
    return first, peak


def loss(i, theta, onset):
    """Residual tau - tau_c of a loss theta on thruster i from `onset` (no LPF: a step)."""

    def residual(t, u, psi):
        if t < onset:
            return np.zeros(3)
        return -theta * effectiveness_matrix(psi, MODEL)[:, i] * u[i]

    return residual


def test_paper_builds_no_sequential_test():
    assert FDD['sequential.test'] == 'paper'
    assert build_sequential_test(FDD, MODEL, LIMITS) is None
    with pytest.raises(ValueError, match='sequential.test'):
        build_sequential_test(dict(FDD, **{'sequential.test': 'glr'}), MODEL, LIMITS)


@pytest.mark.parametrize('thruster', [0, 1, 2, 3])
def test_a_ten_percent_loss_alarms_within_seconds_and_none_without(thruster):
    t_alarm, _ = run(cusum_test(), 30.0, loss(thruster, 0.1, 15.0))
    assert t_alarm is not None and 15.0 < t_alarm < 20.0
    t_none, peak = run(cusum_test(), 30.0, lambda t, u, psi: np.zeros(3))
    assert t_none is None and peak == 0.0


@pytest.mark.parametrize('every', [8, 20])
def test_a_slower_odometry_grows_the_statistic_as_fast_in_seconds(every):
    """25 Hz and 10 Hz samples (every 8th, 20th of 200 Hz): the same alarm time, the same C_i."""
    residual = loss(1, 0.2, 8.0)
    fast = cusum_test(**{'sequential.threshold_ns': 1000.0})
    t_fast, _ = run(fast, 25.0, residual)
    slow = cusum_test(**{'sequential.threshold_ns': 1000.0})
    t_slow, _ = run(slow, 25.0, residual, every=every)
    assert t_fast is not None and t_slow is not None
    assert abs(t_slow - t_fast) <= every * DT + 0.05
    assert fast.cusum[1] > 0.0
    assert slow.cusum[1] == pytest.approx(fast.cusum[1], rel=0.05)


def test_a_loss_under_kappa_does_not_grow_the_statistic():
    kappa = FDD['sequential.kappa']
    t_alarm, peak = run(cusum_test(), 40.0, loss(2, 0.9 * kappa, 10.0))
    assert t_alarm is None and peak == 0.0


def test_a_common_gain_error_learnt_as_nuisance_gives_no_alarm():
    """A plant delivering 10 % more than commanded: r = +0.1 tau_c, the nuisance D takes it."""

    def gain(t, u, psi):
        return 0.1 * effectiveness_matrix(psi, MODEL) @ u

    t_alarm, _ = run(cusum_test(), 60.0, gain)
    assert t_alarm is None


def test_an_underestimated_thruster_is_no_loss_of_the_others():
    """W_hat_2 under the true w_2 leaves e along +g_2: no loss, though it projects as one on 3."""
    t_alarm, peak = run(cusum_test(), 40.0, loss(1, -0.08, 10.0))
    assert t_alarm is None and peak == 0.0


def test_no_growth_of_a_thruster_near_its_limit():
    u_sat = lambda t: np.array([1000.0, 3400.0, 1000.0, 1000.0])  # noqa: E731
    test = cusum_test()
    t_alarm, peak = run(test, 30.0, loss(1, 0.3, 10.0), u=u_sat)
    assert test.cusum[1] == 0.0
    t_alarm, _ = run(cusum_test(), 30.0, loss(1, 0.3, 10.0))
    assert t_alarm is not None


def test_statistic_restarts_at_the_end_of_an_injection_and_at_a_release():
    test = cusum_test(**{'sequential.threshold_ns': 1e9})
    phase = lambda t: (10.0 <= t < 20.0, 12.0 <= t < 18.0)  # noqa: E731
    at = {}
    for k in range(int(round(22.0 / DT))):
        t = k * DT
        held, injecting = phase(t)
        u = thrust(t)
        # a loss on thruster 1 from 5 s, another on thruster 2 from 18.5 s (in the hold)
        r = loss(0, 0.2, 5.0)(t, u, 0.0) + loss(1, 0.3, 18.5)(t, u, 0.0)
        test.step(t, r, 0.0, u, [1.0] * 4, held, injecting)
        at[round(t, 3)] = test.statistic
    assert at[17.995] > 100.0 and at[18.0] <= 0.05 * at[17.995]
    assert at[19.995] > 50.0 and at[20.0] <= 0.05 * at[19.995]


def test_invalid_input_resets_and_restarts_the_warm_up():
    test = cusum_test()
    assert run(test, 20.0, loss(0, 0.3, 6.0))[0] is not None
    assert not test.step(20.0, [math.nan] * 3, 0.0, [0.0] * 4, [1.0] * 4)
    assert test.statistic == 0.0 and test.cusum == [0.0] * 4


def test_fdd_yaml_states_every_sequential_parameter():
    p = load_fdd_params()
    assert {k for k in p if k.startswith('sequential.')} == {
        'sequential.' + k
        for k in (
            'test',
            'kappa',
            'floor_n',
            'threshold_ns',
            'nuisance_s',
            'nuisance_max',
            'nuisance_spread_n',
            'saturation_fraction',
        )
    }


def feed(sup, until, alarm, on_deciding, k0=0):
    """Residual under (10)'s threshold throughout; `alarm(t)` is the sequential test's."""
    k = k0
    while k * DT < until - 1e-9:
        t = k * DT
        sup.step(t, 100.0, 400.0, True, alarm(t))
        if sup.waiting_for_isolation:
            on_deciding(sup)
        k += 1
    return k


def disturbance(sup):
    sup.on_isolation(sup.current_t0, 'disturbance', [1e-4] * 3, None, sup.w_hat, True)


def test_an_alarm_starts_a_phase_although_10_has_not_re_armed():
    sup = build_supervisor(FDD)
    k = feed(sup, 12.0, lambda t: 10.0 <= t < 10.1, disturbance)
    assert len(sup.phases) == 1 and sup.phases[0].t_detect == pytest.approx(10.0)
    t_resume = sup.phases[0].t_resume
    assert sup.phase is not Phase.NOMINAL and math.isnan(t_resume)
    k = feed(sup, 31.0, lambda t: False, disturbance, k)
    t_resume = sup.phases[0].t_resume
    assert sup.phase is Phase.NOMINAL and not sup.armed  # (10) waits for its re-arm rules
    assert k * DT < t_resume + 5.0
    feed(sup, t_resume + 6.0, lambda t: t >= t_resume + 5.0, disturbance, k)
    assert len(sup.phases) == 2
    assert sup.phases[1].t_detect == pytest.approx(t_resume + 5.0, abs=2 * DT)


def test_an_alarm_after_the_injection_starts_a_new_phase_at_the_release():
    sup = build_supervisor(FDD)

    def fault_on_2(s):
        w = s.w_hat.copy()
        w[1] = 0.8
        s.on_isolation(s.current_t0, 'fault', [1e-4, 2e-3, 1e-4], 2, w, True)

    feed(sup, 40.0, lambda t: 10.0 <= t < 10.05, fault_on_2)
    first = sup.phases[0]
    assert first.decision == 'fault'
    # an alarm only inside the settle and the injection: covered by that phase
    assert len(sup.phases) == 1
    sup = build_supervisor(FDD)
    t_end = 10.0 + SETTLE_AND_INJECTION
    feed(sup, 40.0, lambda t: 10.0 <= t < 10.05 or t_end + 0.5 <= t < t_end + 0.6, fault_on_2)
    assert len(sup.phases) == 2
    second = sup.phases[1]
    assert second.t_detect == pytest.approx(t_end + 0.5, abs=2 * DT)
    assert sup.phases[0].t_resume < sup.phases[1].t_start


SETTLE_AND_INJECTION = FDD['supervisor.settle_s'] + FDD['afd.duration_s']
