"""
Backstepping law on the plant model (2)-(3), integrated here with RK4.

Backstepping law on the plant model (2)-(3), integrated here with RK4 (noise-free, no lag, no
fault, current equal to its estimate): exponential convergence at the rate the gains set, and
freeze/resume without a jump.
"""

import math

import numpy as np
import pytest
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.backstepping import BacksteppingController, BacksteppingGains
from rov_control.core import ControllerCore
from rov_control.reference import EllipseReference, HoldableReference, ReferenceSample
from rov_model.model import (
    acceleration,
    drift,
    effectiveness_matrix,
    MarineCurrent,
    ModelParameters,
)
from scipy.linalg import expm

PARAMS = ModelParameters.from_yaml()
U_MAX = 3500.0
CURRENT = MarineCurrent(0.2, 0.2)
DT = 0.005
ELLIPSE = {
    'type': 'ellipse',
    'center_x': 0.0,
    'center_y': 0.0,
    'semi_axis_x': 30.0,
    'semi_axis_y': 20.0,
    'period_s': 120.0,
    'heading': 'tangent',
    'ramp_s': 10.0,
}


def rk4_step(x1, x2, u, w, dt=DT):
    """One sample of the plant (2)-(3), thrust u held (zero-order hold), tau = B(psi) W u."""

    def f(a, b):
        tau = effectiveness_matrix(a[2], PARAMS) @ (w * u)
        return b, acceleration(a, b, tau, CURRENT, PARAMS)

    k1a, k1b = f(x1, x2)
    k2a, k2b = f(x1 + 0.5 * dt * k1a, x2 + 0.5 * dt * k1b)
    k3a, k3b = f(x1 + 0.5 * dt * k2a, x2 + 0.5 * dt * k2b)
    k4a, k4b = f(x1 + dt * k3a, x2 + dt * k3b)
    return (
        x1 + dt / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a),
        x2 + dt / 6.0 * (k1b + 2 * k2b + 2 * k3b + k4b),
    )


def make_core(gains, ref=None):
    reference = HoldableReference(ref or EllipseReference.from_dict(ELLIPSE))
    return ControllerCore(
        PARAMS, U_MAX, gains, reference, ActiveSetAllocator(PARAMS, U_MAX), CURRENT
    )


@pytest.mark.parametrize('k1, k2, lam', [(0.5, 1.0, 0.1), (1.0, 2.0, 0.5)])
def test_tracking_error_converges_exponentially_at_the_rate_of_the_gains(k1, k2, lam):
    gains = BacksteppingGains(k1=[k1] * 3, k2=[k2] * 3, lam=[lam] * 3)
    core = make_core(gains)
    start = core.reference.sample(0.0)
    x1 = start.pos + np.array([0.15, -0.1, 0.05])  # small enough that no thruster saturates
    x2 = np.array([0.03, -0.02, 0.01])
    e0 = x1 - start.pos
    de0 = x2 - start.vel
    # linear error dynamics of the law: e'' + (k1 + k2) e' + (k1 k2 + lambda) e = 0
    a = np.array([[0.0, 1.0], [-(k1 * k2 + lam), -(k1 + k2)]])
    v0 = None
    rate = gains.lyapunov_rate()
    checks = {int(round(t / DT)): t for t in (1.0, 3.0, 6.0, 10.0, 15.0)}
    w = np.ones(4)
    for k in range(int(15.0 / DT) + 1):
        t = k * DT
        out = core.step(t, x1, x2)
        assert out.allocation.feasible
        v = core.law.lyapunov(x1, x2, out.reference)
        if v0 is None:
            v0 = v
        # Lyapunov bound V(t) <= V(0) exp(-2 min(k1, k2) t), down to the floor the 200 Hz
        # zero-order hold leaves
        assert v <= v0 * math.exp(-2.0 * rate * t) * 1.02 + 1e-5 * v0
        if k in checks:
            phi = expm(a * t)
            predicted = phi[0, 0] * e0 + phi[0, 1] * de0
            e = x1 - out.reference.pos
            np.testing.assert_allclose(e, predicted, atol=0.01 * np.max(np.abs(e0)))
        x1, x2 = rk4_step(x1, x2, out.u, w)
    assert np.max(np.abs(x1 - core.reference.sample(15.0 + DT).pos)) < 0.05 * np.max(np.abs(e0))


