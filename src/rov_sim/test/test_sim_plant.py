"""Plant behaviour: thruster lag and saturation, W(t), exact-sample switching, noise, RK4 order."""

import math

import numpy as np
import pytest
from rov_model.model import (
    acceleration,
    effectiveness_matrix,
    MarineCurrent,
    ModelParameters,
    NULL_SPACE_BASIS,
    ThrusterParameters,
)
from rov_scenario.scenario import load_scenario, scenario_from_dict
from rov_sim.noise import NoiseParameters
from rov_sim.plant import Measurement, Plant, Truth
from scipy.integrate import solve_ivp

P = ModelParameters.from_yaml()
TH = ThrusterParameters.from_yaml()
NOISE = NoiseParameters.from_yaml()
DT = 1.0 / 200.0


def make(doc_extra=None, x1=(0.0, 0.0, 0.0), x2=(0.0, 0.0, 0.0), seed=0, **kw):
    doc = {
        'name': 'test',
        'duration_s': 200.0,
        'noise': False,
        'initial_state': {'x1': list(x1), 'x2': list(x2)},
    }
    doc.update(doc_extra or {})
    return Plant(P, TH, scenario_from_dict(doc), seed=seed, **kw)


def run(plant, u, n):
    for _ in range(n):
        plant.step(u)
    return plant


def test_parameters_come_from_vehicle_yaml():
    assert TH.u_max == 3500.0 and TH.time_constant == 0.15


def test_time_is_sample_index_times_dt_and_done_at_duration():
    plant = make({'duration_s': 1.0})
    run(plant, [0.0] * 4, 199)
    assert plant.k == 199 and not plant.done
    plant.step([0.0] * 4)
    assert plant.t == 1.0 and plant.done
    assert isinstance(plant.truth(), Truth) and isinstance(plant.measure(), Measurement)


def test_thruster_lag_step_response_is_first_order():
    plant = make()
    u = [1000.0, -400.0, 250.0, 0.0]
    for k in range(1, 201):
        plant.step(u)
        expected = np.array(u) * (1.0 - math.exp(-k * DT / 0.15))
        assert np.allclose(plant.truth().thrust, expected, rtol=1e-12, atol=1e-9)
    # after one time constant: 63.2 % of the step
    plant = run(make(), u, 30)
    assert plant.truth().thrust[0] == pytest.approx(1000.0 * (1.0 - math.exp(-1.0)), rel=1e-12)


def test_saturation_limits_command_and_delivered_thrust():
    plant = make()
    u = [1e5, -1e5, 3000.0, -3600.0]
    peak = 0.0
    for _ in range(400):
        plant.step(u)
        peak = max(peak, float(np.max(np.abs(plant.truth().thrust))))
    assert np.array_equal(plant.command, [3500.0, -3500.0, 3000.0, -3500.0])
    assert peak <= 3500.0
    assert np.allclose(plant.truth().thrust, [3500.0, -3500.0, 3000.0, -3500.0], rtol=1e-5)


def test_health_scales_delivered_force():
    """Tau = B W f: half health on thruster 1 moves the vehicle exactly like half the command."""
    faulty = make({'faults': [{'thruster': 1, 't': 0.0, 'kind': 'abrupt', 'w': 0.5}]})
    healthy = make()
    for _ in range(400):
        faulty.step([2000.0, 300.0, 0.0, -100.0])
        healthy.step([1000.0, 300.0, 0.0, -100.0])
    a, b = faulty.truth(), healthy.truth()
    assert np.allclose(a.x1, b.x1, atol=1e-12) and np.allclose(a.x2, b.x2, atol=1e-12)
    assert a.thrust[0] == pytest.approx(2.0 * b.thrust[0])


def test_failed_thruster_delivers_nothing():
    failed = make({'faults': [{'thruster': 4, 't': 0.0, 'kind': 'failure'}]})
    idle = make()
    run(failed, [0.0, 0.0, 0.0, 3000.0], 400)
    run(idle, [0.0] * 4, 400)
    assert np.allclose(failed.truth().x1, idle.truth().x1, atol=1e-12)
    assert failed.truth().w[3] == 0.0


