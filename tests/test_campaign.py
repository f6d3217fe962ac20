"""
The Monte Carlo campaign (rov_bringup).

Distribution, scoring, cache/resume, local and Dask execution.
"""

import json
import math
from pathlib import Path

import pytest
from rov_eval import campaign
from rov_eval.distribution import (
    CampaignError,
    CATEGORIES,
    DEFAULT_CAMPAIGN_FILE,
    draw_scenarios,
    FAULT_CATEGORIES,
    fault_free_twin,
    MODEL_ERROR,
    Params,
)
from rov_eval.scoring import aggregate, confusion, score_run
from rov_scenario import scenario
from rov_scenario.scenario import scenario_from_dict

PARAMS = Params.load()
SHORT_S = 6.0  # simulated seconds per run in the execution tests (a run is then ~0.1 s)


def test_distribution_is_seeded_and_reproducible():
    n = len(PARAMS.categories()) + 2
    a = draw_scenarios(PARAMS, n, seed=3)
    assert draw_scenarios(PARAMS, n, seed=3) == a
    assert draw_scenarios(PARAMS, 5, seed=3) == a[:5]  # scenario i does not depend on N
    b = draw_scenarios(PARAMS, n, seed=4)
    assert [s['scenario'] for s in b] != [s['scenario'] for s in a]
    pool = PARAMS.number('campaign.noise_seeds')
    assert all(0 <= s['seed'] < pool for s in a) and len({s['seed'] for s in a}) > 1
    assert [s['category'] for s in a[: len(PARAMS.categories())]] == PARAMS.categories()


@pytest.mark.parametrize('category', [c for c in CATEGORIES if c != 'sensor_timing'])
def test_every_category_gives_scenarios_the_simulator_accepts(category):
    specs = draw_scenarios(PARAMS, 6, seed=7, categories=[category])
    category = category.removeprefix(MODEL_ERROR)  # the same events on another plant
    for spec in specs:
        sc = scenario_from_dict(spec['scenario'], spec['id'])
        twin = scenario_from_dict(fault_free_twin(spec['scenario']))
        assert not twin.faults and not twin.disturbances and not twin.current_changes
        assert twin.reference == sc.reference and twin.initial_x1 == sc.initial_x1
        n_faults = {
            'single': 1,
            'incipient': 1,
            'failure': 1,
            'two_faults': 2,
            'three_faults': 3,
        }.get(category, 1 if category in FAULT_CATEGORIES else 0)
        assert len(sc.faults) == n_faults
        assert len({f.thruster for f in sc.faults}) == n_faults
        events = len(sc.disturbances) + len(sc.current_changes)
        if category == 'failure':
            assert sc.faults[0].kind == 'failure' and sc.faults[0].w == 0.0
        if category == 'incipient':
            assert sc.faults[0].kind == 'ramp'
        if category in ('current', 'disturbance') or category.startswith('fault_in_'):
            assert events == 1
        else:
            assert events == 0
        if category == 'fault_in_disturbance':
            start = (sc.disturbances or sc.current_changes)[0].t_start
            end = (sc.disturbances or sc.current_changes)[0].t_end
            assert start < sc.faults[0].t < end


def test_model_error_scenarios_carry_a_plant_of_their_own_for_the_run_and_its_twin(tmp_path):
    """Factors within +-model_error.bound per scenario; the twin runs on the same plant."""
    bound = PARAMS.number('model_error.bound')
    specs = draw_scenarios(PARAMS, 8, seed=2, categories=[MODEL_ERROR + 'single', 'fault_free'])
    perturbed = [s for s in specs if s['category'].startswith(MODEL_ERROR)]
    assert len(perturbed) == 4 and all('plant_error' not in s for s in specs if s not in perturbed)
    factors = [s['plant_error'] for s in perturbed]
    for f in factors:
        values = [v for k, v in f.items() if k != 'gain'] + f['gain']
        assert all(1.0 - bound <= v <= 1.0 + bound for v in values) and len(set(f['gain'])) == 1
    assert len({json.dumps(f, sort_keys=True) for f in factors}) == 4  # one plant per scenario
    short = [
        dict(s, scenario=dict(s['scenario'], duration_s=SHORT_S)) for s in perturbed[:1]
    ]
    done = campaign.run_campaign(short, PARAMS, tmp_path / 'cache')
    assert done['executed'] == 2  # the scenario and its twin, on the perturbed plant
    runs = [json.loads(p.read_text()) for p in (tmp_path / 'cache').glob('*.json')]
    assert all('error' not in r for r in runs), runs
    (score,) = done['scores']
    assert score['correct'] is not None and score['category'] == MODEL_ERROR + 'single'
    exact = [{k: v for k, v in s.items() if k != 'plant_error'} for s in short]
    assert campaign.run_campaign(exact, PARAMS, tmp_path / 'cache')['executed'] == 2  # no reuse


