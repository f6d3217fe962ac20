"""
Building the FDD chain from the flat parameters of config/fdd.yaml (ROS 2 parameter format).

The nodes declare the same names as ROS parameters; scripts and tests read the file with
ros_param_file. Every number comes from the file: this module has no defaults of its own.
"""

from pathlib import Path
from typing import Any

import numpy as np
from ros_param_file import params_for_node
from rov_fdd.afd_timing import (
    check_points,
    PAPER,
    SEQUENTIAL,
    SequentialRule,
    STEADY,
    SteadyRule,
)
from rov_fdd.detector import FaultDetector
from rov_fdd.identification import FaultIdentifier
from rov_fdd.isolation import ActiveFaultIsolator
from rov_fdd.lowpass import design_residual_filter, FilterSpec, SosFilter
from rov_fdd.observer import SlidingModeObserver
from rov_fdd.sampling import WindowRule
from rov_fdd.sequential_step import SequentialStep
from rov_fdd.sequential_test import SequentialTest
from rov_fdd.supervisor import Supervisor
from rov_model.model import MarineCurrent, ModelParameters, thruster_geometry

DEFAULT_FDD_FILE = Path(__file__).with_name('config') / 'fdd.yaml'

VEHICLE_FDD_FILES = {
    'bluerov2_heavy': DEFAULT_FDD_FILE.with_name('fdd_bluerov2_heavy.yaml'),
    'ardusub_sitl': DEFAULT_FDD_FILE.with_name('fdd_ardusub_sitl.yaml'),  # measured on SITL
}
"""The calibrated FDD numbers of bundled vehicle profiles (scripts/calibrate.py), by profile
name: run_graph, the launch file and the closed loop overlay them on fdd.yaml for --vehicle NAME
(before --params). `paper` keeps Table 1's numbers; a lab's own profile file passes its
calibration with --params."""


def vehicle_fdd_file(vehicle: str | Path | None) -> Path | None:
    """Return the calibrated FDD file of a bundled profile (by name or its file), else None."""
    from rov_model.vehicle_files import bundled_profile_name

    return VEHICLE_FDD_FILES.get(bundled_profile_name(vehicle) or '')


def load_fdd_params(path: str | Path = DEFAULT_FDD_FILE) -> dict[str, Any]:
    """Return the flat FDD parameters (e.g. 'detection.c1') of a ROS 2 parameter file."""
    return params_for_node(path)


def _get(p: dict[str, Any], name: str) -> Any:
    if name not in p:
        raise ValueError(f"fdd parameters: missing '{name}'")
    return p[name]


def _int(p: dict[str, Any], name: str) -> int:
    value = _get(p, name)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"fdd parameter '{name}' must be an integer, got {value!r}")
    return int(value)


def _float(p: dict[str, Any], name: str) -> float:
    value = _get(p, name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"fdd parameter '{name}' must be a number, got {value!r}")
    return float(value)


def _choice(p: dict[str, Any], name: str, choices: tuple[str, ...]) -> str:
    value = _get(p, name)
    if value not in choices:
        raise ValueError(f"fdd parameter '{name}' must be one of {choices}, got {value!r}")
    return str(value)


def sequential_rule(p: dict[str, Any]) -> SequentialRule | None:
    """Return the sequential window's rule, or None for the paper's (afd_timing.window)."""
    if _choice(p, 'afd_timing.window', (PAPER, SEQUENTIAL)) == PAPER:
        return None
    return SequentialRule(
        agree_tol=_float(p, 'afd_timing.agree_tol'),
        quiet_ratio=_float(p, 'afd_timing.quiet_ratio'),
        skip_s=_float(p, 'afd_timing.skip_s'),
    )


def steady_rule(p: dict[str, Any]) -> SteadyRule | None:
    """Return the steady settle's rule, or None for the paper's fixed one (afd_timing.settle)."""
    if _choice(p, 'afd_timing.settle', (PAPER, STEADY)) == PAPER:
        return None
    return SteadyRule(
        min_settle_s=_float(p, 'afd_timing.min_settle_s'),
        steady_hold_s=_float(p, 'afd_timing.steady_hold_s'),
        steady_speed_mps=_float(p, 'afd_timing.steady_speed_mps'),
        steady_yaw_rate=_float(p, 'afd_timing.steady_yaw_rate'),
    )


