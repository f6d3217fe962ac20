"""The FDD calibration (rov_eval.calibration): its rules, its file, its command; plant error."""

import math
from pathlib import Path

import numpy as np
import pytest
from rov_bringup.graph import params_overlay
from rov_eval import calibration as cal
from rov_eval.closed_loop import overlaid_fdd_params, run
import rov_fdd.config
from rov_fdd.config import build_detector, build_isolator, build_supervisor, load_fdd_params
from rov_model.model import (
    DEFAULT_VEHICLE_FILE,
    inertia_matrix,
    ModelParameters,
    thruster_geometry,
    ThrusterParameters,
    VEHICLE_PROFILES,
)
from rov_sim.plant_error import check_factors, draw_plant_error, perturbed_plant

BLUEROV2_FDD = Path(rov_fdd.config.__file__).with_name('config') / 'fdd_bluerov2_heavy.yaml'


def test_round_up_keeps_a_bound_a_bound():
    assert cal.round_up(5.94) == 6.0
    assert cal.round_up(6.66e-4) == 6.7e-4
    assert cal.round_up(131.4) == 140.0
    assert cal.round_up(0.9) == 0.9
    with pytest.raises(cal.CalibrationError):
        cal.round_up(0.0)


def test_thrust_bound_rho_is_fdd_yaml_derivation_for_the_paper():
    # fdd.yaml: ||M^-1 B_alpha||_2 = 4.24e-4, 4 u_max = 14000 N: 5.94, rounded up to 6.0
    v = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
    u_max = ThrusterParameters.from_yaml(DEFAULT_VEHICLE_FILE).u_max
    rho = cal.thrust_bound_rho(1.0 / inertia_matrix(v).diagonal(), thruster_geometry(v), u_max)
    assert rho == pytest.approx(5.94, abs=0.01)
    assert cal.round_up(rho) == load_fdd_params()['observer.rho']


def test_threshold_line_through_hand_made_residuals():
    # residuals growing with the demand: the line through them, lowest at the reference demand
    c1, c2 = cal.threshold_line([1.0, 2.0, 3.0, 1.5], [0.0, 10.0, 20.0, 10.0], 1.0, 10.0)
    assert (c1, c2) == pytest.approx((1.0, 0.1))
    # a margin scales both
    c1, c2 = cal.threshold_line([1.0, 2.0, 3.0], [0.0, 10.0, 20.0], 2.0, 10.0)
    assert (c1, c2) == pytest.approx((2.0, 0.2))
    # a large residual at no demand: the flat line c1 = max, c2 = 0
    e, n = [5.0, 2.0, 3.0], [0.0, 10.0, 20.0]
    c1, c2 = cal.threshold_line(e, n, 1.0, 10.0)
    assert (c1, c2) == (5.0, 0.0)
    assert np.all(c1 + c2 * np.array(n) >= np.array(e))
    with pytest.raises(cal.CalibrationError):
        cal.threshold_line([1.0], [1.0, 2.0], 1.0, 1.0)


def test_threshold_line_covers_every_sample():
    rng = np.random.default_rng(3)
    n = rng.uniform(0.0, 60.0, 2000)
    e = 0.5 + 0.2 * n + rng.uniform(0.0, 1.0, n.size)
    c1, c2 = cal.threshold_line(e, n, 1.25, float(np.median(n)))
    assert np.min(c1 + c2 * n - 1.25 * e) >= -1e-9
    assert 0.2 < c2 < 0.3 and c1 < 2.0
    assert np.max(cal.threshold_ratio(e, n, c1, c2)) <= 1.0 / 1.25 + 1e-9


def test_afd_amplitude_is_a_fraction_of_the_headroom():
    assert cal.afd_amplitude(40.2, 19.5, 0.5) == 10.0  # 10.35 rounded down to 2 digits
    assert cal.afd_amplitude(3500.0, 2400.0, 0.5) == 550.0
    with pytest.raises(cal.CalibrationError, match='headroom'):
        cal.afd_amplitude(40.2, 41.0, 0.5)


