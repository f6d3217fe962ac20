"""
Control allocation (4).

The exact active-set solver against qpsolvers + OSQP, bounds, priority on the allocation error,
conditioning with small w_hat, failed thrusters (w_hat_i = 0), the thruster geometry and the null
space of (11).
"""

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rov_control.allocation import validate_w_hat
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.allocation_qpsolvers import QpsolversAllocator
from rov_model.model import (
    effectiveness_matrix,
    ModelParameters,
    NULL_SPACE_BASIS,
    null_space_direction,
    ThrusterGeometry,
)

PARAMS = ModelParameters.from_yaml()
GEOMETRY = ThrusterGeometry.from_yaml()
U_MAX = GEOMETRY.u_max
ACTIVE = ActiveSetAllocator(GEOMETRY)
REFERENCE = QpsolversAllocator(GEOMETRY)
HYP = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])

psis = st.floats(-math.pi, math.pi)
healths = st.lists(st.floats(0.05, 1.0), min_size=4, max_size=4)
demands = st.lists(
    st.floats(-1.6, 1.6), min_size=4, max_size=4
)  # thrust-like demand, in units of u_max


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
        np.testing.assert_allclose(
            r.attained, effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * r.u_c), atol=1e-8
        )
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
    r = ACTIVE.allocate(tau, psi, w)
    if np.all(np.abs(z) <= 1.0):
        assert r.feasible  # u0 itself is admissible, so tau is attainable
    if r.feasible:
        np.testing.assert_allclose(
            effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * r.u_c), tau, atol=1e-6
        )


@HYP
@given(psi=psis, w=healths, z=demands)
def test_solvers_agree_where_feasible(psi, w, z):
    tau = demand(psi, w, z)
    mine = ACTIVE.allocate(tau, psi, w)
    ref = REFERENCE.allocate(tau, psi, w)
    if ref.status == 'attained':  # OSQP converged on the equality-constrained QP
        assert mine.feasible
        # OSQP is first order and warm-started from the previous problem: on a solution at a vertex
        # of the box (found: psi = 0.8956, w = z = [1, 0.05, 1, 0.05], two thrusters on their
        # limits) it stops up to 2.5e-5 N (7e-9 u_max) from it over 200 random warm starts
        np.testing.assert_allclose(mine.u_c, ref.u_c, atol=1e-7 * U_MAX)
    if mine.feasible and ref.feasible:
        # weighted minimum norm: never more thrust effort than the reference
        assert np.sum(mine.u_c**2) <= np.sum(ref.u_c**2) * (1 + 1e-9) + 1e-6


@HYP
@given(psi=psis, w=healths, z=demands, seed=st.integers(0, 2**32 - 1))
def test_infeasible_demands_give_the_least_allocation_error(psi, w, z, seed):
    tau = demand(psi, w, np.asarray(z) * 1.8)
    mine = ACTIVE.allocate(tau, psi, w)
    ref = REFERENCE.allocate(tau, psi, w)
    assert weighted_error(mine) <= weighted_error(ref) + 1e-6
    # and no admissible thrust vector does better (random points and the box vertices)
    b = effectiveness_matrix(psi, PARAMS) * np.asarray(w)
    rng = np.random.default_rng(seed)
    cand = np.vstack(
        [
            rng.uniform(-U_MAX, U_MAX, (300, 4)),
            U_MAX * np.array(np.meshgrid(*[[-1.0, 1.0]] * 4)).reshape(4, -1).T,
        ]
    )
    errs = np.linalg.norm(cand @ b.T - tau, axis=1)
    assert weighted_error(mine) <= errs.min() + 1e-6
    if not mine.feasible:
        assert mine.status == 'saturated'
        assert np.linalg.norm(mine.unattained) > 0.0


