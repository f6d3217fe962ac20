"""run_graph --plant-error / launch plant_error:=: the simulated plant differs from the model."""

import math

import numpy as np
import pytest
from rov_bringup.graph import node, NODES, plant_error, plant_error_parameters
from rov_bringup.run_options import parse_args
from rov_bringup.run_report import build_summary, RunRecord, Series, SUMMARY_KEYS
from rov_model.model import DEFAULT_VEHICLE_FILE, ModelParameters, ThrusterParameters
from rov_sim.plant_error import draw_plant_error, format_factors, plant_parameters
from rov_sim.sim_node import SimNode
import yaml


@pytest.mark.parametrize('text,bound', [('0.15', 0.15), (0.05, 0.05), ('', None), (None, None)])
def test_plant_error_reads_a_fraction(text, bound):
    assert plant_error(text) == bound


@pytest.mark.parametrize('text', ['big', '1.0', '-0.1', 'nan'])
def test_a_bad_plant_error_is_one_line(text):
    with pytest.raises(ValueError) as exc:
        plant_error(text)
    assert 'plant error' in str(exc.value) and '\n' not in str(exc.value)


def test_only_the_simulator_gets_the_plant_error():
    got = {n.executable: plant_error_parameters(n, 0.15) for n in NODES}
    assert got.pop('sim_node') == {'plant_error': 0.15}
    assert all(v == {} for v in got.values()), got
    assert plant_error_parameters(node('sim_node'), None) == {}


def test_run_graph_refuses_a_plant_error_without_the_simulator(capsys):
    with pytest.raises(SystemExit) as exc:
        parse_args(['--no-sim', '--plant-error', '0.1'])
    assert exc.value.code == 2 and '--plant-error' in capsys.readouterr().err


def test_the_plant_parameters_are_the_closed_loops_draw_for_the_seed():
    model = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
    thrusters = ThrusterParameters.from_yaml(DEFAULT_VEHICLE_FILE)
    exact = plant_parameters(DEFAULT_VEHICLE_FILE, 0.0, 4)
    assert exact[0] == model and exact[1] == thrusters and exact[2] is None
    plant_model, plant_thrusters, gain, factors = plant_parameters(DEFAULT_VEHICLE_FILE, 0.15, 4)
    f = draw_plant_error(0.15, 4)
    assert plant_model.p1 == pytest.approx(model.p1 * f['p1'])
    lag = thrusters.time_constant * f['time_constant']
    assert plant_thrusters.time_constant == pytest.approx(lag)
    np.testing.assert_allclose(gain, f['gain'])
    assert factors == f and f'p1 x{f["p1"]:.3f}' in format_factors(factors)


@pytest.fixture
def scenario(tmp_path):
    path = tmp_path / 's.yaml'
    doc = {
        'name': 's',
        'duration_s': 0.1,
        'noise': False,
        'initial_state': {'x1': [0.0, 0.0, 0.0], 'x2': [0.0, 0.0, 0.0]},
        'current': {'nominal': [0.0, 0.0]},
    }
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def test_the_simulator_node_builds_the_perturbed_plant(context, scenario):
    args = ['--ros-args', '-p', f'scenario:={scenario}', '-p', 'seed:=4']
    args += ['-p', 'plant_error:=0.15']
    sim = SimNode(context=context, cli_args=args)
    try:
        plant = sim.step.plant
        f = draw_plant_error(0.15, 4)
        assert plant.params.p1 == pytest.approx(
            ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE).p1 * f['p1']
        )
        plant.step([100.0, 0.0, 0.0, 0.0])
        assert plant.truth().thrust[0] > 0.0
        assert math.isclose(plant._gain[0], f['gain'][0])
    finally:
        sim.destroy_node()


def test_the_simulator_node_refuses_a_plant_error_out_of_range(context, scenario):
    args = ['--ros-args', '-p', f'scenario:={scenario}', '-p', 'plant_error:=1.5']
    with pytest.raises(Exception) as exc:
        SimNode(context=context, cli_args=args)
    assert 'plant_error' in str(exc.value)


def test_summary_json_carries_the_factors_only_with_a_plant_error():
    rec = RunRecord('x', 0.0, *(Series.from_rows([], w) for w in (6, 3, 4, 5, 6, 10, 4)))
    assert tuple(build_summary(rec)) == SUMMARY_KEYS
    rec.extra['plant_error'] = draw_plant_error(0.1, 0)
    assert build_summary(rec)['plant_error'] == draw_plant_error(0.1, 0)
