"""
The auxiliary input (11).

a null-space injection, invisible with W_hat = W (13), visible otherwise (14).
"""

import math

import numpy as np
import pytest
from rov_fdd.afd import auxiliary_input
from rov_model.model import effectiveness_matrix, generalized_force
from test_fdd_support import VEHICLE


def test_with_w_hat_equal_w_the_injection_changes_tau_by_less_than_1e_9():
    rng = np.random.default_rng(5)
    for _ in range(200):
        psi = rng.uniform(-math.pi, math.pi)
        w = rng.uniform(0.05, 1.0, 4)
        u_c = rng.uniform(-3000.0, 3000.0, 4)
        d = rng.normal(size=3) * 100.0
        t_bar = rng.uniform(0.0, 10.0)
        u_aux = auxiliary_input(t_bar, w, 500.0, 0.5, 10.0)
        tau = generalized_force(psi, w, u_c + u_aux, d, VEHICLE)
        tau0 = generalized_force(psi, w, u_c, d, VEHICLE)
        assert np.max(np.abs(tau - tau0)) < 1e-9


def test_with_a_wrong_estimate_the_injection_propagates_as_in_14():
    psi, w_hat = 0.7, np.array([1.0, 1.0, 1.0, 1.0])
    w = np.array([1.0, 1.0, 0.7, 1.0])
    u_aux = auxiliary_input(0.5, w_hat, 500.0, 0.5, 10.0)
    b = effectiveness_matrix(psi, VEHICLE)
    leaked = generalized_force(psi, w, u_aux, np.zeros(3), VEHICLE)
    np.testing.assert_allclose(leaked, b @ ((w - w_hat) * u_aux), atol=1e-9)
    assert np.linalg.norm(leaked) > 100.0


def test_shape_timing_and_amplitude():
    w_hat = np.array([1.0, 0.5, 1.0, 1.0])
    peak = auxiliary_input(0.5, w_hat, 500.0, 0.5, 10.0)  # sin(pi/2) = 1
    np.testing.assert_allclose(peak, 500.0 * np.array([1.0, -2.0, -1.0, 1.0]))
    assert np.all(auxiliary_input(-0.01, w_hat, 500.0, 0.5, 10.0) == 0.0)
    assert np.all(auxiliary_input(10.0, w_hat, 500.0, 0.5, 10.0) == 0.0)
    assert np.all(auxiliary_input(0.0, w_hat, 500.0, 0.5, 10.0) == 0.0)
    with pytest.raises(ValueError):
        auxiliary_input(1.0, [1.0, 0.0, 1.0, 1.0], 500.0, 0.5, 10.0)