def test_null_space_command_has_no_effect_when_healthy_but_does_when_faulty():
    u = list(1000.0 * NULL_SPACE_BASIS)
    moved, idle = make(x2=(0.5, 0.2, 0.05)), make(x2=(0.5, 0.2, 0.05))
    run(moved, u, 600)
    run(idle, [0.0] * 4, 600)
    assert np.allclose(moved.truth().x1, idle.truth().x1, atol=1e-9)
    faulty = make(
        {'faults': [{'thruster': 3, 't': 0.0, 'kind': 'abrupt', 'w': 0.7}]}, x2=(0.5, 0.2, 0.05)
    )
    run(faulty, u, 600)
    assert np.linalg.norm(faulty.truth().x1 - idle.truth().x1) > 1e-2


def test_paper_conditions_switch_on_at_the_exact_sample():
    paper = load_scenario('paper')
    assert paper.health_at(70.0 - DT) == (1.0, 1.0, 1.0, 1.0)
    assert paper.health_at(14000 * DT) == (1.0, 1.0, 0.7, 1.0)
    assert paper.health_at(22000 * DT) == (1.0, 0.4, 0.7, 1.0)
    assert paper.current_at(5999 * DT) == MarineCurrent(0.2, 0.2)
    assert paper.current_at(6000 * DT) == MarineCurrent(0.3, 0.1)
    assert paper.current_at(11999 * DT) == MarineCurrent(0.3, 0.1)
    assert paper.current_at(12000 * DT) == MarineCurrent(0.2, 0.2)


def test_fault_changes_the_trajectory_from_the_fault_sample_on():
    """Same runs with and without C2: identical up to sample t = 70 s, different right after it."""
    t_fault = 2.0
    doc = {'current': {'nominal': [0.2, 0.2]}}
    with_fault = make(
        {**doc, 'faults': [{'thruster': 3, 't': t_fault, 'kind': 'abrupt', 'w': 0.7}]}
    )
    without = make(doc)
    u = [800.0, 600.0, 900.0, 700.0]
    n = round(t_fault / DT)
    for k in range(n):
        assert with_fault.truth().w[2] == 1.0, k
        with_fault.step(u)
        without.step(u)
    assert np.array_equal(with_fault.truth().x2, without.truth().x2)
    assert with_fault.truth().w[2] == 0.7 and without.truth().w[2] == 1.0
    with_fault.step(u)
    without.step(u)
    assert not np.array_equal(with_fault.truth().x2, without.truth().x2)


def test_impulse_step_and_sinusoid_disturbances_at_exact_samples():
    plant = make(
        {
            'disturbances': [
                {
                    'kind': 'impulse',
                    't_start': 0.5,
                    'duration': 0.25,
                    'force': [100.0, -200.0, 30.0],
                },
                {'kind': 'step', 't_start': 1.0, 'force': [0.0, 50.0, 0.0]},
                {
                    'kind': 'sinusoid',
                    't_start': 2.0,
                    't_end': 4.0,
                    'force': [10.0, 0.0, -20.0],
                    'frequency_hz': 0.5,
                    'phase_rad': 0.0,
                },
            ]
        }
    )
    seen = {}
    for _ in range(1000):
        seen[plant.k] = plant.truth().d
        plant.step([0.0] * 4)
    assert np.array_equal(seen[99], [0.0, 0.0, 0.0])
    assert np.array_equal(seen[100], [100.0, -200.0, 30.0])
    assert np.array_equal(seen[149], [100.0, -200.0, 30.0])
    assert np.array_equal(seen[150], [0.0, 0.0, 0.0])
    assert np.array_equal(seen[200], [0.0, 50.0, 0.0])
    assert np.array_equal(seen[400], [0.0, 50.0, 0.0])
    t = 450 * DT
    s = math.sin(2.0 * math.pi * 0.5 * (t - 2.0))
    assert np.allclose(seen[450], [10.0 * s, 50.0, -20.0 * s], atol=1e-12)
    assert np.array_equal(seen[800], [0.0, 50.0, 0.0])


def test_impulse_changes_momentum_by_its_integral():
    """2000 N for 0.5 s along Y on p1 = 6000 kg at rest, no current: dv ~ 1000/6000 m/s."""
    plant = make(
        {
            'disturbances': [
                {'kind': 'impulse', 't_start': 0.1, 'duration': 0.5, 'force': [0.0, 2000.0, 0.0]}
            ]
        }
    )
    run(plant, [0.0] * 4, 120)
    assert plant.truth().x2[1] == pytest.approx(1000.0 / 6000.0, rel=0.02)