def _check_points(p: dict[str, Any]) -> tuple[float, ...] | None:
    """Return the supervisor's check points: None (Delta t only) for the paper's window."""
    rule = sequential_rule(p)
    if rule is None:
        return None
    return check_points(rule.skip_s, _float(p, 'afd.frequency_hz'), _float(p, 'afd.duration_s'))


def _vector(p: dict[str, Any], name: str, n: int) -> np.ndarray:
    value = _get(p, name)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"fdd parameter '{name}' must be a list of {n} numbers, got {value!r}"
        ) from None
    if arr.shape != (n,):
        raise ValueError(f"fdd parameter '{name}' must be a list of {n} numbers, got {value!r}")
    return arr


def filter_spec(p: dict[str, Any]) -> FilterSpec:
    return FilterSpec(
        sample_rate_hz=_float(p, 'fdd.rate_hz'),
        passband_hz=_float(p, 'lowpass.passband_hz'),
        stopband_hz=_float(p, 'lowpass.stopband_hz'),
        passband_attenuation_db=_float(p, 'lowpass.passband_attenuation_db'),
        stopband_attenuation_db=_float(p, 'lowpass.stopband_attenuation_db'),
    )


def xi_scale(p: dict[str, Any], vehicle: ModelParameters) -> np.ndarray:
    """Return diag(Xi) of (10): Xi = diag(detection.xi_gain) M, M's diagonal (p1, p1, p6)."""
    return _vector(p, 'detection.xi_gain', 3) * np.array([vehicle.p1, vehicle.p1, vehicle.p6])


def build_detector(p: dict[str, Any], vehicle: ModelParameters) -> FaultDetector:
    """SMO (6)-(7) + LPF (9) + threshold (10)."""
    rate = _float(p, 'fdd.rate_hz')
    current = _vector(p, 'fdd.current_estimate', 2)
    observer = SlidingModeObserver(
        vehicle,
        MarineCurrent(float(current[0]), float(current[1])),
        _vector(p, 'observer.k', 3),
        _float(p, 'observer.rho'),
        _vector(p, 'observer.gamma', 3),
        1.0 / rate,
    )
    sos, _order, _fc = design_residual_filter(filter_spec(p))
    xi = xi_scale(p, vehicle)
    return FaultDetector(
        observer,
        SosFilter(sos, 3),
        xi,
        _float(p, 'detection.c1'),
        _float(p, 'detection.c2'),
        _float(p, 'detection.warmup_s'),
        _float(p, 'detection.max_gap_s'),
        _float(p, 'identification.thruster_time_constant_s'),
        _float(p, 'detection.max_gap_periods'),
    )


SEQUENTIAL_TESTS = ('paper', 'cusum')
"""sequential.test: paper = (10) alone (Table 1), cusum = (10) and rov_fdd.sequential_test."""


def build_sequential_test(
    p: dict[str, Any], vehicle: ModelParameters, limits: tuple
) -> SequentialTest | None:
    """
    Return the sequential test of `sequential.test` (None for paper: (10) alone).

    limits: (lower, upper) thrust per thruster, N (rov_model ThrusterParameters.bounds).
    """
    test = _get(p, 'sequential.test')
    if test not in SEQUENTIAL_TESTS:
        raise ValueError(f"fdd parameter 'sequential.test' must be one of {SEQUENTIAL_TESTS}")
    if test == 'paper':
        return None
    sos, _order, _fc = design_residual_filter(filter_spec(p))
    return SequentialTest(
        thruster_geometry(vehicle),
        SosFilter(sos, 4),
        1.0 / _float(p, 'fdd.rate_hz'),
        kappa=_float(p, 'sequential.kappa'),
        floor_n=_float(p, 'sequential.floor_n'),
        threshold_ns=_float(p, 'sequential.threshold_ns'),
        nuisance_s=_float(p, 'sequential.nuisance_s'),
        nuisance_max=_float(p, 'sequential.nuisance_max'),
        nuisance_spread_n=_float(p, 'sequential.nuisance_spread_n'),
        saturation_fraction=_float(p, 'sequential.saturation_fraction'),
        limits=limits,
        warmup_s=_float(p, 'detection.warmup_s'),
        thruster_time_constant_s=_float(p, 'identification.thruster_time_constant_s'),
    )


