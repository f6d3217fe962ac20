"""
The attainable wrench set and the capability report (rov_control.capability) against LPs.

The module's closed forms (facets of the zonotope, gauge, edge enumeration of the N = 0 slice)
are checked against scipy.optimize.linprog over u and a vertex enumeration of the zonotope with
scipy.spatial.ConvexHull; they share no code with them.
"""

import itertools
import math

import numpy as np
import pytest
from rov_control.backstepping import BacksteppingController, BacksteppingGains
from rov_control.capability import (
    AttainableSet,
    body_wrench,
    CapabilityModel,
    CapabilityReport,
    compensation_wrench,
    LEVEL_ERROR,
    LEVEL_OK,
    LEVEL_WARN,
    reference_demands,
    ThrustLimits,
)
from rov_control.reference import EllipseReference
from rov_model.model import (
    drift,
    inertia_matrix,
    MarineCurrent,
    ModelParameters,
    rotation,
    ThrusterGeometry,
)
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

GEOMETRY = ThrusterGeometry.from_yaml()
B = GEOMETRY.matrix
U_MAX = GEOMETRY.u_max
SYMMETRIC = ThrustLimits.symmetric(U_MAX)
# T200-like: reverse thrust about 0.8 of forward, and not the same on every thruster
ASYMMETRIC = ThrustLimits((-2800.0, -2600.0, -3000.0, -2700.0), (3500.0, 3400.0, 3500.0, 3300.0))
RANK_TOL = 1e-9
CASES = {
    'healthy': ((1.0, 1.0, 1.0, 1.0), SYMMETRIC),
    'one at 0.7': ((1.0, 1.0, 0.7, 1.0), SYMMETRIC),
    'one at 0': ((1.0, 0.0, 1.0, 1.0), SYMMETRIC),
    'two at 0': ((0.0, 1.0, 1.0, 0.0), SYMMETRIC),
    'two at 0, same side': ((1.0, 0.0, 0.0, 1.0), SYMMETRIC),
    'asymmetric, healthy': ((1.0, 1.0, 1.0, 1.0), ASYMMETRIC),
    'asymmetric, one at 0.4': ((1.0, 1.0, 1.0, 0.4), ASYMMETRIC),
    'asymmetric, one at 0': ((0.0, 1.0, 1.0, 1.0), ASYMMETRIC),
}


def bounds(limits):
    return list(zip(limits.lower, limits.upper))


def lp_axis(w, limits, axis, sign):
    """Max t s.t. B W u = t sign e_axis, u_min <= u <= u_max (variables u, t)."""
    a_eq = np.hstack([B * np.asarray(w), -sign * np.eye(3)[:, [axis]]])
    r = linprog(
        [0.0, 0.0, 0.0, 0.0, -1.0],
        A_eq=a_eq,
        b_eq=np.zeros(3),
        bounds=bounds(limits) + [(0.0, None)],
        method='highs',
    )
    assert r.status == 0
    return sign * r.x[-1]


def lp_feasible(w, limits, tau):
    r = linprog(
        np.zeros(4), A_eq=B * np.asarray(w), b_eq=tau, bounds=bounds(limits), method='highs'
    )
    return r.status == 0


def lp_gauge(w, limits, tau):
    """Min s s.t. B W u = tau, s u_min <= u <= s u_max, s >= 0 (variables u, s); inf if none."""
    lo, hi = np.array(limits.lower), np.array(limits.upper)
    eye = np.eye(4)
    a_ub = np.vstack([np.hstack([eye, -hi[:, None]]), np.hstack([-eye, lo[:, None]])])
    r = linprog(
        [0.0, 0.0, 0.0, 0.0, 1.0],
        A_ub=a_ub,
        b_ub=np.zeros(8),
        A_eq=np.hstack([B * np.asarray(w), np.zeros((3, 1))]),
        b_eq=tau,
        bounds=[(None, None)] * 4 + [(0.0, None)],
        method='highs',
    )
    return r.x[-1] if r.status == 0 else math.inf


def lp_slice_support(w, limits, d):
    """Max d^T (X, Y) over the attainable set at N = 0."""
    bw = B * np.asarray(w)
    r = linprog(-(d @ bw[:2]), A_eq=bw[2:], b_eq=[0.0], bounds=bounds(limits), method='highs')
    assert r.status == 0
    return -r.fun


def hull_axis_limits(w, limits):
    """Return the axis limits from the facets of the hull of the 16 vertex images."""
    corners = np.array(list(itertools.product(*bounds(limits))))
    hull = ConvexHull(corners @ (B * np.asarray(w)).T)
    normal, offset = hull.equations[:, :3], hull.equations[:, 3]  # normal . x + offset <= 0
    out = np.zeros((3, 2))
    for k in range(3):
        out[k, 1] = np.min(-offset[normal[:, k] > 1e-12] / normal[normal[:, k] > 1e-12, k])
        out[k, 0] = np.max(-offset[normal[:, k] < -1e-12] / normal[normal[:, k] < -1e-12, k])
    return out