def test_incipient_ramp_fault_is_linear():
    plant = make({'faults': [{'thruster': 1, 't': 1.0, 'kind': 'ramp', 't_end': 2.0, 'w': 0.5}]})
    seen = {}
    for _ in range(500):
        seen[plant.k] = plant.truth().w[0]
        plant.step([0.0] * 4)
    assert seen[199] == 1.0 and seen[200] == pytest.approx(1.0)
    assert seen[300] == pytest.approx(0.75, abs=1e-12)
    assert seen[400] == 0.5 and seen[499] == 0.5


def test_current_change_applies_to_truth_and_dynamics():
    plant = make(
        {
            'current': {
                'nominal': [0.2, 0.2],
                'changes': [{'t_start': 0.5, 't_end': 1.0, 'value': [0.3, 0.1]}],
            }
        }
    )
    run(plant, [0.0] * 4, 100)
    assert plant.truth().current == MarineCurrent(0.3, 0.1)
    assert plant.scenario.nominal_current == MarineCurrent(0.2, 0.2)
    run(plant, [0.0] * 4, 100)
    assert plant.truth().current == MarineCurrent(0.2, 0.2)


@pytest.mark.parametrize(
    'bad',
    [
        [1.0, 2.0, 3.0],
        [1.0] * 5,
        [math.nan, 0.0, 0.0, 0.0],
        [0.0, math.inf, 0.0, 0.0],
        ['a', 0.0, 0.0, 0.0],
        None,
        3.0,
    ],
)
def test_bad_command_raises_and_leaves_state_unchanged(bad):
    plant = run(make(x2=(0.1, 0.0, 0.0)), [100.0] * 4, 3)
    before = plant.truth()
    with pytest.raises(ValueError, match='thruster command'):
        plant.step(bad)
    after = plant.truth()
    assert (
        plant.k == 3
        and np.array_equal(before.x1, after.x1)
        and np.array_equal(before.thrust, after.thrust)
    )


def _noise_errors(plant, n):
    errors = np.empty((n, 6))
    for k in range(n):
        m, tr = plant.measure(), plant.truth()
        errors[k, :3] = m.x1 - tr.x1
        errors[k, 3:] = m.x2 - tr.x2
        plant.step([0.0] * 4)
    return errors


def test_noise_statistics_match_sim_yaml_figures():
    n = 20000
    errors = _noise_errors(make({'noise': True}, seed=7), n)
    sig = NOISE.sigmas
    assert np.allclose(errors.std(axis=0), sig, rtol=0.03)
    assert np.all(np.abs(errors.mean(axis=0)) < 5.0 * sig / math.sqrt(n))
    corr = np.corrcoef(errors.T)
    assert np.all(np.abs(corr - np.eye(6)) < 0.05)
    lag1 = [np.corrcoef(errors[1:, i], errors[:-1, i])[0, 1] for i in range(6)]
    assert np.all(np.abs(lag1) < 0.05)
    # the stated MPU-9250 figure: 0.01 deg/s/sqrt(Hz) over the 100 Hz Nyquist band
    assert sig[5] == pytest.approx(math.radians(0.01 * math.sqrt(100.0)), rel=1e-3)
    assert 5e-4 <= sig[3] <= 2e-3


def test_noise_is_reproducible_per_seed_and_sample_whatever_the_call_pattern():
    a = _noise_errors(make({'noise': True}, seed=3), 5000)
    b = make({'noise': True}, seed=3)
    run(b, [0.0] * 4, 4999)  # never measured before sample 4999
    m, tr = b.measure(), b.truth()
    assert np.allclose(m.x2 - tr.x2, a[4999, 3:], atol=1e-15)
    c = _noise_errors(make({'noise': True}, seed=4), 100)
    assert not np.allclose(a[:100], c)


def test_noise_scale_and_off():
    double = _noise_errors(make({'noise': {'scale': 2.0}}, seed=7), 20000)
    assert np.allclose(double.std(axis=0), 2.0 * NOISE.sigmas, rtol=0.03)
    off = _noise_errors(make({'noise': False}), 50)
    assert np.array_equal(off, np.zeros_like(off))