def test_sensor_timing_scenarios_are_simulator_scenarios_in_the_default_mix():
    for spec in draw_scenarios(PARAMS, 3, seed=1, categories=['sensor_timing']):
        sc = scenario_from_dict(spec['scenario'])
        assert sc.timing.odometry.dropout_rate > 0.0 or sc.timing.odometry.jitter_s > 0.0
    assert 'sensor_timing' in PARAMS.categories()  # in the default mix (issue 15)


def test_bad_parameter_files_and_options_give_clear_errors(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    fault: {t_s: [1.0\n')
    with pytest.raises(CampaignError, match='malformed YAML'):
        Params.load(bad)
    text = DEFAULT_CAMPAIGN_FILE.read_text().replace('w: [0.1, 0.9]', 'w: [0.9, 0.1]', 1)
    bad.write_text(text)
    with pytest.raises(CampaignError, match="'fault.w'"):
        Params.load(bad)
    assert campaign.main(['--params', str(bad), '--runs', '1', '--out', str(tmp_path / 'o')]) == 2
    assert "'fault.w'" in capsys.readouterr().err
    assert (
        campaign.main(
            ['--categories', 'single,bogus', '--runs', '2', '--out', str(tmp_path / 'o')]
        )
        == 2
    )
    assert "unknown category 'bogus'" in capsys.readouterr().err
    for argv in (
        ['--runs', '0'],
        ['--workers', '0'],
        ['--duration', 'nan'],
        ['--workers', '2', '--scheduler', 'x'],
    ):
        with pytest.raises(SystemExit) as exc:
            campaign.parse_args(argv)
        assert exc.value.code == 2


# ---------------------------------------------------------------- scoring on hand-made results


def _spec(category, faults=(), duration=150.0):
    return {
        'id': f'hand-{category}',
        'category': category,
        'seed': 0,
        'scenario': {'duration_s': duration, 'faults': list(faults)},
    }


def _phase(t_detect, decision, thruster=None):
    return {
        't_detect': t_detect,
        't_start': t_detect + 8.0,
        't_end': t_detect + 18.0,
        'decision': decision,
        'r': [0.0] * 3,
        'isolated_thruster': thruster,
        'w_hat': [1.0] * 4,
    }


def _result(phases, w_hat, w_true, rmse=0.2):
    return {
        'sim_time_s': 150.0,
        'afd_phases': phases,
        'w_hat_final': w_hat,
        'w_true_final': w_true,
        'tracking_rmse_m': rmse,
    }


FAULT3 = {'thruster': 3, 't': 70.0, 'kind': 'abrupt', 'w': 0.7}
TWIN = {'tracking_rmse_m': 0.15}


def _score(spec, result):
    return score_run(spec, result, TWIN, w_tolerance=0.05, failure_w_hat_max=0.01)


def test_scoring_correct_wrong_thruster_missed_and_false_alarm():
    correct = _score(
        _spec('single', [FAULT3]),
        _result([_phase(71.0, 'fault', 3)], [1, 1, 0.69, 1], [1, 1, 0.7, 1]),
    )
    wrong = _score(
        _spec('single', [FAULT3]),
        _result([_phase(71.0, 'fault', 2)], [1, 0.7, 1, 1], [1, 1, 0.7, 1]),
    )
    missed = _score(_spec('single', [FAULT3]), _result([], [1, 1, 1, 1], [1, 1, 0.7, 1]))
    false_alarm = _score(
        _spec('disturbance'), _result([_phase(40.0, 'fault', 1)], [0.8, 1, 1, 1], [1, 1, 1, 1])
    )
    quiet = _score(
        _spec('current'), _result([_phase(40.0, 'disturbance')], [1, 1, 1, 1], [1, 1, 1, 1])
    )
    assert [s['correct'] for s in (correct, wrong, missed, false_alarm, quiet)] == [
        True,
        False,
        False,
        False,
        True,
    ]
    m = confusion([correct, wrong, missed, false_alarm, quiet])
    assert m['fault'] == {
        'right thruster': 1,
        'wrong thruster': 1,
        'disturbance': 0,
        'invalid': 0,
        'not detected': 1,
    }
    assert m['no fault'] == {
        'right thruster': 0,
        'wrong thruster': 1,
        'disturbance': 1,
        'invalid': 0,
        'not detected': 0,
    }
    assert correct['faults'][0]['detection_delay_s'] == pytest.approx(1.0)
    assert correct['faults'][0]['diagnosis_delay_s'] == pytest.approx(19.0)
    assert correct['rmse_excess_m'] == pytest.approx(0.05)
    assert 'never detected' in missed['reason'] and 'without one' in false_alarm['reason']
    agg = aggregate([correct, wrong, missed, false_alarm, quiet])
    assert agg['correct'] == 2 and agg['faults'] == 3 and agg['isolated'] == 1
    assert agg['false_alarms_per_hour'] == pytest.approx(1 / (5 * 150.0 / 3600.0))


def test_scoring_sequential_faults_and_failure_clamp():
    spec = _spec('two_faults', [FAULT3, {'thruster': 1, 't': 100.0, 'kind': 'abrupt', 'w': 0.5}])
    both = _score(
        spec,
        _result(
            [_phase(71.0, 'fault', 3), _phase(101.0, 'fault', 1)],
            [0.52, 1, 0.7, 1],
            [0.5, 1, 0.7, 1],
        ),
    )
    assert both['correct'] and [e[1] for e in both['entries']] == ['right thruster'] * 2
    # a disturbance decision on a phase while a fault is pending: the fault stays pending, a later
    # phase isolates it
    late = _score(
        spec,
        _result(
            [_phase(71.0, 'disturbance'), _phase(101.0, 'fault', 3), _phase(130.0, 'fault', 1)],
            [0.5, 1, 0.7, 1],
            [0.5, 1, 0.7, 1],
        ),
    )
    assert list(late['entries']) == [
        ['fault', 'disturbance'],
        ['fault', 'right thruster'],
        ['fault', 'right thruster'],
    ]
    failure = _spec('failure', [{'thruster': 4, 't': 50.0, 'kind': 'failure'}])
    clamped = _score(failure, _result([_phase(51.0, 'fault', 4)], [1, 1, 1, 0.05], [1, 1, 1, 0.0]))
    assert clamped['correct'] is False and 'W_hat reports 0.050' in clamped['reason']
    assert clamped['faults'][0]['isolated']
    invalid = _score(_spec('single', [FAULT3]), {'error': 'RuntimeError: boom'})
    assert invalid['correct'] is None and invalid['entries'] == [] and 'boom' in invalid['reason']
    assert aggregate([invalid])['correct_rate'] is None


# ---------------------------------------------------------------- execution, cache, Dask


@pytest.fixture(scope='module')
def short_specs():
    return draw_scenarios(
        PARAMS, 3, seed=11, categories=['single', 'current', 'fault_free'], duration_s=SHORT_S
    )


def _comparable(scores):
    return json.dumps(scores, sort_keys=True)


def _distinct_runs(specs):
    """Scenarios + their twins, one per noise seed (a fault_free scenario is its own twin)."""
    return len({s['seed'] for s in specs}) + sum(1 for s in specs if s['category'] != 'fault_free')


def test_cache_resumes_and_a_second_call_runs_nothing(tmp_path, short_specs):
    n = _distinct_runs(short_specs)
    first = campaign.run_campaign(short_specs, PARAMS, tmp_path / 'cache')
    assert first['executed'] == n and first['cached'] == 0
    assert all(s['correct'] is not None for s in first['scores'])
    again = campaign.run_campaign(short_specs, PARAMS, tmp_path / 'cache')
    assert again['executed'] == 0 and again['cached'] == n
    assert _comparable(again['scores']) == _comparable(first['scores'])
    victim = sorted((tmp_path / 'cache').glob('*.json'))[0]
    victim.unlink()  # an interrupted campaign: one result missing
    resumed = campaign.run_campaign(short_specs, PARAMS, tmp_path / 'cache')
    assert resumed['executed'] == 1
    assert _comparable(resumed['scores']) == _comparable(first['scores'])


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_results_as_local_workers(tmp_path, short_specs):
    distributed = pytest.importorskip('distributed')
    local = campaign.run_campaign(short_specs, PARAMS, tmp_path / 'local', workers=2)
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cl,
        distributed.Client(cl) as client,
    ):
        on_dask = campaign.run_campaign(short_specs, PARAMS, tmp_path / 'dask', scheduler=client)
    assert on_dask['executed'] == local['executed'] == _distinct_runs(short_specs)
    assert _comparable(on_dask['scores']) == _comparable(local['scores'])


def test_cli_writes_markdown_json_and_plots(tmp_path):
    out = tmp_path / 'out'
    rc = campaign.main(
        [
            '--runs',
            '2',
            '--seed',
            '2',
            '--workers',
            '1',
            '--duration',
            str(SHORT_S),
            '--out',
            str(out),
            '--no-progress',
            '--categories',
            'single,disturbance',
        ]
    )
    assert rc == 0
    md = (out / 'campaign.md').read_text()
    assert '| single | 1 |' in md and '| disturbance | 1 |' in md and '| fault |' in md

    def no_nan(name):
        raise AssertionError(f'{name} in campaign.json')

    data = json.loads((out / 'campaign.json').read_text(), parse_constant=no_nan)
    assert data['summary']['overall']['runs'] == 2 and len(data['runs']) == 2
    for name in ('campaign_correct.png', 'campaign_delays.png', 'campaign_confusion.png'):
        assert (out / name).stat().st_size > 1000
    assert math.isclose(data['meta']['duration_s'], SHORT_S)


def test_cached_only_reports_the_finished_part_of_an_interrupted_campaign(tmp_path):
    out = tmp_path / 'out'
    common = ['--seed', '2', '--workers', '1', '--duration', str(SHORT_S), '--out', str(out)]
    common += ['--no-progress', '--categories', 'single,disturbance']
    assert campaign.main(['--runs', '2'] + common) == 0
    assert campaign.main(['--runs', '4', '--cached-only'] + common) == 0
    data = json.loads((out / 'campaign.json').read_text())
    # the two scenarios run first are reported, the two never run are not, and nothing ran
    assert data['meta']['runs'] == 2 and data['meta']['requested_runs'] == 4
    assert data['meta']['executed'] == 0 and data['meta']['missing'] >= 2
    assert [r['id'] for r in data['runs']] == [
        s['id'] for s in draw_scenarios(PARAMS, 2, 2, ['single', 'disturbance'], SHORT_S)
    ]
    assert 'Interrupted campaign' in (out / 'campaign.md').read_text()


def test_a_second_identification_of_a_faulty_thruster_is_not_a_false_alarm():
    spec = _spec('fault_in_afd', [FAULT3])
    first, second = _phase(60.0, 'fault', 3), _phase(90.0, 'fault', 3)
    first['w_hat'], second['w_hat'] = [1, 1, 0.85, 1], [1, 1, 0.7, 1]
    corrected = _score(spec, _result([first, second], [1, 1, 0.7, 1], [1, 1, 0.7, 1]))
    assert corrected['correct'] and corrected['false_fault_decisions'] == 0
    assert corrected['entries'] == [['fault', 'right thruster'], ['fault', 'right thruster']]
    # the first estimate was right: the second names the known faulty thruster again (a
    # refinement), not a healthy one; counted apart, not as a false alarm
    first['w_hat'] = [1, 1, 0.71, 1]
    repeated = _score(spec, _result([first, second], [1, 1, 0.7, 1], [1, 1, 0.7, 1]))
    assert repeated['correct'] and repeated['false_fault_decisions'] == 0
    assert repeated['refinements'] == 1 and corrected['refinements'] == 0
    assert repeated['entries'][1] == ['fault', 'right thruster']
    # naming a healthy thruster after it is a false alarm
    third = _phase(120.0, 'fault', 1)
    third['w_hat'] = [0.97, 1, 0.7, 1]
    false = _score(spec, _result([first, second, third], [0.97, 1, 0.7, 1], [1, 1, 0.7, 1]))
    assert not false['correct'] and false['false_fault_decisions'] == 1
    assert false['entries'][2] == ['no fault', 'wrong thruster']


def test_an_identification_that_also_fixes_another_pending_fault_isolates_it():
    spec = _spec('two_faults', [{'thruster': 2, 't': 8.0, 'kind': 'abrupt', 'w': 0.85}, FAULT3])
    phase = _phase(71.0, 'fault', 3)
    phase['w_hat'] = [1, 0.84, 0.7, 1]
    both = _score(spec, _result([phase], [1, 0.84, 0.7, 1], [1, 0.85, 0.7, 1]))
    assert both['correct'] and all(f['isolated'] for f in both['faults'])
    phase['w_hat'] = [1, 1, 0.7, 1]  # thruster 2 left at 1: still pending, never isolated
    one = _score(spec, _result([phase], [1, 1, 0.7, 1], [1, 0.85, 0.7, 1]))
    assert not one['correct'] and 'covered by a phase but never isolated' in one['reason']


def test_late_faults_are_split_by_their_detection_bound():
    from rov_eval.scoring import late_faults

    spec = _spec(
        'three_faults',
        [
            {'thruster': 1, 't': 20.0, 'kind': 'abrupt', 'w': 0.5},
            {'thruster': 2, 't': 60.0, 'kind': 'abrupt', 'w': 0.6},
            {'thruster': 3, 't': 100.0, 'kind': 'abrupt', 'w': 0.75},
        ],
    )
    phases = [_phase(21.4, 'fault', 1), _phase(65.0, 'fault', 2), _phase(110.0, 'fault', 3)]
    for ph, w in zip(phases, ([0.5, 1, 1, 1], [0.5, 0.6, 1, 1], [0.5, 0.6, 0.75, 1])):
        ph['w_hat'] = w
    result = _result(phases, [0.5, 0.6, 0.75, 1], [0.5, 0.6, 0.75, 1])
    without = _score(spec, result)
    assert all('detection_bound_s' not in f for f in without['faults'])
    assert late_faults(without['faults']) == {'faults': 3, 'late': 2, 'late_by_bound': None}
    result['detection_bounds'] = [
        {'thruster': 1, 't': 20.0, 'bound_s': 1.3},
        {'thruster': 2, 't': 60.0, 'bound_s': 1.5},  # seen 5 s late: the supervisor's doing
        {'thruster': 3, 't': 100.0, 'bound_s': None},  # never over (10): late whatever it does
    ]
    scored = _score(spec, result)
    assert [f['detection_bound_s'] for f in scored['faults']] == [1.3, 1.5, None]
    assert late_faults(scored['faults']) == {'faults': 3, 'late': 2, 'late_by_bound': 1}
    agg = aggregate([scored])
    assert agg['late_abrupt']['late_by_bound'] == 1
    assert agg['detection_bound_abrupt_s']['n'] == 2
    from rov_eval.report import markdown

    meta = {'runs': 1, 'seed': 0, 'runner': 'closed_loop', 'duration_s': 150.0}
    meta.update(executed=1, cached=0, wall_s=1.0)
    md = markdown(meta, campaign.summarize([scored], ['three_faults']), [scored])
    assert 'Of those 3 faults, 2 were detected more than 2 s after their onset' in md
    assert 'For 1 of them the residual that the fault itself makes' in md
    md = markdown(meta, campaign.summarize([without], ['three_faults']), [without])
    assert '2 were detected more than 2 s' in md  # bounds not computed (a graph run): not split
    assert 'the residual that the fault itself makes' not in md


def test_a_closed_loop_run_bounds_each_fault_and_detects_no_sooner():
    from rov_eval.closed_loop import run
    import yaml

    bundled = Path(scenario.__file__).with_name('scenarios') / 'fault_only.yaml'
    doc = yaml.safe_load(bundled.read_text())
    doc.update(duration_s=80.0, faults=[{'thruster': 3, 't': 72.0, 'kind': 'abrupt', 'w': 0.4}])
    s = run(doc, seed=3)
    (bound,) = s['detection_bounds']
    assert bound['thruster'] == 3 and bound['t'] == 72.0 and 0.5 < bound['bound_s'] < 3.0
    t_detect = s['afd_phases'][0]['t_detect'] - 72.0
    assert t_detect >= bound['bound_s'] - 0.3  # only noise can push the residual over sooner