def attainable(w, limits):
    return AttainableSet(B, w, limits, RANK_TOL)


@pytest.mark.parametrize('case', list(CASES))
def test_axis_limits_match_the_lp_over_u(case):
    w, limits = CASES[case]
    got = attainable(w, limits).axis_limits()
    want = np.array([[lp_axis(w, limits, k, s) for s in (-1.0, 1.0)] for k in range(3)])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize(
    'case', [c for c in CASES if 'two at 0' not in c]
)  # full-rank sets: ConvexHull needs a 3-D body
def test_axis_limits_match_the_vertex_enumeration(case):
    w, limits = CASES[case]
    np.testing.assert_allclose(
        attainable(w, limits).axis_limits(), hull_axis_limits(w, limits), rtol=1e-9, atol=1e-6
    )


def test_healthy_symmetric_limits_in_closed_form():
    """W = I, |u_i| <= u_max: X, Y up to 4 u_max cos(alpha) / 2 ... by hand for Fig. 2."""
    c, s, arm = math.cos(GEOMETRY.alpha), math.sin(GEOMETRY.alpha), GEOMETRY.moment_arm
    lim = attainable((1.0, 1.0, 1.0, 1.0), SYMMETRIC).axis_limits()
    # pure surge: all four at +u_max (sway and yaw cancel); pure sway: 1, 2 at -u_max, 3, 4 at
    # +u_max; pure yaw: 1, 3 at -u_max, 2, 4 at +u_max
    np.testing.assert_allclose(
        lim,
        [
            [-4 * c * U_MAX, 4 * c * U_MAX],
            [-4 * s * U_MAX, 4 * s * U_MAX],
            [-4 * arm * U_MAX, 4 * arm * U_MAX],
        ],
        rtol=1e-12,
    )


@pytest.mark.parametrize(
    'w, rank',
    [
        ((1.0, 1.0, 1.0, 1.0), 3),
        ((1.0, 1.0, 0.7, 1.0), 3),
        ((1.0, 0.0, 1.0, 1.0), 3),
        ((0.0, 1.0, 1.0, 0.0), 2),
        ((0.0, 1.0, 0.0, 0.0), 1),
        ((0.0, 0.0, 0.0, 0.0), 0),
    ],
)
def test_rank_of_b_w_hat(w, rank):
    a = attainable(w, SYMMETRIC)
    assert a.rank == rank == np.linalg.matrix_rank(B * np.asarray(w))


@pytest.mark.parametrize('case', list(CASES))
def test_membership_and_utilisation_match_lp_feasibility(case):
    w, limits = CASES[case]
    a = attainable(w, limits)
    rng = np.random.default_rng(26)
    # points in the set's span (attained by some u) scaled to just inside and just outside, and
    # general directions (outside the span of a rank-2 set)
    inside = (rng.uniform(limits.lower, limits.upper, size=(6, 4)) * np.asarray(w)) @ B.T
    general = rng.normal(size=(4, 3)) * 3000.0
    for tau in np.vstack([inside, general]):
        g = lp_gauge(w, limits, tau)
        got = a.gauge(tau)
        if math.isinf(g):
            assert math.isinf(got)
            assert not a.contains(tau, 1e-6) and not lp_feasible(w, limits, tau)
            continue
        assert got == pytest.approx(g, rel=1e-7, abs=1e-9)
        for factor, expected in ((0.99, True), (1.01, False)):
            probe = tau * factor / g
            assert a.contains(probe, 1e-6) is expected
            assert lp_feasible(w, limits, probe) is expected


def test_the_utilisation_of_many_wrenches_at_once_is_each_ones():
    a = attainable((1.0, 1.0, 0.7, 1.0), ASYMMETRIC)
    taus = np.random.default_rng(1).normal(size=(20, 3)) * 5000.0
    np.testing.assert_allclose(a.gauge(taus), [a.gauge(t) for t in taus], rtol=1e-15)


@pytest.mark.parametrize('case', list(CASES))
def test_xy_slice_at_zero_moment_matches_the_lp_support(case):
    w, limits = CASES[case]
    a = attainable(w, limits)
    poly = a.slice_xy()
    assert poly.ndim == 2 and poly.shape[1] == 2
    for theta in np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False):
        d = np.array([math.cos(theta), math.sin(theta)])
        assert np.max(poly @ d) == pytest.approx(lp_slice_support(w, limits, d), abs=1e-6)
    # every vertex is in the set (on its boundary) at N = 0
    for p in poly:
        assert a.gauge([p[0], p[1], 0.0]) <= 1.0 + 1e-9
    if len(poly) >= 3:  # counterclockwise, convex
        edges = np.roll(poly, -1, axis=0) - poly
        turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
        assert np.all(turns > 0.0)