def test_zero_error_gives_the_model_feedforward():
    law = BacksteppingController(
        PARAMS, BacksteppingGains(k1=[0.5] * 3, k2=[1.0] * 3, lam=[0.1] * 3)
    )
    ref = EllipseReference.from_dict(ELLIPSE).sample(37.0)
    tau = law.wrench(ref.pos, ref.vel, ref, CURRENT)
    expected = np.array([PARAMS.p1, PARAMS.p1, PARAMS.p6]) * (
        ref.acc - drift(ref.pos, ref.vel, CURRENT, PARAMS)
    )
    np.testing.assert_allclose(tau, expected, rtol=1e-12)
    # the heading error is wrapped: a vehicle heading a full turn away is on track (4 pi: the
    # weathervane term sin((psi - psi_c) / 2) of (1) has period 4 pi)
    shifted = ref.pos + [0.0, 0.0, 4 * math.pi]
    np.testing.assert_allclose(
        law.wrench(shifted, ref.vel, ref, CURRENT), expected, rtol=1e-9, atol=1e-9
    )


def test_wrench_responds_to_each_error_with_its_gain():
    gains = BacksteppingGains(k1=[0.5, 0.7, 0.9], k2=[1.0, 1.1, 1.2], lam=[0.1, 0.2, 0.3])
    law = BacksteppingController(PARAMS, gains)
    zero = ReferenceSample(np.zeros(3), np.zeros(3), np.zeros(3))
    still = MarineCurrent(0.0, 0.0)
    base = law.wrench(np.zeros(3), np.zeros(3), zero, still)
    m = np.array([PARAMS.p1, PARAMS.p1, PARAMS.p6])
    dx = 0.01
    for i in range(3):
        x1 = np.zeros(3)
        x1[i] = dx
        tau = law.wrench(x1, np.zeros(3), zero, still)
        # position error: tau_i = -M (lambda + k1 k2) dx - M f_i(dx) change (tether stiffness p4 on
        # x, y)
        stiff = PARAMS.p4 * dx if i < 2 else 0.0
        expected = -m[i] * (gains.lam[i] + gains.k1[i] * gains.k2[i]) * dx + stiff
        assert tau[i] - base[i] == pytest.approx(expected, rel=1e-9)


def test_gains_are_validated():
    with pytest.raises(ValueError, match='k1'):
        BacksteppingGains(k1=[0.5, -1.0, 0.5], k2=[1.0] * 3, lam=[0.1] * 3)
    with pytest.raises(ValueError, match='lambda'):
        BacksteppingGains(k1=[0.5] * 3, k2=[1.0] * 3, lam=[math.nan] * 3)
    with pytest.raises(ValueError, match='k2'):
        BacksteppingGains(k1=[0.5] * 3, k2=[1.0, 1.0], lam=[0.1] * 3)
    with pytest.raises(ValueError, match='missing'):
        BacksteppingGains.from_dict({'k1': 0.5, 'k2': 1.0})
    g = BacksteppingGains.from_dict({'k1': 0.5, 'k2': 1.0, 'lambda': 0.1})
    np.testing.assert_allclose(g.natural_frequency(), math.sqrt(0.6))
    np.testing.assert_allclose(g.damping(), 1.5 / (2 * math.sqrt(0.6)))


def test_freeze_and_resume_in_closed_loop_without_a_jump():
    gains = BacksteppingGains(k1=[0.5] * 3, k2=[1.0] * 3, lam=[0.1] * 3)
    core = make_core(gains)
    start = core.reference.sample(0.0)
    x1, x2 = start.pos.copy(), np.zeros(3)
    w = np.ones(4)
    t_hold, t_release, t_end = 15.0, 27.0, 40.0
    prev = None
    errors_after = []
    for k in range(int(t_end / DT)):
        t = k * DT
        if k == int(t_hold / DT):
            core.hold(t, x1)
            assert core.held
        if k == int(t_release / DT):
            assert np.linalg.norm(x2) < 0.02  # station keeping: the vehicle came to rest
            core.release(t)
        out = core.step(t, x1, x2)
        ref = out.reference
        if prev is not None and k != int(t_hold / DT):
            assert np.max(np.abs(ref.pos - prev.pos)) < 2.0 * DT
            assert np.max(np.abs(ref.vel - prev.vel)) < 0.002
        if t >= t_release:
            errors_after.append(np.max(np.abs(x1 - ref.pos)))
        prev = ref
        x1, x2 = rk4_step(x1, x2, out.u, w)
    # the held pose was the vehicle's, and the resume is smooth: no transient on the tracking error
    assert max(errors_after) < 0.05
    assert errors_after[-1] < 0.01
