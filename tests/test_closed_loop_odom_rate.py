"""The closed loop, the campaign and the calibration at another odometry rate (--odom-rate)."""

import argparse

import numpy as np
import pytest
from rov_eval import calibration, campaign
from rov_eval.closed_loop import main as closed_loop_main
from rov_eval.closed_loop import run


def short(scenario: str, duration_s: float) -> dict:
    """Return a bundled scenario's document cut to duration_s (no event in it happens sooner)."""
    from rov_scenario.scenario import SCENARIO_DIR
    import yaml

    doc = yaml.safe_load((SCENARIO_DIR / f'{scenario}.yaml').read_text())
    return dict(doc, duration_s=duration_s)


def test_the_physics_rate_as_odometry_rate_is_the_run_without_one():
    doc = short('paper', 3.0)
    plain, same = run(doc, 0, record=True), run(doc, 0, record=True, odom_rate=200.0)
    np.testing.assert_array_equal(plain['trace']['u'], same['trace']['u'])
    assert plain['tracking_rmse_m'] == same['tracking_rmse_m']


def test_a_slower_odometry_steps_the_controller_per_sample_and_holds_its_command():
    doc = short('paper', 2.0)
    s = run(doc, 0, record=True, odom_rate=25.0)
    t = s['trace']['t']
    assert len(t) == 50  # 2 s at 25 Hz, not 400 physics steps
    np.testing.assert_allclose(np.diff(t), 0.04, atol=1e-9)
    assert s['sim_time_s'] == pytest.approx(2.0)
    # the plant still integrates at 200 Hz: the state at 2 s differs from a 25 Hz plant's
    assert np.all(np.isfinite(s['trace']['x1']))


POOL_FAULT_DECISIONS = [('disturbance', None), ('fault', 2), ('disturbance', None)]
"""pool_fault on bluerov2_heavy at 25 Hz (its bundled FDD file selects the CUSUM beside (10)): the
current decided a disturbance, the w2 = 0.6 loss isolated, then a CUSUM alarm latched during that
phase starts a third at its release, decided a disturbance (no fault decision)."""


def test_the_pool_mission_at_25_hz_isolates_its_fault():
    s = run('pool_fault', 0, vehicle='bluerov2_heavy', odom_rate=25.0)
    decisions = [(ph['decision'], ph['isolated_thruster']) for ph in s['afd_phases']]
    assert decisions == POOL_FAULT_DECISIONS
    assert abs(s['w_hat_final'][1] - 0.6) <= 0.05


def test_timing_faults_and_a_slower_odometry_together():
    doc = short('paper', 2.0)
    doc['timing'] = {'odometry': {'dropout_rate': 0.2}}
    s = run(doc, 3, record=True, odom_rate=50.0)
    t = s['trace']['t']
    assert 60 <= len(t) < 100  # 100 samples sent, about a fifth lost
    assert np.all(np.diff(t) >= 0.02 - 1e-9)


@pytest.mark.parametrize('rate', [30.0, -5.0, 0.0])
def test_a_rate_that_does_not_divide_the_physics_rate_is_one_line(rate, capsys):
    assert closed_loop_main(['--scenario', 'paper', '--odom-rate', str(rate), '--quiet']) == 2
    err = capsys.readouterr().err
    assert 'odom_rate_hz' in err and 'Traceback' not in err and err.count('\n') == 1


def campaign_args(**kw) -> argparse.Namespace:
    base = {'vehicle': None, 'fdd_params': None, 'plant_error': None, 'odom_rate': None}
    return argparse.Namespace(**{**base, **kw})


def test_the_campaign_passes_the_rate_to_every_run_and_its_cache_key():
    options = campaign.run_options(campaign_args(odom_rate=25.0))
    assert options['odom_rate'] == 25.0
    spec = {'scenario': short('paper', 1.0), 'seed': 0, 'runner': 'closed_loop'}
    keys = {campaign.run_key(dict(spec, **extra), 'code') for extra in ({}, {'odom_rate': 25.0})}
    assert len(keys) == 2
    assert campaign.run_options(campaign_args())['odom_rate'] is None


def test_the_campaign_refuses_a_rate_that_does_not_divide_the_physics_rate():
    with pytest.raises(campaign.CampaignError, match='--odom-rate: odom_rate_hz 30'):
        campaign.run_options(campaign_args(odom_rate=30.0))


def test_the_calibration_refuses_a_bad_rate_in_one_line(tmp_path, capsys):
    out = tmp_path / 'cal.yaml'
    code = calibration.main(['--vehicle', 'bluerov2_heavy', '--odom-rate', '33', '--quiet',
                             '--out', str(out)])
    err = capsys.readouterr().err
    assert code == 2 and 'odom_rate_hz 33' in err and 'Traceback' not in err
    assert not out.exists()


def test_the_calibration_file_names_its_odometry_rate():
    result = {
        'vehicle': 'v', 'plant_error': 0.05, 'odom_rate': 25.0, 'seeds': [0, 1], 'rows': [],
        'values': {}, 'missions': {r: f'{r}.yaml' for r in calibration.ROLES},
        'identification_error': [], 'checks': [],
    }
    assert 'odometry 25 Hz; ' in calibration.param_file_text(result, 'test')
    assert 'odometry 25 Hz; ' in calibration.format_table(result)
    assert 'odometry' not in calibration.format_table(dict(result, odom_rate=None))