def _reference_solution(plant_doc, u, t_end):
    """Return the same plant as one ODE (pose, velocity, thrust lag) solved by scipy to 1e-13."""
    current = MarineCurrent(*plant_doc['current']['nominal'])
    u = np.array(u)

    def rhs(_t, s):
        x1, x2, f = s[:3], s[3:6], s[6:]
        tau = effectiveness_matrix(x1[2], P) @ f
        return np.concatenate(
            [x2, acceleration(x1, x2, tau, current, P), (u - f) / TH.time_constant]
        )

    s0 = np.concatenate(
        [plant_doc['initial_state']['x1'], plant_doc['initial_state']['x2'], np.zeros(4)]
    )
    sol = solve_ivp(rhs, (0.0, t_end), s0, method='DOP853', rtol=1e-13, atol=1e-13)
    return sol.y[:6, -1]


def test_rk4_converges_with_fourth_order_against_solve_ivp():
    # a smooth stretch of (1): psi in (0, pi/2), psi_dot > 0, vehicle moving relative to the
    # current
    doc = {
        'name': 'order',
        'duration_s': 10.0,
        'noise': False,
        'current': {'nominal': [0.2, 0.2]},
        'initial_state': {'x1': [1.0, 2.0, 0.4], 'x2': [0.8, 0.3, 0.05]},
    }
    u = [1500.0, 1200.0, 900.0, 1300.0]
    t_end = 2.0
    ref = _reference_solution(doc, u, t_end)
    errors = []
    for dt in (0.08, 0.04, 0.02, 0.01):
        plant = Plant(P, TH, scenario_from_dict(doc), seed=0, dt=dt)
        run(plant, u, round(t_end / dt))
        tr = plant.truth()
        assert tr.t == pytest.approx(t_end)
        assert 0.0 < tr.x1[2] < math.pi / 2.0
        errors.append(np.linalg.norm(np.concatenate([tr.x1, tr.x2]) - ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.6) & (orders < 4.4)), (errors, orders)
    plant = Plant(P, TH, scenario_from_dict(doc), seed=0, dt=DT)
    run(plant, u, round(t_end / DT))
    tr = plant.truth()
    assert np.linalg.norm(np.concatenate([tr.x1, tr.x2]) - ref) < 1e-9


def test_substeps_equal_a_finer_sample_period():
    doc = {
        'name': 'sub',
        'duration_s': 10.0,
        'noise': False,
        'current': {'nominal': [0.2, 0.2]},
        'initial_state': {'x1': [1.0, 2.0, 0.4], 'x2': [0.8, 0.3, 0.05]},
    }
    u = [1500.0, 1200.0, 900.0, 1300.0]
    a = run(Plant(P, TH, scenario_from_dict(doc), seed=0, dt=0.02, substeps=2), u, 50)
    b = run(Plant(P, TH, scenario_from_dict(doc), seed=0, dt=0.01), u, 100)
    assert np.allclose(a.truth().x1, b.truth().x1, atol=1e-12)


def test_invalid_plant_construction():
    sc = load_scenario('nominal')
    with pytest.raises(ValueError, match='dt'):
        Plant(P, TH, sc, seed=0, dt=0.0)
    with pytest.raises(ValueError, match='substeps'):
        Plant(P, TH, sc, seed=0, substeps=0)
    with pytest.raises(ValueError, match='seed'):
        Plant(P, TH, sc, seed=-1)
    with pytest.raises(ValueError, match='u_max'):
        ThrusterParameters(u_max=-1.0, time_constant=0.1)
    with pytest.raises(ValueError, match='missing'):
        ThrusterParameters.from_dict({'u_max': 1.0})
    with pytest.raises(ValueError, match='standard deviation'):
        NoiseParameters(-1.0, 0.0, 0.0, 0.0)


def test_velocity_noise_floor_of_the_4s_dft_is_below_table_2_threshold():
    """
    R = 2|X(f)|/N of (15) over 4 s at 200 Hz (N = 800, f = 0.5 Hz is bin 2) on noise alone.

    Rms 2 sigma / sqrt(N), about 7e-5 m/s for sigma_v = 1e-3 m/s, far below c3 = 1e-3 (Table
    1).
    """
    n, windows = 800, 25
    errors = _noise_errors(make({'noise': True}, seed=11), n * windows)
    phasor = np.exp(-2j * np.pi * 2.0 * np.arange(n) / n)
    r = np.array(
        [2.0 * np.abs(phasor @ errors[i * n:(i + 1) * n, 3:]) / n for i in range(windows)]
    )
    rms = np.sqrt(np.mean(r**2, axis=0))
    assert np.allclose(rms, 2.0 * NOISE.sigmas[3:] / math.sqrt(n), rtol=0.35)
    assert r.max() < 1e-3