def test_rayleigh_c3_of_a_known_noise_floor():
    # r_i = s sqrt(2) in every window: Rayleigh scale s, c3 = s sqrt(2 ln(3 / P_FA)) rounded up
    s = 1.0e-4
    scale, c3 = cal.rayleigh_c3([[s * math.sqrt(2.0)] * 3] * 5, 1e-6)
    assert scale == pytest.approx([s] * 3)
    assert c3 == cal.round_up(s * math.sqrt(2.0 * math.log(3e6)))


def test_plant_error_draw_is_seeded_bounded_and_perturbs_only_the_plant():
    a, b = draw_plant_error(0.15, 7), draw_plant_error(0.15, 7)
    assert a == b != draw_plant_error(0.15, 8)
    flat = [v for k, v in a.items() if k != 'gain'] + a['gain']
    assert all(0.85 <= v <= 1.15 for v in flat)
    assert len(set(a['gain'])) == 1  # one gain for the four: u_aux stays in the null space
    v = ModelParameters.from_yaml(VEHICLE_PROFILES['bluerov2_heavy'])
    th = ThrusterParameters.from_yaml(VEHICLE_PROFILES['bluerov2_heavy'])
    pv, pth, gain = perturbed_plant(v, th, a)
    assert pv.p1 == pytest.approx(v.p1 * a['p1']) and pv.alpha == pytest.approx(
        v.alpha * a['alpha']
    )
    assert pv.p4 == v.p4 and pth.u_max == th.u_max
    assert pth.time_constant == pytest.approx(th.time_constant * a['time_constant'])
    assert gain.tolist() == a['gain']
    with pytest.raises(ValueError, match='unknown'):
        check_factors({'p1': 1.1, 'mass': 1.0})
    with pytest.raises(ValueError, match='factors > 0'):
        check_factors({'gain': [1.0, 1.0, 0.0, 1.0]})


@pytest.mark.slow
def test_closed_loop_plant_error_reaches_the_plant_not_the_model():
    exact = run('pool_station', 0, vehicle='bluerov2_heavy')
    wrong = run(
        'pool_station', 0, vehicle='bluerov2_heavy', plant_error={'p2': 1.15, 'gain': [0.9] * 4}
    )
    assert 'plant_error' not in exact and wrong['plant_error']['gain'] == [0.9] * 4
    assert wrong['tracking_rmse_m'] != exact['tracking_rmse_m']


def test_closed_loop_vehicle_is_resolved_as_run_graph_does():
    with pytest.raises(ValueError, match='no such bundled profile'):
        run('pool_station', 0, vehicle='no_such_vehicle')


def test_bundled_calibration_file_overlays_the_fdd_parameters():
    own = load_fdd_params(BLUEROV2_FDD)
    assert {
        'detection.c1',
        'detection.c2',
        'observer.rho',
        'observer.gamma',
        'afd.amplitude_n',
        'isolation.c3',
        'identification.thruster_time_constant_s',
    } <= set(own)
    p = overlaid_fdd_params(BLUEROV2_FDD)
    for key, value in own.items():
        assert p[key] == value
    assert p['lowpass.passband_hz'] == load_fdd_params()['lowpass.passband_hz']
    v = ModelParameters.from_yaml(VEHICLE_PROFILES['bluerov2_heavy'])
    assert build_detector(p, v) is not None and build_isolator(p, v) is not None
    assert build_supervisor(p) is not None
    # the profile's thruster lag, the vehicle's units: c1 under one thruster's thrust
    th = ThrusterParameters.from_yaml(VEHICLE_PROFILES['bluerov2_heavy'])
    assert own['identification.thruster_time_constant_s'] == th.time_constant
    assert own['detection.c1'] < th.u_max and own['afd.amplitude_n'] < th.u_max
    # run_graph --params accepts it: every FDD node is named by '/**'
    named = set(params_overlay(BLUEROV2_FDD))
    assert {'rov_fdd_detector', 'rov_fdd_isolator', 'rov_fdd_supervisor'} <= named


