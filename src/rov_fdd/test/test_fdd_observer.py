"""The SMO (6)-(7) with its implicit discretization, on the plant model (1)-(3)."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_detector
from rov_fdd.lowpass import design_residual_filter
from rov_fdd.observer import implicit_unit_injection, SlidingModeObserver
from rov_model.model import MarineCurrent
import scipy.signal
from test_fdd_support import DT, FDD, simulate, VEHICLE

M = np.array([VEHICLE.p1, VEHICLE.p1, VEHICLE.p6])
NOISE = [0.01, 0.01, 1e-3, 1e-3, 1e-3, 1.745e-3]


def test_implicit_injection_dead_beat_inside_and_unit_vector_outside():
    hg = (0.02, 0.03, 0.05)
    s = (0.01, -0.01, 0.02)
    assert np.allclose(implicit_unit_injection(s, hg), np.array(s) / hg)
    rng = np.random.default_rng(0)
    for _ in range(200):
        s = tuple(rng.normal(scale=rng.choice([0.05, 1.0, 30.0]), size=3))
        n = np.array(implicit_unit_injection(s, hg))
        q = np.sum((np.array(s) / hg) ** 2)
        if q <= 1.0:
            continue
        s_post = np.array(s) - np.array(hg) * n
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-9)
        np.testing.assert_allclose(n, s_post / np.linalg.norm(s_post), atol=1e-9)


def observer():
    return SlidingModeObserver(
        VEHICLE,
        MarineCurrent(0.2, 0.2),
        FDD['observer.k'],
        FDD['observer.rho'],
        FDD['observer.gamma'],
        DT,
    )


def test_sliding_variable_reaches_the_discrete_sliding_set_in_finite_time_and_errors_vanish():
    smo = observer()
    gamma_min = min(smo.gamma_diag)
    record = {'s': [], 's_post': [], 'e1': [], 'e2': [], 'delta': []}

    def on(k, t, x1, x2, tau_c, u):
        if k == 0:
            smo.reset(x1 + np.array([0.5, -0.4, 0.2]), x2 + np.array([0.3, 0.2, -0.1]))
        smo.step(x1, x2, tau_c)
        for name in ('s', 's_post', 'e1', 'e2'):
            record[name].append(np.array(getattr(smo, name)))

    run = simulate(
        20.0,
        d_of_t=lambda t: [900.0, -600.0, 250.0],
        w_of_t=lambda t: [1.0, 0.5, 1.0, 1.0],
        on_sample=on,
    )
    delta = (run.tau_true - run.tau_c) / M
    rho_actual = np.max(np.linalg.norm(delta, axis=1))
    assert rho_actual < FDD['observer.rho']
    s = np.array(record['s'])
    s0 = np.linalg.norm(s[0])
    bound_steps = int(math.ceil(s0 / (DT * (gamma_min - rho_actual))))
    reached = int(np.argmax(np.linalg.norm(np.array(record['s_post']), axis=1) < 1e-12))
    assert 0 < reached <= bound_steps
    # once reached: the a-posteriori sliding variable is exactly zero and s stays O(h rho)
    assert np.max(np.linalg.norm(np.array(record['s_post'])[reached:], axis=1)) < 1e-12
    assert np.max(np.linalg.norm(s[reached + 1:], axis=1)) <= DT * rho_actual * 1.01
    # and the observation errors vanish: e2 -> 0, e1 -> the one-step offset h Delta / K of s = h
    # Delta
    assert np.max(np.abs(np.array(record['e2'])[-400:])) < 1e-6
    offset = DT * delta[-401:-1] / np.array(FDD['observer.k'])
    np.testing.assert_allclose(np.array(record['e1'])[-400:], offset, atol=1e-6)
    assert np.max(np.abs(offset)) < 2e-3


def equivalent_injection_run(step_kind, noise):
    det = build_detector(FDD, VEHICLE)
    outs = []
    if step_kind == 'W':
        w_of_t, d_of_t = (
            (lambda t: [1.0, 0.4 if t >= 10.0 else 1.0, 1.0, 1.0]),
            (lambda t: [700.0, -500.0, 300.0]),
        )
    else:
        w_of_t, d_of_t = None, (lambda t: [800.0, -500.0, 300.0] if t >= 10.0 else [0.0, 0.0, 0.0])
    run = simulate(
        25.0,
        w_of_t=w_of_t,
        d_of_t=d_of_t,
        noise=noise,
        x1_0=(2.0, -1.0, 0.3),
        on_sample=lambda k, t, x1, x2, tau_c, u: outs.append(det.step(t, x1, x2, tau_c)),
    )
    xi = np.array([o.xi_eq for o in outs])
    sos, _, _ = design_residual_filter()
    # the observer takes tau_c through the thrusters' lag (its step average, as the plant does):
    # xi_eq estimates M^-1 (tau - tau_delivered), the mismatch a fault or a disturbance makes
    delivered = lagged_step_average(run.tau_c, det.thruster_time_constant_s)
    mismatch = run.tau_true - delivered
    filtered_truth = scipy.signal.sosfilt(sos, mismatch / M, axis=0)
    step = np.linalg.norm(mismatch[-1] - mismatch[int(9.0 / DT)])
    return run, xi, filtered_truth, step


def lagged_step_average(tau_c, tc):
    """Return the step averages of a first-order lag tc (s) driven by tau_c held per step."""
    alpha = math.exp(-DT / tc)
    mean = tc / DT * (1.0 - alpha)
    out, state = np.empty_like(tau_c), tau_c[0].copy()
    for k, u in enumerate(tau_c):
        out[k] = u + (state - u) * mean
        state = alpha * state + (1.0 - alpha) * u
    return out


@pytest.mark.parametrize('step_kind', ['W', 'd'])
def test_xi_eq_tracks_the_filtered_mismatch_for_a_step(step_kind):
    run, xi, truth, step = equivalent_injection_run(step_kind, None)
    assert step > 150.0
    err = np.abs(xi[1:] - truth[:-1]) * M  # xi_eq at k+1 answers the mismatch of step k
    assert np.max(err[int(1.0 / DT):]) < 0.01 * step
    assert np.max(err[-int(5.0 / DT):]) < 1.0
    # after the filter settles, xi_eq is M^-1 (tau - tau_c) itself (8)
    final = (run.tau_true - run.tau_c)[-2] / M
    np.testing.assert_allclose(xi[-1], final, atol=1.0 / M.min())


@pytest.mark.parametrize('step_kind', ['W', 'd'])
def test_xi_eq_tracks_with_sensor_noise(step_kind):
    _, xi, truth, step = equivalent_injection_run(step_kind, NOISE)
    err = np.linalg.norm((xi[1:] - truth[:-1]) * M, axis=1)
    assert np.max(err[int(6.0 / DT):]) < 0.1 * step


def test_bad_gains_are_rejected():
    with pytest.raises(ValueError):
        SlidingModeObserver(
            VEHICLE, MarineCurrent(0.2, 0.2), [1.0, 0.0, 1.0], 6.0, [1.0, 1.0, 1.0], DT
        )
    with pytest.raises(ValueError):
        SlidingModeObserver(
            VEHICLE, MarineCurrent(0.2, 0.2), [500.0, 1.0, 1.0], 6.0, [1.0, 1.0, 1.0], DT
        )
    with pytest.raises(ValueError):
        SlidingModeObserver(
            VEHICLE, MarineCurrent(0.2, 0.2), [1.0, 1.0, 1.0], 6.0, [1.0, -1.0, 1.0], DT
        )