@HYP
@given(
    psi=psis, w=healths, z=demands, bound=st.lists(st.floats(0.0, U_MAX), min_size=4, max_size=4)
)
def test_reduced_bounds_are_respected(psi, w, z, bound):
    tau = demand(psi, w, z)
    r = ACTIVE.allocate(tau, psi, w, bound)
    assert np.all(np.abs(r.u_c) <= np.asarray(bound) + 1e-9)
    ref = REFERENCE.allocate(tau, psi, w, bound)
    # OSQP's own accuracy is relative (eps 1e-10 on a problem scaled by |tau| ~ kN): compare with
    # it
    assert weighted_error(r) <= weighted_error(ref) + 1e-6 + 1e-8 * float(np.linalg.norm(tau))


@HYP
@given(psi=psis, w=healths)
def test_null_space_direction_of_11(psi, w):
    n_aux = null_space_direction(np.asarray(w))
    np.testing.assert_allclose(n_aux, np.array([1.0, -1.0, -1.0, 1.0]) / np.asarray(w))
    np.testing.assert_allclose(
        effectiveness_matrix(psi, PARAMS) @ (np.asarray(w) * n_aux), 0.0, atol=1e-12
    )


def test_small_w_hat_stays_well_conditioned_and_reports_lost_authority():
    tau = np.array(
        [7500.0, 1000.0, 300.0]
    )  # needs all 4 thrusters: 3 give at most 3 u_max cos(alpha)
    psi = 0.0
    previous_attained = None
    for w1 in (1.0, 0.3, 1e-2, 1e-4, 1e-8, 1e-12):
        w = [w1, 1.0, 1.0, 1.0]
        r = ACTIVE.allocate(tau, psi, w)
        assert np.all(np.isfinite(r.u_c)) and np.all(np.abs(r.u_c) <= U_MAX + 1e-9)
        # thruster 1 delivers at most w1 u_max: its force vanishes, it is never asked for a huge
        # command
        assert abs(w1 * r.u_c[0]) <= w1 * U_MAX + 1e-9
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
        if previous_attained is not None and w1 < 1e-3:
            # continuity as w1 -> 0 (no blow-up near a singular B W_hat)
            assert np.linalg.norm(r.attained - previous_attained) < 50.0
        previous_attained = r.attained
    assert (
        not r.feasible and np.linalg.norm(r.unattained) > 100.0
    )  # 3 thrusters cannot do it: reported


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
    assert (
        np.mean(iterations[1:]) <= 1.5
    )  # the previous working set is (nearly always) optimal again


def test_iteration_cap_still_returns_an_admissible_command():
    alloc = ActiveSetAllocator(PARAMS, U_MAX, max_iterations=1)
    results = [
        alloc.allocate(
            [9500.0 * math.cos(a), 9500.0 * math.sin(a), 2000.0], 0.0, [1.0, 0.3, 1.0, 1.0]
        )
        for a in np.linspace(0.0, 2 * math.pi, 25)
    ]
    assert any(r.status == 'max_iterations' for r in results)
    for r in results:
        assert np.all(np.abs(r.u_c) <= U_MAX + 1e-9)


@pytest.mark.parametrize(
    'w',
    [
        [-0.1, 1, 1, 1],
        [1.2, 1, 1, 1],
        [1, 1, 1],
        [1, 1, 1, 1, 1],
        [math.nan, 1, 1, 1],
        'abcd',
        None,
    ],
)
def test_invalid_w_hat_is_rejected(w):
    with pytest.raises(ValueError, match='w_hat'):
        validate_w_hat(w)
    for alloc in (ACTIVE, REFERENCE):
        with pytest.raises(ValueError, match='w_hat'):
            alloc.allocate([0.0, 0.0, 0.0], 0.0, w)


