"""The bundled vehicle profiles (rov_model.model.VEHICLE_PROFILES): they load and are sane."""

import math
from pathlib import Path

import numpy as np
import pytest
from ros_param_file import params_for_node, section
from rov_model.model import (
    inertia_matrix,
    ModelParameters,
    NULL_SPACE_BASIS,
    ThrusterGeometry,
    ThrusterParameters,
    VEHICLE_PROFILES,
)

BLUEROV = VEHICLE_PROFILES['bluerov2_heavy']


@pytest.mark.parametrize('name', sorted(VEHICLE_PROFILES))
def test_every_profile_loads_in_the_schema_of_the_papers(name):
    path = VEHICLE_PROFILES[name]
    vehicle, thrusters = ModelParameters.from_yaml(path), ThrusterParameters.from_yaml(path)
    geometry = ThrusterGeometry.from_yaml(path)
    b = geometry.effectiveness(0.3)
    assert np.linalg.matrix_rank(b) == 3
    assert b @ geometry.null_space == pytest.approx(np.zeros(3), abs=1e-12)
    assert vehicle.p1 > 0 and vehicle.p6 > 0 and thrusters.u_max > 0
    paper = params_for_node(VEHICLE_PROFILES['paper'])
    for block in ('vehicle', 'thrusters'):
        assert set(section(params_for_node(path), block)) == set(section(paper, block))


def test_bluerov2_heavy_is_four_vectored_t200s_at_45_degrees():
    vehicle, thrusters = ModelParameters.from_yaml(BLUEROV), ThrusterParameters.from_yaml(BLUEROV)
    geometry = ThrusterGeometry.from_yaml(BLUEROV)
    assert vehicle.alpha == pytest.approx(math.pi / 4)
    assert geometry.moment_arm == pytest.approx(0.1888, abs=5e-5)  # von Benzon's thrust matrix
    np.testing.assert_allclose(geometry.null_space, NULL_SPACE_BASIS)
    assert inertia_matrix(vehicle).diagonal() == pytest.approx([20.24, 20.24, 0.592])
    # a small ROV: 4 x 40 N, four orders of magnitude below the paper's vehicle in mass
    assert 4 * thrusters.u_max * math.cos(vehicle.alpha) == pytest.approx(113.7, abs=0.1)
    assert math.sqrt(4 * thrusters.u_max * math.cos(vehicle.alpha) / vehicle.p2) < 1.5  # m/s


def test_bluerov2_heavy_records_the_t200s_asymmetric_limits_around_the_symmetric_one():
    flat = params_for_node(BLUEROV)
    limits = section(flat, 'thrust_limits')
    u_min, u_max = np.array(limits['u_min']), np.array(limits['u_max'])
    assert u_min.shape == u_max.shape == (4,) and np.all(u_min < 0) and np.all(u_max > 0)
    assert ThrusterParameters.from_yaml(BLUEROV).u_max == min(np.abs(u_min).min(), u_max.min())
    # forward 5.25 kgf, reverse 4.1 kgf at 16 V; front thrusters 1 and 4 push reverse along Fig. 2
    assert list(u_max) == [40.2, 51.5, 51.5, 40.2] and list(-u_min) == [51.5, 40.2, 40.2, 51.5]


SITL = VEHICLE_PROFILES['ardusub_sitl']
DRIVER = (
    Path(__file__).resolve().parents[1] / 'src/rov_driver/rov_driver/config/ardusub_driver.yaml'
)


def _sitl_accelerations(frame: dict) -> np.ndarray:
    """SITL's (ax, ay, yaw acc) in body FLU per unit u_i of Fig. 2's thrusters 1..4."""
    sign = np.array(frame['direction'], dtype=float)
    fwd, lat, yaw = (np.array(frame[k], dtype=float) * sign for k in ('forward', 'lateral', 'yaw'))
    torque = frame['mount_radius_m'] / frame['moment_of_inertia_kg_m2']
    # FRD -> FLU: lateral and yaw change sign
    return np.vstack([fwd / frame['weight_kg'], -lat / frame['weight_kg'], -yaw * torque])


def test_ardusub_sitl_is_sitls_vehicle_with_the_drivers_motor_map():
    vehicle, thrusters = ModelParameters.from_yaml(SITL), ThrusterParameters.from_yaml(SITL)
    geometry = ThrusterGeometry.from_yaml(SITL)
    frame = section(params_for_node(SITL), 'sitl_frame')
    assert vehicle.alpha == pytest.approx(math.pi / 4)
    assert geometry.moment_arm == pytest.approx(0.25, abs=1e-5)  # SITL's thruster_mount_radius
    np.testing.assert_allclose(geometry.null_space, NULL_SPACE_BASIS)
    assert thrusters.time_constant == 0.0 and thrusters.u_max == 51.48
    assert vehicle.p1 * math.sqrt(2) == pytest.approx(frame['weight_kg'], rel=1e-4)
    assert vehicle.p6 == pytest.approx(frame['moment_of_inertia_kg_m2'])
    assert vehicle.p3 > vehicle.p2 > 0 and vehicle.p7 > 0
    assert vehicle.p4 == vehicle.p5 == vehicle.p8 == vehicle.p9 == 0.0
    # the model's accelerations per unit thrust are SITL's, column by column and sign by sign
    model = geometry.matrix / np.diag(inertia_matrix(vehicle))[:, None]
    np.testing.assert_allclose(model, _sitl_accelerations(frame), rtol=2e-4)
    # and the profile names the motors and directions the driver drives
    driver = section(params_for_node(DRIVER), 'thrusters')
    assert [driver[f't{i}.motor'] for i in range(1, 5)] == frame['motor']
    assert [driver[f't{i}.direction'] for i in range(1, 5)] == frame['direction']
    curve = section(params_for_node(DRIVER), 'thrust_curve')
    assert max(curve['force_n']) == -min(curve['force_n']) == thrusters.u_max


def test_ardusub_sitl_drag_is_sitls_quadratic_drag_scaled_as_its_mass():
    frame = section(params_for_node(SITL), 'sitl_frame')
    vehicle = ModelParameters.from_yaml(SITL)
    area = math.pi / 4 * (0.75 * 4 * math.pi * 0.2**3 / 3) ** (2 / 3)  # SIM_Submarine.h
    scale = frame['weight_kg'] / vehicle.p1
    k = 0.4846  # the model's drag never above SITL's along the motion (ardusub_sitl.yaml "Drag")
    assert vehicle.p2 * scale == pytest.approx(k * 1023.6 * area * 1.4 / 2, rel=1e-3)
    assert vehicle.p3 * scale == pytest.approx(k * 1023.6 * area * 1.8 / 2, rel=1e-3)
    assert vehicle.p7 == pytest.approx(1.05 * area * 1000 / 2 * 0.2, rel=1e-4)