def test_param_file_text_loads_as_fdd_parameters(tmp_path):
    result = {
        'vehicle': 'v',
        'plant_error': 0.1,
        'seeds': [0],
        'missions': dict.fromkeys(cal.ROLES, 'm'),
        'values': {
            'detection.c1': 0.9,
            'observer.gamma': [24.0, 24.0, 24.0],
            'isolation.c3': 1.1e-3,
        },
        'rows': [
            ('detection.c1', 0.9, 'N', 'max 0.7', 'x1.3', 'rule'),
            ('observer.gamma', [24.0] * 3, 'm/s^2', '-', '-', 'rule'),
            ('isolation.c3', 1.1e-3, 'm/s', 'max r', 'x1.2', 'rule'),
        ],
    }
    f = tmp_path / 'fdd_v.yaml'
    f.write_text(cal.param_file_text(result, 'test'))
    assert load_fdd_params(f) == {
        'detection.c1': 0.9,
        'observer.gamma': [24.0, 24.0, 24.0],
        'isolation.c3': 1.1e-3,
    }
    assert '# N; rule; measured: max 0.7; margin: x1.3' in f.read_text()


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert cal.main(['--vehicle', 'no_such_vehicle', '--quiet']) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith('calibrate: ') and '\n' not in err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    seeds: 1\n')
    assert cal.main(['--settings', str(bad), '--quiet']) == 2
    err = capsys.readouterr().err.strip()
    assert 'missing' in err and '\n' not in err
    assert cal.main(['--plant-error', '2', '--quiet']) == 2


@pytest.mark.slow
def test_calibration_smoke_run_on_the_pool_missions(tmp_path):
    # one seed, exact plant: the rules on real runs (about 30 s)
    s = cal.Settings.load()
    s.seeds, s.plant_error = 1, 0.0
    result = cal.calibrate('bluerov2_heavy', 0, s, load_fdd_params())
    v = result['values']
    assert 0.0 < v['detection.c1'] < 5.0 and v['detection.c2'] >= 0.0
    assert 0.0 < v['afd.amplitude_n'] < 40.2 and 0.0 < v['isolation.c3'] < 0.01
    f = tmp_path / 'fdd.yaml'
    f.write_text(cal.param_file_text(result, 'smoke'))
    assert load_fdd_params(f)['isolation.c3'] == v['isolation.c3']
    fault = [c for c in result['checks'] if c[0] == 'fault'][0]
    assert any(d == 'fault' and i == 2 for d, i, _ in fault[3])


def test_sequential_rules_floor_is_a_quantile_threshold_a_margin_over_the_budget():
    z = np.linspace(0.0, 2.0, 201)  # N; max_i z_i of fault-free samples
    assert cal.sequential_floor(z, 0.95) == 1.9
    assert cal.sequential_floor(z, 0.5) == 1.0
    # 2 x the largest fault-free statistic, rounded up; at least floor x 2 s
    assert cal.sequential_threshold(6.98, 1.4, 2.0, 2.0) == 14.0
    assert cal.sequential_threshold(0.0, 1.4, 2.0, 2.0) == 2.8
    # the paper's ridge: 300 N of 3500 N, in the vehicle's units
    s = cal.Settings.load()
    assert cal.round_up(s.sequential_ridge_fraction * 3500.0) == 300.0
    assert s.sequential_seeds >= 1 and 0.0 < s.sequential_floor_quantile < 1.0


def test_settings_refuse_a_floor_quantile_outside_0_1(tmp_path):
    text = cal.DEFAULT_CALIBRATION_FILE.read_text().replace(
        'sequential_floor_quantile: 0.95', 'sequential_floor_quantile: 1.5'
    )
    bad = tmp_path / 'c.yaml'
    bad.write_text(text)
    with pytest.raises(cal.CalibrationError, match='sequential_floor_quantile'):
        cal.Settings.load(bad)


