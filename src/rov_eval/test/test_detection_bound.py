"""rov_eval.detection_bound: the detection-delay bound of (9)-(10) (issue 15)."""

import numpy as np
import pytest
from rov_eval.detection_bound import BoundInputs, detection_bounds, fault_residual
from rov_fdd.config import filter_spec, load_fdd_params
from rov_fdd.lowpass import design_residual_filter, SosFilter
from rov_model.model import (
    DEFAULT_VEHICLE_FILE,
    effectiveness_matrix,
    ModelParameters,
    thruster_geometry,
)

DT = 0.005
P = load_fdd_params()
SOS = design_residual_filter(filter_spec(P))[0]
VEHICLE = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
GEOMETRY = thruster_geometry(VEHICLE)


def _inputs(thrust_n, onset_s, w, threshold_n=300.0, duration_s=30.0, thruster=1):
    t = np.arange(int(round(duration_s / DT))) * DT
    n = len(t)
    thrust = np.full((n, 4), 200.0)
    thrust[:, thruster - 1] = thrust_n
    health = np.ones((n, 4))
    health[t >= onset_s - 1e-9, thruster - 1] = w
    psi = 0.3 * np.sin(0.2 * t)  # a turning vehicle: B(psi) changes
    return BoundInputs(t, psi, thrust, health, np.ones((n, 4)), np.full(n, threshold_n))


def _bound(inputs, onset_s, thruster=1, warmup_s=5.0, persistence_s=0.1):
    return detection_bounds(inputs, VEHICLE, SOS, [(thruster, onset_s)], warmup_s, persistence_s)[
        0
    ]['bound_s']


def test_the_fault_residual_is_the_generalized_force_the_fault_takes_away():
    inputs = _inputs(1000.0, 10.0, 0.4, thruster=2)
    r = fault_residual(inputs, VEHICLE)
    for k in (0, 2500, 5000):
        b = effectiveness_matrix(float(inputs.psi[k]), VEHICLE)
        expected = b @ ((inputs.w_hat[k] - inputs.w[k]) * inputs.thrust[k])
        assert np.allclose(r[k], expected, atol=1e-9)
    assert np.allclose(r[:2000], 0.0) and np.linalg.norm(r[2500]) == pytest.approx(
        600.0 * np.linalg.norm(GEOMETRY[:, 1])
    )


def test_the_bound_is_when_the_detectors_own_filter_takes_the_residual_over_10():
    inputs = _inputs(1000.0, 10.0, 0.4)
    bound = _bound(inputs, 10.0)
    # the same crossing, step by step through the detector's SosFilter, persistence 20 steps
    lpf, run, crossed = SosFilter(SOS, 3), 0, None
    for k, row in enumerate(fault_residual(inputs, VEHICLE)):
        y = lpf.step(row)
        run = run + 1 if np.linalg.norm(y) > inputs.threshold[k] else 0
        if run >= 20 and crossed is None:
            crossed = inputs.t[k] - 10.0
    assert bound == pytest.approx(crossed, abs=1e-9)
    assert 0.5 < bound < 2.0  # the LPF's delay: a strong fault is not seen at once


def test_a_fault_under_10_has_no_bound_and_the_warm_up_delays_one():
    assert _bound(_inputs(200.0, 10.0, 0.8), 10.0) is None  # 40 N against 300 N
    early = _bound(_inputs(1000.0, 1.0, 0.4), 1.0)
    assert 4.0 <= early < 4.2  # over (10) after ~1 s, counted from the 5 s warm-up on
    weak_at_high_threshold = _bound(_inputs(1000.0, 10.0, 0.4, threshold_n=5000.0), 10.0)
    assert weak_at_high_threshold is None


def test_a_fault_starting_while_another_is_over_10_is_bounded_from_its_own_onset():
    inputs = _inputs(1000.0, 10.0, 0.4)
    both = detection_bounds(inputs, VEHICLE, SOS, [(1, 10.0), (3, 20.0)], 5.0, 0.1)
    assert both[1]['bound_s'] == pytest.approx(0.1 - DT, abs=1e-9)  # persistence after onset
    assert both[0]['bound_s'] == pytest.approx(_bound(inputs, 10.0))


def test_a_fault_after_the_end_of_the_run_or_at_its_last_steps_has_no_bound():
    inputs = _inputs(1000.0, 10.0, 0.4, duration_s=12.0)
    late = detection_bounds(inputs, VEHICLE, SOS, [(1, 11.95), (2, 40.0)], 5.0, 0.1)
    assert [b['bound_s'] for b in late] == [None, None]