def build_sequential_step(
    p: dict[str, Any], vehicle: ModelParameters, limits: tuple
) -> SequentialStep | None:
    """
    Return the supervisor's sequential step of `sequential.test` (None for paper).

    The test of `build_sequential_test` on Xi xi_eq (rov_fdd.sequential_step); the caller sets it
    as the Supervisor's `sequential`. limits: (lower, upper) thrust per thruster, N.
    """
    test = build_sequential_test(p, vehicle, limits)
    return None if test is None else SequentialStep(test, xi_scale(p, vehicle))


def window_rule(p: dict[str, Any]) -> WindowRule:
    """
    Return when a window of stamped samples supports a decision.

    From fdd.yaml's isolation.min_* and max_gap_periods.
    """
    return WindowRule(
        min_coverage=_float(p, 'isolation.min_coverage'),
        max_gap_periods=_float(p, 'isolation.max_gap_periods'),
        min_samples=_int(p, 'isolation.min_samples'),
    )


def build_identifier(p: dict[str, Any], vehicle: ModelParameters) -> FaultIdentifier:
    """
    Identification on the stamped record.

    Gaps over the detector's gap limit (detection.max_gap_s, max_gap_periods) make it invalid.
    """
    sos, _order, _fc = design_residual_filter(filter_spec(p))
    return FaultIdentifier(
        vehicle,
        sos,
        _float(p, 'fdd.rate_hz'),
        _float(p, 'afd.frequency_hz'),
        _float(p, 'identification.thruster_time_constant_s'),
        _float(p, 'identification.skip_s'),
        _float(p, 'identification.w_min'),
        _float(p, 'identification.min_fit'),
        _float(p, 'identification.min_response_n'),
        rule=window_rule(p),
        max_gap_s=_float(p, 'detection.max_gap_s'),
        max_gap_periods=_float(p, 'detection.max_gap_periods'),
        max_drift=_float(p, 'identification.max_drift'),
        pair_margin=_float(p, 'identification.pair_margin'),
        consistent_fit=_float(p, 'identification.consistent_fit'),
        lagged_tau_c=True,  # build_detector gives its observer the same thruster lag
    )


def build_isolator(p: dict[str, Any], vehicle: ModelParameters) -> ActiveFaultIsolator:
    """Goertzel isolation (15) + identification, recording a pre-roll before each phase."""
    max_phase = _float(p, 'supervisor.settle_s') + _float(p, 'afd.duration_s') + 1.0
    return ActiveFaultIsolator(
        _float(p, 'fdd.rate_hz'),
        _float(p, 'afd.frequency_hz'),
        _float(p, 'isolation.window_s'),
        _vector(p, 'isolation.r_scale', 3),
        _float(p, 'isolation.c3'),
        build_identifier(p, vehicle),
        _float(p, 'identification.preroll_s'),
        max_phase,
        rule=window_rule(p),
        sequential=sequential_rule(p),
        duration_s=_float(p, 'afd.duration_s'),
    )


def build_supervisor(p: dict[str, Any]) -> Supervisor:
    return Supervisor(
        _vector(p, 'supervisor.w_hat_initial', 4),
        _float(p, 'afd.amplitude_n'),
        _float(p, 'afd.frequency_hz'),
        _float(p, 'afd.duration_s'),
        _float(p, 'supervisor.settle_s'),
        _float(p, 'supervisor.identify_hold_s'),
        _float(p, 'supervisor.persistence_s'),
        _float(p, 'supervisor.rearm_s'),
        _float(p, 'supervisor.rearm_delay_s'),
        _float(p, 'supervisor.rearm_rise_n'),
        _float(p, 'supervisor.decision_timeout_s'),
        warmup_s=_float(p, 'detection.warmup_s'),
        afd_tries=_int(p, 'supervisor.afd_tries'),
        rearm_max_s=_float(p, 'supervisor.rearm_max_s'),
        rearm_rise_window_s=_float(p, 'supervisor.rearm_rise_window_s'),
        max_gap_s=_float(p, 'detection.max_gap_s'),
        max_gap_periods=_float(p, 'detection.max_gap_periods'),
        check_points=_check_points(p),
        steady=steady_rule(p),
        scheduled_s=_float(p, 'supervisor.scheduled_s'),
    )