def test_the_slice_shrinks_to_a_segment_with_two_thrusters_lost():
    poly = attainable((0.0, 1.0, 1.0, 0.0), SYMMETRIC).slice_xy()
    assert len(poly) == 2  # thrusters 2 and 3 together give surge only at N = 0
    np.testing.assert_allclose(np.abs(poly[:, 0]), 2 * math.cos(GEOMETRY.alpha) * U_MAX)
    np.testing.assert_allclose(poly[:, 1], 0.0, atol=1e-9)


def test_the_report_ratios_levels_and_its_key_values():
    model = CapabilityModel(B, SYMMETRIC, 1e-6, RANK_TOL)
    healthy = model.report((1.0, 1.0, 1.0, 1.0))
    assert healthy.level == LEVEL_OK and healthy.rank == 3
    np.testing.assert_allclose(healthy.ratios, 1.0)
    hold = np.array([800.0, -400.0, 50.0])
    demands = np.array([[1000.0, 200.0, 30.0], [4000.0, 3000.0, 500.0], [-200.0, 10.0, 0.0]])
    r = model.report((1.0, 1.0, 0.7, 1.0), hold, demands)
    assert r.level == LEVEL_WARN
    # one thruster at w: every axis keeps (3 + w) / 4 of the healthy's (each uses all four)
    np.testing.assert_allclose(r.ratios, 0.85, rtol=1e-12)
    a = model.attainable((1.0, 1.0, 0.7, 1.0))
    assert r.peak_demand.wrench == tuple(demands[1])
    assert r.peak_demand.utilisation == pytest.approx(
        lp_gauge((1, 1, 0.7, 1), SYMMETRIC, demands[1])
    )
    assert r.compensation.utilisation == pytest.approx(a.gauge(hold)) and r.compensation.inside
    assert CapabilityReport.from_key_values(r.to_key_values()) == r
    unknown = model.report((1.0, 1.0, 0.7, 1.0))
    assert CapabilityReport.from_key_values(unknown.to_key_values()) == unknown
    beyond = model.report((1.0, 1.0, 1.0, 1.0), hold, demands * 3.0)
    assert not beyond.peak_demand.inside and beyond.compensation.inside
    assert beyond.level == LEVEL_WARN  # the mission goes on, saturated at its peak
    lost = model.report((0.0, 1.0, 1.0, 0.0), hold, demands)
    assert lost.rank == 2 and lost.level == LEVEL_ERROR
    assert not lost.compensation.inside and not lost.peak_demand.inside
    assert 'insufficient' in lost.message and 'OUTSIDE' in lost.message
    with pytest.raises(ValueError, match='capability report'):
        CapabilityReport.from_key_values({'rank': '3'})


@pytest.mark.parametrize(
    'lower, upper',
    [
        ((-1.0,) * 4, (1.0,) * 3),
        ((1.0,) * 4, (2.0,) * 4),
        ((0.0,) * 4, (0.0,) * 4),
        ((-1.0, -1.0, -1.0, math.nan), (1.0,) * 4),
    ],
)
def test_bad_thrust_limits_are_refused(lower, upper):
    with pytest.raises(ValueError, match='thrust limits'):
        ThrustLimits(lower, upper)


@pytest.mark.parametrize('w', [(1.0, 1.0, 1.0), (1.0, 1.0, 1.1, 1.0), (1.0, -0.1, 1.0, 1.0)])
def test_bad_w_hat_is_refused(w):
    with pytest.raises(ValueError, match='w_hat'):
        attainable(w, SYMMETRIC)


def test_compensation_and_mission_demand_are_the_laws_zero_error_wrenches():
    params = ModelParameters.from_yaml()
    law = BacksteppingController(params, BacksteppingGains([0.5] * 3, [1.0] * 3, [0.1] * 3))
    current = MarineCurrent(0.2, 0.2)
    x1 = np.array([3.0, -2.0, 0.6])
    want = -inertia_matrix(params) @ drift(x1, np.zeros(3), current, params)
    np.testing.assert_allclose(compensation_wrench(law, x1, current), rotation(0.6).T @ want)
    np.testing.assert_allclose(body_wrench(want, 0.6), rotation(0.6).T @ want)
    ref = EllipseReference(0.0, 0.0, 30.0, 20.0, 120.0, ramp_s=10.0)
    times = np.linspace(0.0, 130.0, 50)
    got = reference_demands(law, ref, current, times)
    for t, tau in zip(times[::7], got[::7]):
        s = ref.sample(t)
        world = inertia_matrix(params) @ (s.acc - drift(s.pos, s.vel, current, params))
        np.testing.assert_allclose(tau, rotation(s.pos[2]).T @ world, rtol=1e-9, atol=1e-6)