def test_sequential_replay_is_the_closed_loops_test():
    """A recorded run (no phase) replayed gives the statistic the closed loop's test had."""
    p = overlaid_fdd_params(vehicle='bluerov2_heavy')
    p.update({'sequential.test': 'cusum', 'sequential.threshold_ns': 1e12, 'detection.c1': 1e12})
    p['supervisor.scheduled_s'] = 0.0  # no phase at all: the profile's scheduled test off
    out = run('pool_fault', 1, p, record=True, vehicle='bluerov2_heavy', odom_rate=25.0)
    assert out['afd_phases'] == []
    trace = cal.Trace.of(out, 0.0)
    veh = cal.vehicle_numbers('bluerov2_heavy')
    bounds = veh['thrusters'].bounds
    test = rov_fdd.config.build_sequential_test(p, veh['model'], (bounds.lower, bounds.upper))
    xi = build_detector(p, veh['model']).xi_scale
    t, stat, z = cal.sequential_replay(test, trace.replay, xi)
    assert t.shape == stat.shape == z.shape and t.shape[0] == trace.t.shape[0]
    assert out['sequential']['max_statistic_ns'] > 0.0
    assert np.max(stat) == pytest.approx(out['sequential']['max_statistic_ns'], rel=1e-9)


def test_the_bundled_bluerov2_file_has_the_sequential_numbers_in_its_units():
    own = load_fdd_params(BLUEROV2_FDD)
    th = ThrusterParameters.from_yaml(VEHICLE_PROFILES['bluerov2_heavy'])
    paper = load_fdd_params()
    for key in ('sequential.floor_n', 'sequential.threshold_ns', 'sequential.nuisance_spread_n'):
        assert 0.0 < own[key] < paper[key]
    assert own['sequential.floor_n'] < th.u_max and own['sequential.nuisance_spread_n'] < th.u_max
    assert 'measured:' in BLUEROV2_FDD.read_text().split('threshold_ns:')[0].rsplit('\n', 2)[-2]


def test_the_15_percent_calibration_sits_over_the_5_percent_one():
    """fdd_bluerov2_heavy_pe15.yaml (+-15 %, 25 Hz) lies over the profile's own (+-5 %)."""
    own = load_fdd_params(BLUEROV2_FDD)
    pe15 = load_fdd_params(BLUEROV2_FDD.with_name('fdd_bluerov2_heavy_pe15.yaml'))
    chosen = {'sequential.test', 'supervisor.scheduled_s'}  # chosen from campaigns, not calibrated
    assert set(own) - chosen == set(pe15)
    line = lambda p, n: p['detection.c1'] + p['detection.c2'] * n  # noqa: E731
    assert line(pe15, 33.0) > line(own, 33.0)
    assert pe15['sequential.floor_n'] > own['sequential.floor_n']
    assert pe15['sequential.threshold_ns'] > own['sequential.threshold_ns']
    assert (
        '--plant-error 0.15 --odom-rate 25'
        in BLUEROV2_FDD.with_name('fdd_bluerov2_heavy_pe15.yaml').read_text()
    )


def test_a_bundled_profile_brings_its_controller_values_to_the_closed_loop():
    """bluerov2_heavy's controller_bluerov2_heavy.yaml (minimum load) as run_graph passes it."""
    from ros_param_file import params_for_node
    from rov_control.controller_settings import VEHICLE_CONTROLLER_FILES
    from rov_eval.closed_loop import _ClosedLoop

    own = params_for_node(VEHICLE_CONTROLLER_FILES['bluerov2_heavy'])['allocation.min_load_n']
    assert own > 0.0
    for vehicle, expected in (('bluerov2_heavy', own), ('paper', 0.0), (None, 0.0)):
        loop = _ClosedLoop('pool_station', 0, None, vehicle, None)
        loop.set_up_controller(None)
        assert loop.core.allocator.min_load_n == expected
