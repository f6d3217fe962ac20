"""
Control allocation (4) with asymmetric thrust limits u_min_i <= u_i <= u_max_i (issue 24).

A T200 pushes 5.25 kgf forward and 4.1 kgf in reverse; a BlueROV2 mounts two of its four
horizontal thrusters backwards (bluerov2_heavy.yaml thrust_limits). The exact active-set solver
against qpsolvers + OSQP and against the attainable set of rov_control.capability, the limits
reaching the controller's clipping and the AFD headroom, and the simulator's saturation.
"""

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.allocation_qpsolvers import QpsolversAllocator
from rov_control.capability import AttainableSet
from rov_model.model import (
    effectiveness_matrix,
    rotation,
    ThrusterGeometry,
    ThrusterParameters,
    ThrustLimits,
    VEHICLE_PROFILES,
)

PROFILE = VEHICLE_PROFILES['bluerov2_heavy']
GEOMETRY = ThrusterGeometry.from_yaml(PROFILE)
LIMITS = GEOMETRY.bounds
LOWER, UPPER = np.array(LIMITS.lower), np.array(LIMITS.upper)
ACTIVE = ActiveSetAllocator(GEOMETRY)
REFERENCE = QpsolversAllocator(GEOMETRY)
HYP = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])

psis = st.floats(-math.pi, math.pi)
healths = st.lists(st.floats(0.05, 1.0), min_size=4, max_size=4)
fractions = st.lists(st.floats(-1.5, 1.5), min_size=4, max_size=4)


def _thrust(z):
    """Return u_i = z_i u_max_i for z_i >= 0, -z_i u_min_i below: inside the box for |z| <= 1."""
    z = np.asarray(z)
    return np.where(z >= 0.0, z * UPPER, -z * LOWER)


def test_the_profile_gives_the_t200s_limits_to_the_geometry():
    assert not LIMITS.is_symmetric and LIMITS.largest == 51.5
    assert LIMITS.lower == (-51.5, -40.2, -40.2, -51.5)
    assert LIMITS.upper == (40.2, 51.5, 51.5, 40.2)
    assert ThrusterParameters.from_yaml(PROFILE).bounds == LIMITS
    assert ThrusterGeometry.from_yaml().bounds.is_symmetric  # the paper's vehicle


@HYP
@given(psi=psis, w=healths, z=fractions)
def test_bounds_hold_and_the_demand_is_attained_where_it_can_be(psi, w, z):
    tau = effectiveness_matrix(psi, GEOMETRY) @ (np.asarray(w) * _thrust(z))
    for alloc in (ACTIVE, REFERENCE):
        r = alloc.allocate(tau, psi, w)
        assert np.all(r.u_c >= LOWER - 1e-9) and np.all(r.u_c <= UPPER + 1e-9)
        np.testing.assert_allclose(r.attained + r.unattained, tau, atol=1e-8)
    r = ACTIVE.allocate(tau, psi, w)
    if np.all(np.abs(z) <= 1.0):
        assert r.feasible  # u itself is admissible
    # attainable iff inside the zonotope of the limits (an independent construction)
    gauge = AttainableSet(GEOMETRY.matrix, w, LIMITS, 1e-9).gauge(rotation(psi).T @ tau)
    if gauge < 1.0 - 1e-6:
        assert r.feasible
    elif gauge > 1.0 + 1e-6:
        assert not r.feasible and np.linalg.norm(r.unattained) > 0.0


@HYP
@given(psi=psis, w=healths, z=fractions, seed=st.integers(0, 2**32 - 1))
def test_the_least_allocation_error_inside_the_asymmetric_box(psi, w, z, seed):
    tau = effectiveness_matrix(psi, GEOMETRY) @ (np.asarray(w) * _thrust(np.asarray(z) * 1.8))
    mine = ACTIVE.allocate(tau, psi, w)
    ref = REFERENCE.allocate(tau, psi, w)
    assert np.linalg.norm(mine.unattained) <= np.linalg.norm(ref.unattained) + 1e-6
    b = effectiveness_matrix(psi, GEOMETRY) * np.asarray(w)
    rng = np.random.default_rng(seed)
    corners = np.array(np.meshgrid(*[[0.0, 1.0]] * 4)).reshape(4, -1).T
    cand = np.vstack([rng.uniform(LOWER, UPPER, (300, 4)), LOWER + corners * (UPPER - LOWER)])
    assert np.linalg.norm(mine.unattained) <= np.linalg.norm(cand @ b.T - tau, axis=1).min() + 1e-6
    if ref.status == 'attained':
        np.testing.assert_allclose(mine.u_c, ref.u_c, atol=1e-7 * LIMITS.largest)


def test_a_demand_beyond_the_symmetric_bound_is_attained_with_the_stronger_sides():
    """Along each axis where the limits reach further than |u_i| <= u_max, 1.02 x that reach."""
    symmetric = ThrusterGeometry(GEOMETRY.alpha, GEOMETRY.l_x, GEOMETRY.l_y, GEOMETRY.u_max)
    healthy = (1.0,) * 4
    sym_set = AttainableSet(GEOMETRY.matrix, healthy, symmetric.bounds, 1e-9)
    asym_set = AttainableSet(GEOMETRY.matrix, healthy, LIMITS, 1e-9)
    further = 0
    for axis in np.vstack([np.eye(3), -np.eye(3)]):
        reach = 1.0 / sym_set.gauge(axis)
        tau = 1.02 * reach * axis
        assert not ActiveSetAllocator(symmetric).allocate(tau, 0.0, healthy).feasible
        r = ACTIVE.allocate(tau, 0.0, healthy)
        assert r.feasible == (asym_set.gauge(tau) <= 1.0)
        if r.feasible:
            further += 1
            assert np.max(np.abs(r.u_c)) > GEOMETRY.u_max  # a stronger side in use
    assert further == 6  # measured: every axis, both ways (two thrusters on their stronger side)