def test_the_controller_contract_takes_a_failed_thruster():
    # issue 15: a total failure is identified as w_hat_i = 0 and the allocation runs on the other
    # three
    assert validate_w_hat([0.0, 1.0, 1.0, 1.0]) == (0.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match='w_hat'):
        validate_w_hat([-1e-12, 1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    'tau, psi',
    [
        ([math.nan, 0.0, 0.0], 0.0),
        ([0.0, math.inf, 0.0], 0.0),
        ([0.0, 0.0, 0.0], math.nan),
        ([1.0, 2.0], 0.0),
    ],
)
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
    force_first = ActiveSetAllocator(PARAMS, U_MAX, moment_error_weight=0.01).allocate(
        tau, 0.0, [1.0] * 4
    )
    moment_first = ActiveSetAllocator(PARAMS, U_MAX, moment_error_weight=100.0).allocate(
        tau, 0.0, [1.0] * 4
    )
    assert abs(force_first.unattained[0]) < abs(moment_first.unattained[0])
    assert abs(moment_first.unattained[2]) < abs(force_first.unattained[2])


def test_reference_solver_answers_an_ill_conditioned_demand_osqp_does_not_converge_on():
    """
    Found by hypothesis.

    a w_hat near 0.1 with a thruster on its limit; OSQP reaches max_iter on both stages. The
    reference gives its clipped last iterate (flagged inexact) instead of raising, and the
    active set attains the demand.
    """
    tau = np.array([-1047.15817582, 2953.27825253, 3395.13719046])
    w = [0.8863523259893036, 0.6431180248281237, 0.305256903520974, 0.09967904224250537]
    ref = QpsolversAllocator(PARAMS, U_MAX).allocate(tau, 1e-12, w)
    assert ref.status in ('attained', 'attained_inexact', 'saturated_inexact')
    assert np.all(np.abs(ref.u_c) <= U_MAX + 1e-9)
    mine = ACTIVE.allocate(tau, 1e-12, w)
    assert mine.feasible and mine.status == 'attained'
    np.testing.assert_allclose(
        effectiveness_matrix(1e-12, PARAMS) @ (np.asarray(w) * mine.u_c), tau, atol=1e-6
    )


def test_solvers_agree_on_a_vertex_solution_from_any_warm_start():
    """
    The case hypothesis found: two thrusters exactly on their limits.

    OSQP, warm-started anywhere, lands within 1e-7 u_max of the active set's exact vertex.
    """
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


# ---------------------------------------------------------------- failed thrusters: w_hat_i = 0

failed_sets = st.lists(st.integers(0, 3), min_size=1, max_size=2, unique=True)


@HYP
@given(psi=psis, w=healths, z=demands, failed=failed_sets, seed=st.integers(0, 2**32 - 1))
def test_failed_thrusters_are_commanded_zero_and_the_rest_does_its_best(psi, w, z, failed, seed):
    """
    w_hat_i = 0: B(psi) W_hat loses a column (two failed thrusters: rank 2).

    No exception, u_i = 0 for the failed ones, and no admissible command of the remaining
    thrusters gives a smaller allocation error.
    """
    w = list(w)
    for i in failed:
        w[i] = 0.0
    tau = demand(psi, [1.0] * 4, z)
    results = [alloc.allocate(tau, psi, w) for alloc in (ACTIVE, REFERENCE)]
    for r in results:
        assert np.all(np.isfinite(r.u_c)) and np.all(np.abs(r.u_c) <= U_MAX + 1e-9)
        assert all(r.u_c[i] == 0.0 for i in failed)
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
    mine, ref = results
    assert weighted_error(mine) <= weighted_error(ref) + 1e-6
    if ref.status == 'attained':
        assert mine.feasible
        np.testing.assert_allclose(mine.u_c, ref.u_c, atol=1e-7 * U_MAX)
    b = effectiveness_matrix(psi, PARAMS) * np.asarray(w)
    rng = np.random.default_rng(seed)
    cand = np.vstack(
        [
            rng.uniform(-U_MAX, U_MAX, (300, 4)),
            U_MAX * np.array(np.meshgrid(*[[-1.0, 1.0]] * 4)).reshape(4, -1).T,
        ]
    )
    assert weighted_error(mine) <= np.linalg.norm(cand @ b.T - tau, axis=1).min() + 1e-6


def test_three_thrusters_attain_what_they_can_after_a_total_failure():
    tau = np.array([1000.0, -500.0, 200.0])
    for alloc in (ACTIVE, REFERENCE):
        r = alloc.allocate(tau, 1.0, [1.0, 1.0, 0.0, 1.0])
        assert r.feasible and r.status == 'attained' and r.u_c[2] == 0.0
        np.testing.assert_allclose(r.attained, tau, atol=1e-6)
        # the limit of a vanishing health value for the healthy thrusters
        weak = alloc.allocate(tau, 1.0, [1.0, 1.0, 1e-12, 1.0])
        np.testing.assert_allclose(r.u_c[[0, 1, 3]], weak.u_c[[0, 1, 3]], atol=1e-6)


# ---------------------------------------------------------------- the thruster geometry


def test_geometry_is_the_vehicle_files_and_gives_b_psi_and_its_null_space():
    assert GEOMETRY == PARAMS.thrusters(U_MAX)
    assert (GEOMETRY.alpha, GEOMETRY.l_x, GEOMETRY.l_y) == (PARAMS.alpha, PARAMS.l_x, PARAMS.l_y)
    assert (
        GEOMETRY.moment_arm == PARAMS.moment_arm
        and GEOMETRY.geometry_constants == PARAMS.geometry_constants
    )
    assert np.array_equal(
        GEOMETRY.null_space, NULL_SPACE_BASIS
    )  # exactly: (11) and the allocator agree
    for psi in (0.0, 0.4, -2.5):
        assert np.array_equal(GEOMETRY.effectiveness(psi), effectiveness_matrix(psi, PARAMS))


@settings(max_examples=100, deadline=None)
@given(alpha=st.floats(0.05, 1.5), l_x=st.floats(0.1, 3.0), l_y=st.floats(0.1, 3.0))
def test_null_space_is_derived_from_any_geometry(alpha, l_x, l_y):
    g = ThrusterGeometry(alpha, l_x, l_y, 100.0)
    n = g.null_space
    assert np.max(np.abs(n)) == 1.0 and n[0] > 0.0
    np.testing.assert_allclose(g.matrix @ n, 0.0, atol=1e-12)


def test_degenerate_or_invalid_geometry_is_rejected():
    with pytest.raises(ValueError, match='rank'):
        ThrusterGeometry(0.0, 1.0, 0.0, 100.0)  # all thrusters along x, no moment arm
    with pytest.raises(ValueError, match='u_max'):
        ThrusterGeometry(0.7, 1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match='finite'):
        ThrusterGeometry(math.nan, 1.0, 1.0, 100.0)
    with pytest.raises(ValueError, match='ThrusterGeometry'):
        ActiveSetAllocator({'alpha': 0.7})
    with pytest.raises(ValueError, match='differs'):
        ActiveSetAllocator(GEOMETRY, 2.0 * U_MAX)


def test_the_model_parameters_form_keeps_only_the_geometry():
    legacy = ActiveSetAllocator(PARAMS, U_MAX)
    assert legacy.geometry == GEOMETRY and not hasattr(legacy, 'params')
    tau, w = np.array([9000.0, 1500.0, 300.0]), [1.0, 0.4, 0.7, 1.0]
    assert np.array_equal(
        legacy.allocate(tau, 0.3, w).u_c, ActiveSetAllocator(GEOMETRY).allocate(tau, 0.3, w).u_c
    )



LOADED = ActiveSetAllocator(GEOMETRY, min_load_n=0.1 * U_MAX)
LOADED_REFERENCE = QpsolversAllocator(GEOMETRY, min_load_n=0.1 * U_MAX)


@HYP
@given(psi=psis, w=healths, z=demands)
def test_the_minimum_load_moves_u_along_the_null_space_to_the_nearest_loaded_point(psi, w, z):
    """The same attained wrench; every |u_i| >= beta when some s allows it, else the plain u."""
    tau = demand(psi, w, z)
    plain, loaded = ACTIVE.allocate(tau, psi, w), LOADED.allocate(tau, psi, w)
    assert loaded.feasible == plain.feasible
    np.testing.assert_allclose(loaded.attained, plain.attained, atol=1e-6)
    assert np.all(np.abs(loaded.u_c) <= U_MAX + 1e-9)
    n, wv = GEOMETRY.null_space, np.asarray(w)
    shift = (loaded.u_c - plain.u_c) * wv  # in the delivered thrust: along n only
    s = (shift @ n) / (n @ n)
    np.testing.assert_allclose(shift, s * n, atol=1e-6)
    # brute force over the box's segment of the line: the nearest s with every thruster loaded
    v = wv * plain.u_c
    grid = np.linspace(-2 * U_MAX, 2 * U_MAX, 40001)
    inside = np.all(np.abs(v[None, :] + grid[:, None] * n) <= wv * U_MAX + 1e-9, axis=1)
    ok = inside & np.all(np.abs(v[None, :] + grid[:, None] * n) >= wv * 0.1 * U_MAX - 1e-9, axis=1)
    all_loaded = bool(np.all(np.abs(loaded.u_c) >= 0.1 * U_MAX - 1e-6))
    if ok.any():  # some s loads every thruster: the rule found one, no farther than the nearest
        assert all_loaded
        assert abs(s) <= np.min(np.abs(grid[ok])) + 4 * U_MAX / 40000
    elif not all_loaded:  # none at all (an admissible stretch narrower than the grid may exist)
        assert s == 0.0
    ref = LOADED_REFERENCE.allocate(tau, psi, w)
    if ref.status == 'attained' and np.all(np.abs(loaded.u_c) >= 0.1 * U_MAX + 1e-3):
        np.testing.assert_allclose(loaded.u_c, ref.u_c, atol=1e-6 * U_MAX)


def test_the_minimum_load_loads_a_thruster_the_demand_hardly_uses():
    """Minimum norm [0.02, 0.3, 0.22, 0.5] u_max (no n part): beta 0.05 u_max moves s by 0.03."""
    n = GEOMETRY.null_space
    u0 = np.array([0.02, 0.3, 0.22, 0.5]) * U_MAX
    assert abs(u0 @ n) < 1e-9
    tau = effectiveness_matrix(0.3, PARAMS) @ u0
    plain = ACTIVE.allocate(tau, 0.3, (1.0, 1.0, 1.0, 1.0))
    np.testing.assert_allclose(plain.u_c, u0, atol=1e-9)
    np.testing.assert_allclose(LOADED.allocate(tau, 0.3, (1.0,) * 4).u_c, u0 + 0.08 * U_MAX * n)
    tight = ActiveSetAllocator(GEOMETRY, min_load_n=0.05 * U_MAX)
    moved = tight.allocate(tau, 0.3, (1.0, 1.0, 1.0, 1.0))
    # the bands |s + u0_i / n_i| < 0.05 u_max: s = +0.03 u_max is the nearest end (-0.07 the other)
    np.testing.assert_allclose(moved.u_c, u0 + 0.03 * U_MAX * n, atol=1e-9)
    np.testing.assert_allclose(moved.attained, tau, atol=1e-6)


def test_a_zero_minimum_load_is_the_plain_allocation_and_bad_values_are_rejected():
    tau = demand(0.4, (1.0, 0.6, 1.0, 1.0), (0.2, -0.1, 0.4, 0.3))
    zero = ActiveSetAllocator(GEOMETRY, min_load_n=0.0).allocate(tau, 0.4, (1.0, 0.6, 1.0, 1.0))
    assert zero.u_c.tolist() == ACTIVE.allocate(tau, 0.4, (1.0, 0.6, 1.0, 1.0)).u_c.tolist()
    for bad in (0.51 * U_MAX, -1.0, math.nan, 'ten'):
        with pytest.raises(ValueError, match='min_load_n'):
            ActiveSetAllocator(GEOMETRY, min_load_n=bad)
