"""Control allocation (4): the exact active-set solver against qpsolvers + OSQP, bounds, priority on the
allocation error, conditioning with small w_hat, and the null space of (11)."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rov_sim.model import ModelParameters, effectiveness_matrix, null_space_direction

from rov_control.allocation import ActiveSetAllocator, QpsolversAllocator, validate_w_hat

PARAMS = ModelParameters.from_yaml()
U_MAX = 3500.0
ACTIVE = ActiveSetAllocator(PARAMS, U_MAX)
REFERENCE = QpsolversAllocator(PARAMS, U_MAX)
HYP = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])

psis = st.floats(-math.pi, math.pi)
healths = st.lists(st.floats(0.05, 1.0), min_size=4, max_size=4)
demands = st.lists(st.floats(-1.6, 1.6), min_size=4, max_size=4)  # thrust-like demand, in units of u_max


def weighted_error(result, moment_weight=1.0):
    return float(np.linalg.norm(result.unattained * [1.0, 1.0, moment_weight]))


def demand(psi, w, z):
    """tau_c = B(psi) W_hat u0 with u0 = z u_max: about half of these are attainable."""
    return effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * np.asarray(z) * U_MAX)


@HYP
@given(psi=psis, w=healths, z=demands)
def test_bounds_hold_and_equality_where_feasible(psi, w, z):
    tau = demand(psi, w, z)
    for alloc in (ACTIVE, REFERENCE):
        r = alloc.allocate(tau, psi, w)
        assert np.all(np.isfinite(r.u_c))
        assert np.all(np.abs(r.u_c) <= U_MAX + 1e-9)
        np.testing.assert_allclose(r.attained, effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * r.u_c),
                                   atol=1e-8)
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
    r = ACTIVE.allocate(tau, psi, w)
    if np.all(np.abs(z) <= 1.0):
        assert r.feasible  # u0 itself is admissible, so tau is attainable
    if r.feasible:
        np.testing.assert_allclose(effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * r.u_c), tau, atol=1e-6)


@HYP
@given(psi=psis, w=healths, z=demands)
def test_solvers_agree_where_feasible(psi, w, z):
    tau = demand(psi, w, z)
    mine = ACTIVE.allocate(tau, psi, w)
    ref = REFERENCE.allocate(tau, psi, w)
    if ref.status == 'attained':  # OSQP converged on the equality-constrained QP
        assert mine.feasible
        # OSQP is first order and warm-started from the previous problem: on a solution at a vertex of
        # the box (found: psi = 0.8956, w = z = [1, 0.05, 1, 0.05], two thrusters on their limits) it
        # stops up to 2.5e-5 N (7e-9 u_max) from it over 200 random warm starts
        np.testing.assert_allclose(mine.u_c, ref.u_c, atol=1e-7 * U_MAX)
    if mine.feasible and ref.feasible:
        # weighted minimum norm: never more thrust effort than the reference
        assert np.sum(mine.u_c ** 2) <= np.sum(ref.u_c ** 2) * (1 + 1e-9) + 1e-6


@HYP
@given(psi=psis, w=healths, z=demands, seed=st.integers(0, 2 ** 32 - 1))
def test_infeasible_demands_give_the_least_allocation_error(psi, w, z, seed):
    tau = demand(psi, w, np.asarray(z) * 1.8)
    mine = ACTIVE.allocate(tau, psi, w)
    ref = REFERENCE.allocate(tau, psi, w)
    assert weighted_error(mine) <= weighted_error(ref) + 1e-6
    # and no admissible thrust vector does better (random points and the box vertices)
    b = effectiveness_matrix(psi, PARAMS) * np.asarray(w)
    rng = np.random.default_rng(seed)
    cand = np.vstack([rng.uniform(-U_MAX, U_MAX, (300, 4)),
                      U_MAX * np.array(np.meshgrid(*[[-1.0, 1.0]] * 4)).reshape(4, -1).T])
    errs = np.linalg.norm(cand @ b.T - tau, axis=1)
    assert weighted_error(mine) <= errs.min() + 1e-6
    if not mine.feasible:
        assert mine.status == 'saturated'
        assert np.linalg.norm(mine.unattained) > 0.0


@HYP
@given(psi=psis, w=healths, z=demands, bound=st.lists(st.floats(0.0, U_MAX), min_size=4, max_size=4))
def test_reduced_bounds_are_respected(psi, w, z, bound):
    tau = demand(psi, w, z)
    r = ACTIVE.allocate(tau, psi, w, bound)
    assert np.all(np.abs(r.u_c) <= np.asarray(bound) + 1e-9)
    ref = REFERENCE.allocate(tau, psi, w, bound)
    # OSQP's own accuracy is relative (eps 1e-10 on a problem scaled by |tau| ~ kN): compare with it
    assert weighted_error(r) <= weighted_error(ref) + 1e-6 + 1e-8 * float(np.linalg.norm(tau))


@HYP
@given(psi=psis, w=healths)
def test_null_space_direction_of_11(psi, w):
    n_aux = null_space_direction(np.asarray(w))
    np.testing.assert_allclose(n_aux, np.array([1.0, -1.0, -1.0, 1.0]) / np.asarray(w))
    np.testing.assert_allclose(effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * n_aux), 0.0, atol=1e-12)


def test_small_w_hat_stays_well_conditioned_and_reports_lost_authority():
    tau = np.array([7500.0, 1000.0, 300.0])  # needs all 4 thrusters: 3 give at most 3 u_max cos(alpha)
    psi = 0.0
    previous_attained = None
    for w1 in (1.0, 0.3, 1e-2, 1e-4, 1e-8, 1e-12):
        w = [w1, 1.0, 1.0, 1.0]
        r = ACTIVE.allocate(tau, psi, w)
        assert np.all(np.isfinite(r.u_c)) and np.all(np.abs(r.u_c) <= U_MAX + 1e-9)
        # thruster 1 delivers at most w1 u_max: its force vanishes, it is never asked for a huge command
        assert abs(w1 * r.u_c[0]) <= w1 * U_MAX + 1e-9
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
        if previous_attained is not None and w1 < 1e-3:
            # continuity as w1 -> 0 (no blow-up near a singular B W_hat)
            assert np.linalg.norm(r.attained - previous_attained) < 50.0
        previous_attained = r.attained
    assert not r.feasible and np.linalg.norm(r.unattained) > 100.0  # 3 thrusters cannot do it: reported


def test_three_healthy_thrusters_still_attain_a_moderate_demand():
    # any 3 columns of B_alpha are independent: full authority with one thruster nearly gone
    tau = np.array([1000.0, -500.0, 200.0])
    r = ACTIVE.allocate(tau, 1.0, [1.0, 1.0, 1e-9, 1.0])
    assert r.feasible
    np.testing.assert_allclose(r.attained, tau, atol=1e-6)


def test_warm_start_reuses_the_working_set_and_matches_a_cold_solve():
    rng = np.random.default_rng(3)
    alloc = ActiveSetAllocator(PARAMS, U_MAX)
    cold = ActiveSetAllocator(PARAMS, U_MAX)
    w = [1.0, 0.4, 0.7, 1.0]
    iterations = []
    tau0 = np.array([9000.0, 1500.0, 300.0])
    for k in range(200):
        tau = tau0 + 30.0 * rng.standard_normal(3)
        psi = 0.3 + 0.001 * k
        r = alloc.allocate(tau, psi, w)
        cold.reset()
        c = cold.allocate(tau, psi, w)
        assert not r.feasible
        np.testing.assert_allclose(r.u_c, c.u_c, atol=1e-6)
        iterations.append(r.iterations)
    assert np.mean(iterations[1:]) <= 1.5  # the previous working set is (nearly always) optimal again


def test_iteration_cap_still_returns_an_admissible_command():
    alloc = ActiveSetAllocator(PARAMS, U_MAX, max_iterations=1)
    results = [alloc.allocate([9500.0 * math.cos(a), 9500.0 * math.sin(a), 2000.0], 0.0, [1.0, 0.3, 1.0, 1.0])
               for a in np.linspace(0.0, 2 * math.pi, 25)]
    assert any(r.status == 'max_iterations' for r in results)
    for r in results:
        assert np.all(np.abs(r.u_c) <= U_MAX + 1e-9)


@pytest.mark.parametrize('w', [[0.0, 1, 1, 1], [1.2, 1, 1, 1], [1, 1, 1], [1, 1, 1, 1, 1], [math.nan, 1, 1, 1],
                               'abcd', None])
def test_invalid_w_hat_is_rejected(w):
    with pytest.raises(ValueError, match='w_hat'):
        validate_w_hat(w)
    with pytest.raises(ValueError, match='w_hat'):
        ACTIVE.allocate([0.0, 0.0, 0.0], 0.0, w)


@pytest.mark.parametrize('tau, psi', [([math.nan, 0.0, 0.0], 0.0), ([0.0, math.inf, 0.0], 0.0),
                                      ([0.0, 0.0, 0.0], math.nan), ([1.0, 2.0], 0.0)])
def test_non_finite_or_malformed_demand_is_rejected(tau, psi):
    for alloc in (ACTIVE, REFERENCE):
        with pytest.raises(ValueError):
            alloc.allocate(tau, psi, [1.0, 1.0, 1.0, 1.0])


def test_bad_settings_are_rejected():
    with pytest.raises(ValueError, match='u_max'):
        ActiveSetAllocator(PARAMS, -1.0)
    with pytest.raises(ValueError, match='thrust_weights'):
        ActiveSetAllocator(PARAMS, U_MAX, thrust_weights=[1.0, 0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match='max_iterations'):
        ActiveSetAllocator(PARAMS, U_MAX, max_iterations=0)
    with pytest.raises(ValueError, match='bounds'):
        ACTIVE.allocate([0.0, 0.0, 0.0], 0.0, [1.0] * 4, [U_MAX * 2] * 4)


def test_moment_weight_sets_the_priority_between_force_and_moment():
    tau = np.array([9000.0, 0.0, 3000.0])  # beyond the attainable set
    force_first = ActiveSetAllocator(PARAMS, U_MAX, moment_error_weight=0.01).allocate(tau, 0.0, [1.0] * 4)
    moment_first = ActiveSetAllocator(PARAMS, U_MAX, moment_error_weight=100.0).allocate(tau, 0.0, [1.0] * 4)
    assert abs(force_first.unattained[0]) < abs(moment_first.unattained[0])
    assert abs(moment_first.unattained[2]) < abs(force_first.unattained[2])


def test_reference_solver_answers_an_ill_conditioned_demand_osqp_does_not_converge_on():
    """Found by hypothesis: a w_hat near 0.1 with a thruster on its limit; OSQP reaches max_iter
    on both stages. The reference gives its clipped last iterate (flagged inexact) instead of
    raising, and the active set attains the demand."""
    tau = np.array([-1047.15817582, 2953.27825253, 3395.13719046])
    w = [0.8863523259893036, 0.6431180248281237, 0.305256903520974, 0.09967904224250537]
    ref = QpsolversAllocator(PARAMS, U_MAX).allocate(tau, 1e-12, w)
    assert ref.status in ('attained', 'attained_inexact', 'saturated_inexact')
    assert np.all(np.abs(ref.u_c) <= U_MAX + 1e-9)
    mine = ACTIVE.allocate(tau, 1e-12, w)
    assert mine.feasible and mine.status == 'attained'
    np.testing.assert_allclose(effectiveness_matrix(1e-12, PARAMS) @ (np.asarray(w) * mine.u_c), tau, atol=1e-6)


def test_solvers_agree_on_a_vertex_solution_from_any_warm_start():
    """The case hypothesis found: two thrusters exactly on their limits. OSQP, warm-started anywhere,
    lands within 1e-7 u_max of the active set's exact vertex."""
    psi, w, z = 0.8956029467365516, [1.0, 0.05, 1.0, 0.05], [1.0, 0.05, 1.0, 0.05]
    tau = demand(psi, w, z)
    mine = ACTIVE.allocate(tau, psi, w)
    np.testing.assert_allclose(mine.u_c, np.asarray(z) * U_MAX, atol=1e-9 * U_MAX)
    ref = QpsolversAllocator(PARAMS, U_MAX)
    rng = np.random.default_rng(0)
    for _ in range(20):
        ref._warm = rng.uniform(-1.0, 1.0, 4)
        r = ref.allocate(tau, psi, w)
        if r.status == 'attained':
            np.testing.assert_allclose(mine.u_c, r.u_c, atol=1e-7 * U_MAX)
