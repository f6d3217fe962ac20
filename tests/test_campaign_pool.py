"""The campaign's distribution for a pool-sized vehicle (campaign --vehicle bluerov2_heavy)."""

import math

import pytest
from rov_eval.distribution import (
    campaign_file,
    DEFAULT_CAMPAIGN_FILE,
    draw_scenarios,
    GENERATORS,
    Params,
    VEHICLE_CAMPAIGN_FILES,
)
from rov_scenario.scenario import scenario_from_dict

POOL = VEHICLE_CAMPAIGN_FILES['bluerov2_heavy']


def test_a_bundled_profile_brings_its_distribution_unless_params_are_given(tmp_path):
    assert campaign_file(None, 'bluerov2_heavy') == POOL
    assert campaign_file(None, None) == DEFAULT_CAMPAIGN_FILE
    assert campaign_file(None, 'paper') == DEFAULT_CAMPAIGN_FILE
    own = tmp_path / 'mine.yaml'
    assert campaign_file(own, 'bluerov2_heavy') == own


@pytest.fixture(scope='module')
def pool_specs():
    p = Params.load(POOL)
    p.validate()
    return draw_scenarios(p, 3 * len(GENERATORS), 2, list(GENERATORS))


def test_every_pool_scenario_is_a_simulator_scenario_on_the_pool_mission(pool_specs):
    for spec in pool_specs:
        sc = scenario_from_dict(spec['scenario'], spec['id'])
        assert sc.duration_s == 120.0
        assert sc.reference['scale'] == 0.1 and sc.reference['from_current_pose']


def test_pool_forces_and_currents_are_within_a_small_vehicles_reach(pool_specs):
    # bluerov2_heavy reaches 129.7 N in surge and sway, 34.6 N m in yaw (capability report)
    forces, moments, currents = [], [], []
    for spec in pool_specs:
        doc = spec['scenario']
        for d in doc.get('disturbances', []):
            fx, fy, mz = d['force']
            forces.append(math.hypot(fx, fy))
            moments.append(abs(mz))
        for c in doc['current'].get('changes', []):
            currents.append(math.hypot(*c['value']))
    assert forces and moments and currents
    assert max(forces) <= 38.0 + 1e-9 and max(moments) <= 4.0 + 1e-9
    assert max(currents) <= 0.1 + 1e-9


def test_pool_faults_begin_20_s_or_more_before_the_end(pool_specs):
    onsets = [f['t'] for s in pool_specs for f in s['scenario'].get('faults', [])]
    assert onsets and max(onsets) <= 120.0 - 20.0
