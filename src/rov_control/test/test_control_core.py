"""
ControllerCore.

Parameters from controller.yaml, W_hat validation, AFD injection (5), (11) and its saturation
policy, and safe reactions to bad input.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from ros_param_file import params_for_node
import rov_control
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.allocation_qpsolvers import QpsolversAllocator
from rov_control.core import ControllerCore
from rov_model.model import effectiveness_matrix, ModelParameters, null_space_direction

CONFIG = Path(rov_control.__file__).with_name('config') / 'controller.yaml'
PARAMS = ModelParameters.from_yaml()
U_MAX = 3500.0


@pytest.fixture
def flat():
    return params_for_node(CONFIG)


@pytest.fixture
def core(flat):
    return ControllerCore.from_param_dict(flat, PARAMS, U_MAX)


def on_track(core, t):
    ref = core.reference.sample(t)
    return ref.pos.copy(), ref.vel.copy()


def test_controller_yaml_builds_the_paper_controller(flat, core):
    assert isinstance(core.allocator, ActiveSetAllocator)
    np.testing.assert_allclose(core.law.gains.natural_frequency(), math.sqrt(0.6))
    assert core.current_estimate.vx == 0.2 and core.current_estimate.vy == 0.2
    s = core.reference.sample(0.0)
    np.testing.assert_allclose(s.pos, [30.0, 0.0, math.pi / 2])
    assert core.reference.resume_ramp_s == flat['hold.resume_ramp_s']
    # every double in the file is written as a float (rclpy rejects an int for a double parameter)
    for key in ('gains.k1', 'gains.k2', 'gains.lambda', 'allocation.thrust_weights'):
        assert all(isinstance(v, float) for v in flat[key])


def test_reference_and_current_overrides_and_solver_choice(flat):
    scenario_ref = {
        'type': 'ellipse',
        'center_x': 1.0,
        'center_y': 2.0,
        'semi_axis_x': 10.0,
        'semi_axis_y': 5.0,
        'period_s': 60.0,
        'heading': 'tangent',
        'ramp_s': 5.0,
    }
    from rov_model.model import MarineCurrent

    flat = dict(flat, **{'allocation.solver': 'qpsolvers'})
    core = ControllerCore.from_param_dict(
        flat, PARAMS, U_MAX, reference_dict=scenario_ref, current_estimate=MarineCurrent(0.1, -0.1)
    )
    assert isinstance(core.allocator, QpsolversAllocator)
    np.testing.assert_allclose(core.reference.sample(0.0).pos[:2], [11.0, 2.0])
    assert core.current_estimate.vy == -0.1


@pytest.mark.parametrize(
    'change, match',
    [
        ({'allocation.solver': 'simplex'}, 'solver'),
        ({'allocation.speed': 1.0}, 'unknown'),
        ({'gains.k1': [0.5, 0.5]}, 'k1'),
        ({'reference.type': 'line'}, 'type'),
        ({'hold.resume_ramp_s': 0.0}, 'resume_ramp_s'),
        ({'hold.pause': 1.0}, 'unknown'),
        ({'current_estimate.vz': 0.0}, 'current_estimate'),
    ],
)
def test_bad_parameters_are_rejected_with_the_key_named(flat, change, match):
    with pytest.raises(ValueError, match=match):
        ControllerCore.from_param_dict(dict(flat, **change), PARAMS, U_MAX)


def test_fault_free_step_attains_the_demand(core):
    x1, x2 = on_track(core, 20.0)
    out = core.step(20.0, x1 + [0.05, 0.0, 0.0], x2)
    assert out.valid and out.allocation.feasible and not out.injection_saturated
    np.testing.assert_allclose(out.tau_c, out.tau_demand, atol=1e-6)
    np.testing.assert_allclose(out.u, out.u_c)
    np.testing.assert_allclose(out.u_aux, 0.0)
    np.testing.assert_allclose(effectiveness_matrix(x1[2], PARAMS) @ out.u_c, out.tau_c, atol=1e-6)


@pytest.mark.parametrize(
    'w', [[-1e-12, 1, 1, 1], [1, 1, 1.01, 1], [1, 1, 1], [math.nan, 1, 1, 1], [-0.5, 1, 1, 1]]
)
def test_invalid_w_hat_is_rejected_and_the_previous_kept(core, w):
    core.set_w_hat([1.0, 0.4, 0.7, 1.0])
    with pytest.raises(ValueError, match='w_hat'):
        core.set_w_hat(w)
    np.testing.assert_allclose(core.w_hat, [1.0, 0.4, 0.7, 1.0])


def test_w_hat_is_used_by_the_allocation(core):
    x1, x2 = on_track(core, 20.0)
    core.set_w_hat([1.0, 0.4, 0.7, 1.0])
    out = core.step(20.0, x1, x2)
    w = np.array([1.0, 0.4, 0.7, 1.0])
    np.testing.assert_allclose(
        effectiveness_matrix(x1[2], PARAMS) @ (w * out.u_c), out.tau_c, atol=1e-6
    )
    np.testing.assert_allclose(out.tau_c, out.tau_demand, atol=1e-6)


def test_auxiliary_input_of_11_only_inside_its_window(core):
    core.set_w_hat([1.0, 0.4, 0.7, 1.0])
    t0, a, f, dur = 30.0, 500.0, 0.5, 10.0
    core.set_afd(True, t0, a, f, dur)
    n_aux = null_space_direction(np.array([1.0, 0.4, 0.7, 1.0]))
    for t in (29.99, 30.0, 30.3, 33.7, 40.0, 40.01, 55.0):
        x1, x2 = on_track(core, t)
        out = core.step(t, x1, x2)
        if t0 <= t <= t0 + dur:
            expected = a * n_aux * math.sin(2 * math.pi * f * (t - t0))
            assert out.afd_window
        else:
            expected = np.zeros(4)
            assert not out.afd_window
        np.testing.assert_allclose(out.u_aux, expected, atol=1e-9)
        np.testing.assert_allclose(core.u_aux(t), expected, atol=1e-9)
        np.testing.assert_allclose(out.u, out.u_c + out.u_aux, atol=1e-9)
        # the injection is in the null space of B(psi) W_hat: no change of the (estimated) wrench
        w = np.array([1.0, 0.4, 0.7, 1.0])
        np.testing.assert_allclose(
            effectiveness_matrix(x1[2], PARAMS) @ (w * out.u), out.tau_c, atol=1e-6
        )
        assert not out.injection_saturated
    core.set_afd(False)
    x1, x2 = on_track(core, 33.0)
    np.testing.assert_allclose(core.step(33.0, x1, x2).u_aux, 0.0)


def test_injection_margin_is_reserved_during_the_window(core):
    """Saturation policy step 1: u_c within u_max - a |n_aux| for the whole window."""
    x1, x2 = on_track(core, 20.0)
    ahead = np.append(x2[:2] / np.linalg.norm(x2[:2]), 0.0)
    for lag in np.linspace(
        0.1, 3.0, 30
    ):  # fall behind until some thruster would use more than u_max - a
        free = core.step(20.0, x1 - lag * ahead, x2)
        if np.max(np.abs(free.u_c)) > U_MAX - 400.0:
            break
    assert np.max(np.abs(free.u_c)) > U_MAX - 400.0
    x1 = x1 - lag * ahead
    core.set_afd(True, 19.0, 500.0, 0.5, 10.0)
    out = core.step(20.0, x1, x2)
    assert np.all(np.abs(out.u_c) <= U_MAX - 500.0 + 1e-9)
    assert np.all(np.abs(out.u) <= U_MAX + 1e-9) and not out.injection_saturated
    np.testing.assert_allclose(out.unattained, out.tau_demand - out.tau_c, atol=1e-9)


def test_injection_amplitude_is_fitted_to_the_thrusters_headroom(core):
    """
    Saturation policy step 0: a |n_aux_i| > u_max (small w_hat_i) -> a_eff = u_max / max |n_aux|.

    Before the fit, a = 500 N asked 5000 N of thruster 2 at the peak: u was clipped, the injection
    left null(B W_hat) and the window was flagged saturated.
    """
    w_hat = np.array([1.0, 0.1, 1.0, 1.0])
    core.set_w_hat(w_hat)  # n_aux_2 = 10
    core.set_afd(True, 0.0, 500.0, 0.5, 10.0)
    assert core.afd_amplitude() == pytest.approx(U_MAX / 10.0)
    t = 0.5  # sin(2 pi 0.5 0.5) = 1: the peak
    x1, x2 = on_track(core, t)
    out = core.step(t, x1, x2)
    assert not out.injection_saturated
    assert abs(out.u_aux[1]) == pytest.approx(U_MAX) and np.all(np.abs(out.u) <= U_MAX + 1e-9)
    np.testing.assert_allclose(out.u, out.u_c + out.u_aux, atol=1e-9)
    b = effectiveness_matrix(x1[2], PARAMS)
    np.testing.assert_allclose(b @ (w_hat * out.u_aux), 0.0, atol=1e-6)  # still in the null space
    np.testing.assert_allclose(b @ (w_hat * out.u), out.tau_c, atol=1e-6)
    core.set_w_hat([1.0, 0.4, 0.7, 1.0])  # 500 / 0.4 = 1250 N fits: a unchanged
    assert core.afd_amplitude() == 500.0


@pytest.mark.parametrize(
    'args',
    [
        (True, 0.0, -1.0, 0.5, 10.0),
        (True, 0.0, 500.0, 0.0, 10.0),
        (True, 0.0, 500.0, 0.5, 0.0),
        (True, math.nan, 500.0, 0.5, 10.0),
        (True, 0.0, math.inf, 0.5, 10.0),
        (True, 0.0, 4000.0, 0.5, 10.0),
    ],
)
def test_invalid_afd_commands_are_rejected(core, args):
    core.set_afd(True, 1.0, 500.0, 0.5, 10.0)
    with pytest.raises(ValueError, match='AFD'):
        core.set_afd(*args)
    assert core.afd.t0 == 1.0  # previous command kept


def test_hold_and_release_through_the_core(core):
    x1, x2 = on_track(core, 40.0)
    core.hold(40.0, x1 + [0.1, 0.1, 0.0])
    assert core.held
    out = core.step(45.0, x1, x2)
    np.testing.assert_allclose(out.reference.vel, 0.0)
    np.testing.assert_allclose(out.reference.pos[:2], x1[:2] + 0.1)
    core.release(50.0)
    assert not core.held
    np.testing.assert_allclose(core.step(50.0, x1, x2).reference.pos[:2], x1[:2] + 0.1, atol=1e-9)


@pytest.mark.parametrize(
    'x1, x2',
    [
        ([0.0, math.nan, 0.0], [0.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [math.inf, 0, 0]),
        ([0.0, 0.0], [0.0, 0.0, 0.0]),
    ],
)
def test_bad_state_is_rejected(core, x1, x2):
    with pytest.raises(ValueError, match='finite'):
        core.step(1.0, x1, x2)


def test_non_finite_demand_never_reaches_the_thrusters(core):
    # a finite but absurd velocity overflows the quadratic drag of f: tau_c is not finite
    out = core.step(1.0, [30.0, 0.0, 1.0], [1e200, 0.0, 0.0])
    assert not out.valid
    assert not np.all(np.isfinite(out.tau_demand))
    np.testing.assert_array_equal(out.u, np.zeros(4))
    np.testing.assert_array_equal(out.tau_c, np.zeros(3))


def test_injection_stays_finite_for_a_vanishing_w_hat(core):
    core.set_w_hat([1.0, 5e-324, 1.0, 1.0])  # smallest positive double: 1 / w is inf
    core.set_afd(True, 0.0, 500.0, 0.5, 10.0)
    for t in (0.0, 0.5, 1.0):  # sin = 0, 1, 0
        x1, x2 = on_track(core, t)
        out = core.step(t, x1, x2)
        assert np.all(np.isfinite(out.u)) and np.all(np.isfinite(out.u_aux))
        assert np.all(np.abs(out.u) <= U_MAX + 1e-9)
    assert out.valid
