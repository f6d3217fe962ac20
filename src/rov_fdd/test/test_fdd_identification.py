"""Isolation (15) and identification on the plant model: each thruster, disturbance, bad data."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_detector, build_isolator, window_rule
from rov_fdd.identification import FaultIdentifier, thrust_lag_average
from rov_fdd.lowpass import design_residual_filter
from test_fdd_support import DT, FDD, simulate, VEHICLE

NOISE = [0.01, 0.01, 1e-3, 1e-3, 1e-3, 1.745e-3]
T0, DURATION = 15.0, 10.0
LOAD = [600.0, -400.0, 200.0]  # N, N, N m: a steady force so that the thrusters carry load


def afd_phase(
    w_of_t=None,
    d_of_t=lambda t: LOAD,
    w_hat=(1.0, 1.0, 1.0, 1.0),
    corrupt=None,
    seed=0,
    late_announcements=False,
):
    det = build_detector(FDD, VEHICLE)
    iso = build_isolator(FDD, VEHICLE)
    results = []
    start = int(round(T0 / DT))

    def on(k, t, x1, x2, tau_c, u):
        out = det.step(t, x1, x2, tau_c)
        if k == start or (late_announcements and results):
            iso.announce(
                T0, DURATION, w_hat
            )  # late: supervisor commands still arriving after the decision
        if corrupt is not None:
            x2, xi = corrupt(k, x2, out.xi_eq)
        else:
            xi = out.xi_eq
        res = iso.step(t, x2, x1[2], u, tau_c, xi)
        if res is not None:
            results.append(res)

    simulate(
        T0 + DURATION + 0.5,
        w_of_t=w_of_t,
        d_of_t=d_of_t,
        noise=NOISE,
        seed=seed,
        w_hat=w_hat,
        afd=(T0, FDD['afd.amplitude_n'], FDD['afd.frequency_hz'], DURATION),
        on_sample=on,
    )
    assert len(results) == 1
    return results[0]


@pytest.mark.parametrize('thruster,w_fault', [(1, 0.7), (2, 0.4), (3, 0.7), (4, 0.5)])
def test_a_fault_on_each_thruster_is_isolated_and_identified_within_0p02(thruster, w_fault):
    res = afd_phase(
        w_of_t=lambda t: [w_fault if (i == thruster - 1 and t >= 8.0) else 1.0 for i in range(4)]
    )
    assert res.valid and res.decision == 'fault'
    assert np.max(res.r) > FDD['isolation.c3']
    assert res.isolated_thruster == thruster
    assert res.w_hat[thruster - 1] == pytest.approx(w_fault, abs=0.02)
    others = [i for i in range(4) if i != thruster - 1]
    assert np.all(res.w_hat[others] == 1.0)
    assert res.velocities.shape == (800, 3)
    layout = res.as_list()
    assert layout[2] == 1.0 and layout[6] == float(thruster) and layout[-1] == 1.0


def test_a_decided_phase_announced_again_gives_no_second_result():
    res = afd_phase(w_of_t=lambda t: (1.0, 1.0, 0.7, 1.0), late_announcements=True)
    assert res.decision == 'fault' and res.isolated_thruster == 3


def test_a_second_fault_with_a_previous_estimate_in_w_hat():
    w_hat = (1.0, 1.0, 0.7, 1.0)
    res = afd_phase(w_of_t=lambda t: [1.0, 0.4 if t >= 8.0 else 1.0, 0.7, 1.0], w_hat=w_hat)
    assert res.decision == 'fault' and res.isolated_thruster == 2
    assert res.w_hat[1] == pytest.approx(0.4, abs=0.02)
    assert res.w_hat[2] == 0.7


def test_disturbance_only_gives_r_under_c3_and_no_new_w_hat():
    res = afd_phase(d_of_t=lambda t: LOAD if t >= 8.0 else [0.0, 0.0, 0.0])
    assert res.valid and res.decision == 'disturbance'
    assert np.max(res.r) < FDD['isolation.c3'] / 2
    assert res.isolated_thruster is None and np.all(res.w_hat == 1.0)


def test_a_non_finite_velocity_sample_is_left_out_and_many_make_the_window_invalid():
    bad = int(round((T0 + 8.0) / DT))

    def one(k, x2, xi):
        if k == bad:
            x2 = x2.copy()
            x2[0] = math.nan
        return x2, xi

    res = afd_phase(w_of_t=lambda t: [1.0, 1.0, 0.7 if t >= 8.0 else 1.0, 1.0], corrupt=one)
    assert res.valid and res.decision == 'fault' and res.isolated_thruster == 3
    assert res.window.samples == 799 and res.velocities.shape == (799, 3)

    def most(k, x2, xi):
        if k % 5 < 3:  # 60 % of the samples: coverage 0.4 < min_coverage
            x2 = x2.copy()
            x2[1] = math.inf
        return x2, xi

    res = afd_phase(w_of_t=lambda t: [1.0, 1.0, 0.7 if t >= 8.0 else 1.0, 1.0], corrupt=most)
    assert not res.valid and res.decision is None and res.isolated_thruster is None
    assert 'coverage 0.40' in res.reason and '480 non-finite samples left out' in res.reason
    assert np.all(res.w_hat == 1.0) and res.as_list()[-1] == 0.0


def test_non_finite_identification_samples_are_left_out_unless_they_leave_a_gap():
    start = int(round((T0 + 5.0) / DT))

    def corrupt_span(n):
        def corrupt(k, x2, xi):
            if start <= k < start + n:
                xi = np.full(3, math.nan)
            return x2, xi

        return corrupt

    short = afd_phase(
        w_of_t=lambda t: [1.0, 1.0, 0.7 if t >= 8.0 else 1.0, 1.0], corrupt=corrupt_span(5)
    )
    assert short.decision == 'fault' and short.isolated_thruster == 3
    assert short.w_hat[2] == pytest.approx(0.7, abs=0.02)
    n_long = int(round(2 * FDD['detection.max_gap_s'] / DT))
    long = afd_phase(
        w_of_t=lambda t: [1.0, 1.0, 0.7 if t >= 8.0 else 1.0, 1.0], corrupt=corrupt_span(n_long)
    )
    assert long.decision == 'fault'
    assert long.isolated_thruster is None and np.all(long.w_hat == 1.0)
    assert (
        'without a sample during the injection' in long.reason
        and f'{n_long} non-finite' in long.reason
    )


def test_a_disturbance_at_the_injection_frequency_during_a_fault_is_not_identified():
    def d_of_t(t):
        return [
            LOAD[0] + 400.0 * math.sin(2 * math.pi * 0.5 * t),
            LOAD[1],
            LOAD[2] + 300.0 * math.cos(math.pi * t),
        ]

    res = afd_phase(w_of_t=lambda t: [1.0, 1.0, 0.7 if t >= 8.0 else 1.0, 1.0], d_of_t=d_of_t)
    assert res.decision == 'fault'
    assert res.isolated_thruster is None and np.all(res.w_hat == 1.0)
    assert 'explains only' in res.reason


def test_thrust_lag_average_is_the_mean_of_the_exact_lag():
    u = np.zeros((400, 4))
    u[100:] = 1000.0
    avg = thrust_lag_average(u, 0.15, DT)
    # fine-grid reference
    fine = 50
    state, ref = 0.0, []
    for k in range(400):
        acc = 0.0
        for _ in range(fine):
            state += (u[k, 0] - state) * (1.0 - math.exp(-DT / fine / 0.15))
            acc += state
        ref.append(acc / fine)
    np.testing.assert_allclose(avg[:, 0], ref, atol=2.0)
    assert np.all(thrust_lag_average(u, 0.0, DT) == u)


def test_identifier_rejects_bad_configuration_and_bad_records():
    sos, _, _ = design_residual_filter()
    rule = window_rule(FDD)
    with pytest.raises(ValueError):
        FaultIdentifier(
            VEHICLE, sos, 200.0, 0.5, 0.15, 2.0, 1.5, 0.8, 20.0, rule=rule, max_gap_s=0.1
        )
    with pytest.raises(ValueError):
        FaultIdentifier(
            VEHICLE, sos, 200.0, 0.5, 0.15, 2.0, 0.05, 0.8, 20.0, rule=rule, max_gap_s=0.0
        )
    ident = FaultIdentifier(
        VEHICLE, sos, 200.0, 0.5, 0.15, 2.0, 0.05, 0.8, 20.0, rule=rule, max_gap_s=0.1
    )
    n = 100
    t = np.arange(n) * DT
    res = ident.identify(
        t, np.zeros(n), np.zeros((n, 4)), np.zeros((n, 3)), np.zeros((n, 3)), np.ones(4), 0.0, 0.4
    )
    assert not res.valid and 'period' in res.reason
    n = 3000
    t = np.arange(n) * DT
    t_gap = t.copy()
    t_gap[1600:] += 0.2  # 0.2 s without a sample in the injection [2.0, 12.0) s
    res = ident.identify(
        t_gap,
        np.zeros(n),
        np.zeros((n, 4)),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.ones(4),
        2.0,
        12.0,
    )
    assert not res.valid and 'without a sample' in res.reason
    t_back = t.copy()
    t_back[2400] = t_back[2398]
    res = ident.identify(
        t_back,
        np.zeros(n),
        np.zeros((n, 4)),
        np.zeros((n, 3)),
        np.zeros((n, 3)),
        np.ones(4),
        2.0,
        12.0,
    )
    assert not res.valid and 'not increasing' in res.reason


def test_two_new_faults_in_one_phase_are_identified_by_the_pair_fallback():
    """
    E.g. the phase of an earlier fault was lost.

    W_hat still says healthy, two thrusters are degraded.
    """
    res = afd_phase(
        w_of_t=lambda t: [1.0, 0.4 if t >= 8.0 else 1.0, 0.7 if t >= 8.0 else 1.0, 1.0]
    )
    assert res.decision == 'fault' and res.identification.valid
    assert res.identification.thrusters == (2, 3) and res.isolated_thruster == 2
    np.testing.assert_allclose(res.w_hat, [1.0, 0.4, 0.7, 1.0], atol=0.02)
    assert 'together' in res.reason


def test_a_total_failure_is_identified_as_zero():
    """
    Issue 15: w = 0 was reported at the clamp w_min = 0.05.

    An estimate at or below w_min is now a failure.
    """
    res = afd_phase(w_of_t=lambda t: [1.0, 1.0, 0.0 if t >= 8.0 else 1.0, 1.0])
    assert res.decision == 'fault' and res.isolated_thruster == 3
    assert res.w_hat.tolist() == [1.0, 1.0, 0.0, 1.0]
    ident = res.identification
    assert (
        abs(ident.delta[2] + 1.0) <= FDD['identification.w_min']
    )  # the raw estimate is near 0, not clamped
    w_min = FDD['identification.w_min']
    assert (ident.w_hat[2], build_isolator(FDD, VEHICLE).identifier.health(w_min + 0.01)) == (
        0.0,
        w_min + 0.01,
    )


def test_a_fault_beginning_inside_the_injection_is_not_identified():
    """
    Issue 15 (run 20 of the campaign).

    a fault beginning inside the DFT window moved W_hat part of the way. The healths fitted on
    the window's halves disagree, so the result is refused (the supervisor repeats).
    """
    onset = T0 + FDD['identification.skip_s'] + 3.0
    res = afd_phase(w_of_t=lambda t: [1.0, 1.0, 1.0, 0.5 if t >= onset else 1.0])
    assert (
        res.decision == 'fault' and not res.identification.valid and res.isolated_thruster is None
    )
    assert res.identification.drift > FDD['identification.max_drift']
    assert 'changed within the window' in res.reason and np.all(res.w_hat == 1.0)
    steady = afd_phase(w_of_t=lambda t: [1.0, 1.0, 1.0, 0.5 if t >= 8.0 else 1.0])
    assert steady.identification.drift < FDD['identification.max_drift'] / 5


def test_a_small_earlier_fault_is_fitted_with_the_new_one():
    """
    Issue 15 (runs 15 and 38).

    An undetected w = 0.89 fault, then a new one; the single hypothesis explains 0.82-0.90 of
    the response and absorbed the small fault into the new estimate (0.08 off).
    """
    res = afd_phase(w_of_t=lambda t: [0.74 if t >= 8.0 else 1.0, 1.0, 0.89, 1.0])
    ident = res.identification
    assert max(ident.fit) < FDD['identification.consistent_fit']
    assert ident.thrusters == (1, 3) and res.isolated_thruster == 1
    np.testing.assert_allclose(res.w_hat, [0.74, 1.0, 0.89, 1.0], atol=0.02)


def test_a_response_that_w_hat_explains_is_no_fault():
    """
    R over c3 while the force at f is what W_hat predicts from the commanded (clipped) thrust.

    The decision is 'disturbance' (issue 15: a saturated injection; run 108's last phase).
    """
    iso = build_isolator({**FDD, 'isolation.c3': 1e-9}, VEHICLE)  # any r is 'over c3'
    det = build_detector(FDD, VEHICLE)
    results = []
    start = int(round(T0 / DT))

    def on(k, t, x1, x2, tau_c, u):
        out = det.step(t, x1, x2, tau_c)
        if k == start:
            iso.announce(T0, DURATION, (1.0, 1.0, 1.0, 1.0))
        res = iso.step(t, x2, x1[2], u, tau_c, out.xi_eq)
        if res is not None:
            results.append(res)

    simulate(
        T0 + DURATION + 0.5,
        d_of_t=lambda t: LOAD,
        noise=NOISE,
        seed=0,
        afd=(T0, FDD['afd.amplitude_n'], FDD['afd.frequency_hz'], DURATION),
        on_sample=on,
    )
    (res,) = results
    assert res.valid and res.decision == 'disturbance' and res.isolated_thruster is None
    assert res.identification.response_n < FDD['identification.min_response_n']
    assert 'no actuator fault' in res.reason
