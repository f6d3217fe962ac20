"""Hand-derived checks of the ROV model (1)-(3) in rov_model.model (drift f, B(psi), l_alpha)."""

import dataclasses
import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rov_model.model import (
    acceleration,
    drift,
    drift_components,
    effectiveness_matrix,
    generalized_force_components,
    inertia_matrix,
    MarineCurrent,
    ModelParameters,
    NULL_SPACE_BASIS,
    ThrusterParameters,
)
from rov_scenario.scenario import scenario_from_dict
from rov_sim.plant import Plant

P = ModelParameters.from_yaml()
finite = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False)
angle = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False)
speed = st.floats(min_value=-3.0, max_value=3.0, allow_nan=False)
force = st.floats(min_value=-4000.0, max_value=4000.0, allow_nan=False)


def test_moment_arm_is_ly_cos_plus_lx_sin():
    assert P.moment_arm == pytest.approx(P.l_y * math.cos(P.alpha) + P.l_x * math.sin(P.alpha))
    assert P.moment_arm == pytest.approx((0.7 + 1.1) / math.sqrt(2.0))


def test_inertia_matrix_is_diag_p1_p1_p6():
    assert np.array_equal(inertia_matrix(P), np.diag([6000.0, 6000.0, 6000.0]))


def test_drift_at_rest_pushes_along_the_current():
    # psi = 0, at the origin, current (0.2, 0): p1 xdd = p2 * 0.2 * 0.2 + p5 * 0.2 * 0.2, no sway,
    # no yaw moment from the current since psi = psi_c = 0 (sin(0) = 0); only the bias -p9 turns
    # it.
    f = drift(np.zeros(3), np.zeros(3), MarineCurrent(0.2, 0.0), P)
    assert f[0] == pytest.approx((1950.0 * 0.04 + 300.0 * 0.04) / 6000.0)
    assert f[1] == pytest.approx(0.0, abs=1e-15)
    assert f[2] == pytest.approx(-10.0 / 6000.0)


def test_drift_sway_weight_uses_abs_cos_for_y_when_heading_along_x():
    # psi = pi (heading -X): |cos| = 1 weights p3 on the Y channel, |sin| ~ 0 removes p2.
    f = drift(np.array([0.0, 0.0, math.pi]), np.zeros(3), MarineCurrent(0.0, -0.3), P)
    assert f[1] == pytest.approx((2920.0 * -0.3 * 0.3 + 300.0 * -0.3 * 0.3) / 6000.0, rel=1e-12)
    assert f[0] == pytest.approx(0.0, abs=1e-15)


def test_restoring_term_p4_and_quadratic_yaw_damping_p7():
    f = drift(np.array([10.0, -5.0, 0.0]), np.array([0.0, 0.0, 0.5]), MarineCurrent(0.0, 0.0), P)
    assert f[0] == pytest.approx(-2.0 * 10.0 / 6000.0)
    assert f[1] == pytest.approx(2.0 * 5.0 / 6000.0)
    assert f[2] == pytest.approx((-2500.0 * 0.25 - 10.0) / 6000.0)
    g = drift(np.zeros(3), np.array([0.0, 0.0, -0.5]), MarineCurrent(0.0, 0.0), P)
    assert g[2] == pytest.approx((2500.0 * 0.25 - 10.0) / 6000.0)


def test_yaw_moment_term_sin_half_angle_to_current():
    # Current along +Y (psi_c = pi/2), psi = 0: p6 psidd = -p8 |Vc|^2 sin(-pi/4) - p9 (turns
    # towards the current).
    f = drift(np.zeros(3), np.zeros(3), MarineCurrent(0.0, 0.2), P)
    assert f[2] == pytest.approx(
        (-300.0 * 0.04 * math.sin(-math.pi / 4.0) - 10.0) / 6000.0, rel=1e-12
    )
    # As written, the term is 4 pi periodic in psi, not 2 pi: psi + 2 pi flips its sign.
    g = drift(np.array([0.0, 0.0, 2.0 * math.pi]), np.zeros(3), MarineCurrent(0.0, 0.2), P)
    assert g[2] == pytest.approx(
        (300.0 * 0.04 * math.sin(-math.pi / 4.0) - 10.0) / 6000.0, rel=1e-12
    )