@pytest.mark.parametrize('bad', [((-1.0,) * 4, (1.0,) * 3), ((1.0,) * 4, (2.0,) * 4)])
def test_bad_box_bounds_are_refused_with_the_reason(bad):
    with pytest.raises(ValueError, match='lower <= 0 <= upper'):
        ACTIVE.allocate((1.0, 0.0, 0.0), 0.0, (1.0,) * 4, bad)


def test_a_box_inside_the_limits_is_respected():
    box = ((-10.0, -20.0, -5.0, -30.0), (30.0, 5.0, 20.0, 10.0))
    r = ACTIVE.allocate((60.0, 30.0, 2.0), 0.3, (1.0, 0.8, 1.0, 1.0), box)
    assert np.all(r.u_c >= np.array(box[0]) - 1e-9) and np.all(r.u_c <= np.array(box[1]) + 1e-9)
    ref = REFERENCE.allocate((60.0, 30.0, 2.0), 0.3, (1.0, 0.8, 1.0, 1.0), box)
    assert np.linalg.norm(r.unattained) <= np.linalg.norm(ref.unattained) + 1e-6


def test_limits_are_validated_in_the_profile_reader():
    with pytest.raises(ValueError, match='u_min <= 0 <= u_max'):
        ThrustLimits((1.0, -1.0, -1.0, -1.0), (2.0, 1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match='exactly u_min and u_max'):
        ThrustLimits.from_section({'u_min': [-1.0] * 4})
    with pytest.raises(ValueError, match='lists of 4'):
        ThrustLimits.from_section({'u_min': -1.0, 'u_max': 1.0})


def _bluerov2_core(limits=None):
    from pathlib import Path

    from ros_param_file import params_for_node
    import rov_control
    from rov_control.core import ControllerCore
    from rov_model.model import ModelParameters

    flat = params_for_node(Path(rov_control.__file__).with_name('config') / 'controller.yaml')
    thrusters = ThrusterParameters.from_yaml(PROFILE)
    u_max = thrusters.u_max if limits is None else limits.largest
    limits = thrusters.limits if limits is None else limits
    reference = {'type': 'station_keeping'}  # at the first pose: the origin below
    return ControllerCore.from_param_dict(
        flat, ModelParameters.from_yaml(PROFILE), u_max, reference, limits=limits
    )


def test_the_controller_clips_to_the_limits_and_fits_the_injection_to_the_weaker_side():
    core = _bluerov2_core()
    assert core.limits == LIMITS and core.safe_state.attainable.limits == LIMITS
    core.step(0.0, np.zeros(3), np.zeros(3))  # station keeping at the origin from here
    far = core.step(0.05, np.array([-20.0, 15.0, 2.0]), np.zeros(3))  # far off: saturated
    assert np.all(far.u >= LOWER - 1e-12) and np.all(far.u <= UPPER + 1e-12)
    assert np.max(np.abs(far.u)) > GEOMETRY.u_max  # the stronger sides in use
    core.set_afd(True, 1.0, 40.0, 0.5, 10.0)
    core.set_w_hat((1.0, 1.0, 0.8, 1.0))  # |n_aux| = [1, 1, 1.25, 1]: 40.2 N / 1.25
    assert core.afd_amplitude() == pytest.approx(40.2 / 1.25)
    for t in np.arange(1.0, 3.0, 0.05):  # the injection beside a saturated demand
        out = core.step(float(t), np.array([-20.0, 15.0, 2.0]), np.zeros(3))
        assert np.all(out.u >= LOWER - 1e-9) and np.all(out.u <= UPPER + 1e-9)
        assert np.all(out.u_c + out.u_aux >= LOWER - 1e-9)  # u_c inside the reduced box
        assert np.all(out.u_c + out.u_aux <= UPPER + 1e-9)


def test_the_injection_fits_the_weaker_side_of_each_thruster():
    """u_aux_i swings +-a |n_aux,i| both ways: a_eff from min(u_max_i, -u_min_i), not u_max."""
    weak_reverse = ThrustLimits((-30.0, -51.5, -51.5, -30.0), (51.5,) * 4)
    core = _bluerov2_core(weak_reverse)
    core.set_afd(True, 0.0, 45.0, 0.5, 10.0)
    assert core.afd_amplitude() == pytest.approx(30.0)  # healthy: |n_aux| = 1
    bounds, a_n = core._afd_constants()
    assert bounds == ((0.0, -21.5, -21.5, 0.0), (21.5, 21.5, 21.5, 21.5))
    assert [abs(x) for x in a_n] == pytest.approx([30.0] * 4)


def test_the_simulator_saturates_each_thruster_at_its_own_limits():
    from rov_model.model import ModelParameters
    from rov_scenario.scenario import scenario_from_dict
    from rov_sim.plant import Plant

    sc = scenario_from_dict(
        {
            'name': 'hand',
            'duration_s': 1.0,
            'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
            'noise': False,
        },
        '<hand>',
    )
    plant = Plant(
        ModelParameters.from_yaml(PROFILE), ThrusterParameters.from_yaml(PROFILE), sc, 0
    )
    plant.step([100.0, 100.0, -100.0, -100.0])
    assert plant._u == [40.2, 51.5, -40.2, -51.5]