@settings(max_examples=200, deadline=None)
@given(
    x=finite,
    y=finite,
    psi=angle,
    xd=speed,
    yd=speed,
    psid=speed,
    vcx=st.floats(-1.0, 1.0),
    vcy=st.floats(-1.0, 1.0),
    tx=force,
    ty=force,
    mz=force,
)
def test_acceleration_satisfies_equation_1_as_written(
    x, y, psi, xd, yd, psid, vcx, vcy, tx, ty, mz
):
    """Plug x2_dot = f + M^-1 tau back into the left-hand sides of (1): they must equal tau."""
    xdd, ydd, psidd = acceleration(
        np.array([x, y, psi]),
        np.array([xd, yd, psid]),
        np.array([tx, ty, mz]),
        MarineCurrent(vcx, vcy),
        P,
    )
    rel = math.sqrt((vcx - xd) ** 2 + (vcy - yd) ** 2)
    vc = math.sqrt(vcx**2 + vcy**2)
    psi_c = math.atan2(vcy, vcx)
    lhs_x = (
        P.p1 * xdd
        - (P.p2 * abs(math.cos(psi)) + P.p3 * abs(math.sin(psi))) * (vcx - xd) * rel
        + P.p4 * x
        - P.p5 * vcx * vc
    )
    lhs_y = (
        P.p1 * ydd
        - (P.p2 * abs(math.sin(psi)) + P.p3 * abs(math.cos(psi))) * (vcy - yd) * rel
        + P.p4 * y
        - P.p5 * vcy * vc
    )
    lhs_psi = (
        P.p6 * psidd
        + P.p7 * psid * abs(psid)
        + P.p8 * (vcx**2 + vcy**2) * math.sin((psi - psi_c) / 2.0)
        + P.p9
    )
    assert lhs_x == pytest.approx(tx, abs=1e-6)
    assert lhs_y == pytest.approx(ty, abs=1e-6)
    assert lhs_psi == pytest.approx(mz, abs=1e-6)


@settings(max_examples=200, deadline=None)
@given(psi=angle, scale=st.floats(-5000.0, 5000.0))
def test_null_space_basis_is_in_null_of_B_for_every_psi(psi, scale):
    assert np.allclose(effectiveness_matrix(psi, P) @ (scale * NULL_SPACE_BASIS), 0.0, atol=1e-9)
    tx, ty, mz = generalized_force_components(psi, *(scale * NULL_SPACE_BASIS), P)
    assert max(abs(tx), abs(ty), abs(mz)) < 1e-9


@settings(max_examples=200, deadline=None)
@given(psi=angle, g=st.lists(force, min_size=4, max_size=4))
def test_scalar_force_path_equals_effectiveness_matrix(psi, g):
    expected = effectiveness_matrix(psi, P) @ np.array(g)
    assert np.allclose(generalized_force_components(psi, *g, P), expected, atol=1e-8)


def test_scalar_drift_path_equals_numpy_wrapper():
    x1, x2 = np.array([3.0, -2.0, 0.7]), np.array([0.4, -0.1, 0.02])
    assert np.array_equal(
        drift(x1, x2, MarineCurrent(0.3, 0.1), P),
        np.array(drift_components(*x1, *x2, 0.3, 0.1, P)),
    )


def test_steady_drift_speed_under_current_with_zero_thrust():
    """
    Zero thrust, no restoring spring (p4 = 0), no yaw bias (p9 = 0), heading along the current.

    Xdd = 0 in (1) gives p2 (Vc - v)|Vc - v| + p5 Vc |Vc| = 0, i.e. v = Vc (1 + sqrt(p5 / p2)).
    """
    params = dataclasses.replace(P, p4=0.0, p9=0.0)
    vc = 0.3
    scenario = scenario_from_dict(
        {
            'name': 'drift',
            'duration_s': 400.0,
            'noise': False,
            'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
            'current': {'nominal': [vc, 0.0]},
        }
    )
    plant = Plant(params, ThrusterParameters.from_yaml(), scenario, seed=0, dt=0.05)
    for _ in range(8000):
        plant.step([0.0, 0.0, 0.0, 0.0])
    truth = plant.truth()
    assert truth.x2[0] == pytest.approx(vc * (1.0 + math.sqrt(300.0 / 1950.0)), rel=1e-6)
    assert truth.x2[0] > vc
    assert abs(truth.x2[1]) < 1e-12 and abs(truth.x1[2]) < 1e-12
