"""
Vehicle driver algorithms (rov_driver.vehicle_driver).

NED/ENU -> contract conversion on hand-derived cases, world origin, sample gate, thrust curves
(interpolation, sign, deadband, clamping, validation), thruster map, command validation and the
watchdog.
"""

import math

import numpy as np
import pytest
from ros_param_file import params_for_node
from rov_driver.vehicle_driver import (
    CommandWatchdog,
    NavConverter,
    NavSample,
    SampleGate,
    ThrustCurve,
    thruster_forces,
    ThrusterChannel,
    ThrusterMap,
    WorldOrigin,
    wrap_angle,
)
from rov_driver.vehicle_driver_node import DEFAULT_DRIVER_FILE
from rov_model.model import rotation
from scipy.spatial.transform import Rotation

IDENTITY = (0.0, 0.0, 0.0, 1.0)


def yaw_q(yaw):
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def sample(
    t=1.0,
    position=(0.0, 0.0, 0.0),
    orientation=IDENTITY,
    linear=(0.0, 0.0, 0.0),
    angular=(0.0, 0.0, 0.0),
):
    return NavSample(t, tuple(position), tuple(orientation), tuple(linear), tuple(angular))


# ---------------------------------------------------------------------------- NED -> contract
def test_ned_heading_north_is_psi_half_pi_and_east_is_zero():
    ned = NavConverter('ned')
    assert ned.convert(sample(orientation=IDENTITY)).psi == pytest.approx(math.pi / 2)  # north
    assert ned.convert(sample(orientation=yaw_q(math.pi / 2))).psi == pytest.approx(
        0.0, abs=1e-12
    )  # east
    assert ned.convert(sample(orientation=yaw_q(math.pi))).psi == pytest.approx(
        -math.pi / 2
    )  # south
    assert abs(ned.convert(sample(orientation=yaw_q(-math.pi / 2))).psi) == pytest.approx(
        math.pi
    )  # west
    # heading 030 (clockwise from north) is 60 deg counter-clockwise from east
    assert ned.convert(sample(orientation=yaw_q(math.radians(30)))).psi == pytest.approx(
        math.radians(60)
    )


def test_ned_position_north_east_becomes_x_east_y_north():
    s = NavConverter('ned').convert(
        sample(position=(10.0, 3.0, 25.0))
    )  # 10 m north, 3 m east, 25 m deep
    assert (s.x, s.y) == pytest.approx((3.0, 10.0))


def test_ned_body_sway_to_starboard_is_negative_flu_sway_and_moves_east_when_heading_north():
    s = NavConverter('ned').convert(
        sample(orientation=IDENTITY, linear=(0.0, 0.5, 0.0))
    )  # FRD: +y starboard
    assert s.u == pytest.approx(0.0) and s.v == pytest.approx(-0.5)
    # heading north, moving to starboard = moving east = +x of world
    assert s.x2 == pytest.approx([0.5, 0.0, 0.0], abs=1e-12)
    s = NavConverter('ned').convert(sample(orientation=yaw_q(math.pi / 2), linear=(2.0, 0.0, 0.0)))
    assert s.x2 == pytest.approx([2.0, 0.0, 0.0], abs=1e-12)  # heading east at 2 m/s surge


def test_ned_clockwise_turn_is_a_negative_yaw_rate_consistent_with_the_heading_change():
    ned = NavConverter('ned')
    dt, r_frd = 0.01, 0.2  # turning clockwise (heading increases)
    a = ned.convert(sample(t=0.0, orientation=yaw_q(0.3), angular=(0.0, 0.0, r_frd)))
    b = ned.convert(sample(t=dt, orientation=yaw_q(0.3 + r_frd * dt), angular=(0.0, 0.0, r_frd)))
    assert a.r == pytest.approx(-0.2)
    assert wrap_angle(b.psi - a.psi) / dt == pytest.approx(a.r, rel=1e-9)


@pytest.mark.parametrize('roll, pitch', [(0.2, -0.1), (-0.4, 0.3), (0.0, 1.2)])
def test_ned_yaw_is_exact_with_roll_and_pitch_against_the_full_rotation(roll, pitch):
    heading = 0.7
    r_ned_frd = Rotation.from_euler('ZYX', [heading, pitch, roll])
    qx, qy, qz, qw = r_ned_frd.as_quat()
    # independent reference: R_enu_flu = P R_ned_frd F, yaw of that matrix
    p = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    f = np.diag([1.0, -1.0, -1.0])
    r_enu = p @ r_ned_frd.as_matrix() @ f
    expected = math.atan2(r_enu[1, 0], r_enu[0, 0])
    got = NavConverter('ned').convert(sample(orientation=(qx, qy, qz, qw))).psi
    assert got == pytest.approx(expected, abs=1e-12)
    assert got == pytest.approx(math.pi / 2 - heading, abs=1e-12)


def test_ned_world_frame_twist_is_rotated_into_the_body():
    ned = NavConverter('ned', twist_frame='world')
    # heading east, moving north at 1 m/s: north is the vehicle's left -> FLU sway +1
    s = ned.convert(sample(orientation=yaw_q(math.pi / 2), linear=(1.0, 0.0, 0.0)))
    assert (s.u, s.v) == pytest.approx((0.0, 1.0), abs=1e-12)
    assert s.x2 == pytest.approx([0.0, 1.0, 0.0], abs=1e-12)  # world: +y is north


# ---------------------------------------------------------------------------- ENU passthrough,
# origin
def test_enu_is_passed_through():
    rng = np.random.default_rng(3)
    enu = NavConverter('enu')
    for _ in range(20):
        pos, lin, ang = rng.normal(size=3) * 10, rng.normal(size=3), rng.normal(size=3)
        yaw = rng.uniform(-math.pi, math.pi)
        s = enu.convert(sample(position=pos, orientation=yaw_q(yaw), linear=lin, angular=ang))
        assert (s.x, s.y, s.u, s.v, s.r) == pytest.approx(
            (pos[0], pos[1], lin[0], lin[1], ang[2]), abs=1e-12
        )
        assert s.psi == pytest.approx(yaw, abs=1e-12)
        np.testing.assert_allclose(s.x2, rotation(yaw) @ [lin[0], lin[1], ang[2]], atol=1e-12)


def test_enu_world_frame_twist_gives_the_same_world_rates():
    s = NavConverter('enu', twist_frame='world').convert(
        sample(orientation=yaw_q(0.5), linear=(0.3, -0.2, 0.0), angular=(0.0, 0.0, 0.1))
    )
    assert s.x2 == pytest.approx([0.3, -0.2, 0.1], abs=1e-12)


def test_world_origin_rebases_the_pose_and_keeps_the_body_twist():
    conv = NavConverter('enu', WorldOrigin(10.0, 5.0, math.pi / 2))
    s = conv.convert(
        sample(
            position=(10.0, 15.0, 0.0),
            orientation=yaw_q(math.pi / 2),
            linear=(1.0, 0.5, 0.0),
            angular=(0.0, 0.0, 0.05),
        )
    )
    # 10 m along the lab's y from the origin = 10 m along world X (rotated by +90 deg)
    assert (s.x, s.y, s.psi) == pytest.approx((10.0, 0.0, 0.0), abs=1e-12)
    assert (s.u, s.v, s.r) == pytest.approx((1.0, 0.5, 0.05))
    ned = NavConverter('ned', WorldOrigin(2.0, 1.0, 0.0)).convert(sample(position=(4.0, 3.0, 0.0)))
    assert (ned.x, ned.y) == pytest.approx((1.0, 3.0))  # ENU (3, 4) minus (2, 1)


def test_converter_rejects_a_bad_quaternion_and_bad_names():
    with pytest.raises(ValueError, match='norm'):
        NavConverter('enu').convert(sample(orientation=(0.0, 0.0, 0.0, 0.0)))
    with pytest.raises(ValueError, match='norm'):
        NavConverter('enu').convert(sample(orientation=(0.0, 0.0, 0.0, 1.1)))
    with pytest.raises(ValueError, match='nav_frame_convention'):
        NavConverter('NWU')
    with pytest.raises(ValueError, match='nav_twist_frame'):
        NavConverter('enu', twist_frame='odom')
    with pytest.raises(ValueError, match='world_origin.yaw_rad'):
        WorldOrigin(0.0, 0.0, math.nan)


# ---------------------------------------------------------------------------- sample gate
def test_gate_rejects_non_finite_out_of_order_and_stale_samples():
    gate = SampleGate(0.5)
    assert gate.check((1.0, 0.0), 10.0, 10.1) is None
    assert 'non-finite' in gate.check((10.1, math.nan), 10.1, 10.2)
    assert 'non-finite' in gate.check((10.1, math.inf), 10.1, 10.2)
    assert 'not newer' in gate.check((9.9, 0.0), 9.9, 10.2)
    assert 'not newer' in gate.check(
        (10.0, 0.0), 10.0, 10.2
    )  # a repeated stamp is not forwarded twice
    assert 'beyond' in gate.check((10.2, 0.0), 10.2, 11.0)  # 0.8 s old
    assert 'beyond' in gate.check((12.0, 0.0), 12.0, 11.0)  # 1 s in the future
    assert gate.check((10.6, 0.0), 10.6, 11.0) is None
    assert (
        gate.accepted,
        gate.rejected_non_finite,
        gate.rejected_out_of_order,
        gate.rejected_stale,
    ) == (2, 2, 2, 2)
    assert gate.last_t == 10.6
    with pytest.raises(ValueError, match='max_odom_age_s'):
        SampleGate(0.0)


# ---------------------------------------------------------------------------- thrust curves
FORCES = [-3500.0, -560.0, -35.0, 0.0, 35.0, 560.0, 875.0, 3500.0]
COMMANDS = [-1.0, -0.4, -0.1, 0.0, 0.1, 0.4, 0.5, 1.0]


def test_curve_interpolates_linearly_between_table_points():
    curve = ThrustCurve(FORCES, COMMANDS, deadband_n=10.0)
    assert curve.command(700.0) == (
        pytest.approx(0.4 + (700.0 - 560.0) / (875.0 - 560.0) * 0.1),
        False,
    )
    assert curve.command(560.0) == (pytest.approx(0.4), False)
    assert curve.command(-300.0)[0] == pytest.approx(-0.1 - (300.0 - 35.0) / (560.0 - 35.0) * 0.3)
    assert curve.command(2000.0)[0] == pytest.approx(
        0.5 + (2000.0 - 875.0) / (3500.0 - 875.0) * 0.5
    )


def test_curve_deadband_and_clamping():
    curve = ThrustCurve(FORCES, COMMANDS, deadband_n=10.0)
    assert curve.command(5.0) == (0.0, False) and curve.command(-10.0) == (0.0, False)
    assert curve.command(11.0)[0] == pytest.approx(11.0 / 35.0 * 0.1)
    assert curve.command(4000.0) == (1.0, True)
    assert curve.command(-1e6) == (-1.0, True)
    assert curve.command(3500.0) == (1.0, False)


def test_direction_sign_uses_the_thrusters_own_curve():
    asym = ThrustCurve([-2000.0, 0.0, 3500.0], [-1.0, 0.0, 1.0])  # weaker in reverse
    tmap = ThrusterMap(
        [
            ThrusterChannel(0, -1, asym),
            ThrusterChannel(1, 1, asym),
            ThrusterChannel(2, 1, asym),
            ThrusterChannel(3, 1, asym),
        ],
        4,
    )
    out, clamped = tmap.map([1000.0, 1000.0, 0.0, 0.0])
    assert out[0] == pytest.approx(-0.5) and out[1] == pytest.approx(
        1000.0 / 3500.0
    )  # reversed: own -1000 N
    assert clamped == []
    out, clamped = tmap.map([3000.0, -3000.0, 0.0, 0.0])
    assert out[:2] == pytest.approx([-1.0, -1.0]) and clamped == [
        1,
        2,
    ]  # both beyond -2000 N of their own curve
    assert tmap.clamped_commands == 1 and tmap.clamped_per_thruster == [1, 1, 0, 0]
    assert tmap.uncovered(2000.0) == [] and tmap.uncovered(3500.0) == [1, 2, 3, 4]
    # per-thruster limits (a profile's thrust_limits): thruster 1 is mounted reversed
    from rov_model.model import ThrustLimits

    mounted = ThrustLimits((-3500.0, -2000.0, -2000.0, -2000.0), (2000.0, 3500.0, 3500.0, 3500.0))
    assert tmap.uncovered(mounted) == []
    assert tmap.uncovered(ThrustLimits((-2000.0,) * 4, (3500.0,) * 4)) == [1]


@pytest.mark.parametrize(
    'forces, commands, match',
    [
        (
            [-100.0, 50.0, 0.0, 100.0],
            [-1.0, -0.5, 0.0, 1.0],
            'curve_force_n is not strictly increasing.*index 2',
        ),
        ([-100.0, 0.0, 100.0], [-1.0, 0.0, -0.5], 'curve_command is not strictly increasing'),
        ([-100.0, 0.0, 100.0], [-1.0, 0.0, 1.5], r'in \[-1, 1\]'),
        ([-100.0, 0.0, 100.0], [-1.0, 0.1, 1.0], 'neutral command 0'),
        ([10.0, 100.0], [0.1, 1.0], 'contain 0 N'),
        ([-100.0, 0.0, 100.0], [-1.0, 0.0], 'same length'),
        ([-100.0, 0.0, math.nan], [-1.0, 0.0, 1.0], 'non-finite'),
    ],
)
def test_curve_validation_errors(forces, commands, match):
    with pytest.raises(ValueError, match=match):
        ThrustCurve(forces, commands, name='thrusters.t3')


def test_curve_rejects_a_deadband_outside_the_table():
    with pytest.raises(ValueError, match='deadband_n'):
        ThrustCurve([-100.0, 0.0, 100.0], [-1.0, 0.0, 1.0], deadband_n=100.0)
    with pytest.raises(ValueError, match='deadband_n'):
        ThrustCurve([-100.0, 0.0, 100.0], [-1.0, 0.0, 1.0], deadband_n=-1.0)


# ---------------------------------------------------------------------------- thruster map
def lin():
    return ThrustCurve([-3500.0, 0.0, 3500.0], [-1.0, 0.0, 1.0])


def test_map_routes_thrusters_to_their_channels_and_leaves_the_others_neutral():
    tmap = ThrusterMap([ThrusterChannel(c, 1, lin()) for c in (4, 0, 5, 2)], 6)
    out, _ = tmap.map([350.0, 700.0, -1050.0, 1400.0])
    np.testing.assert_allclose(out, [0.2, 0.0, 0.4, 0.0, 0.1, -0.3])
    assert tmap.neutral().tolist() == [0.0] * 6


@pytest.mark.parametrize(
    'channels, directions, count, match',
    [
        ((0, 1, 2, 4), (1, 1, 1, 1), 4, 'out of range 0..3'),
        ((0, 1, 2, -1), (1, 1, 1, 1), 4, 'out of range'),
        ((0, 1, 1, 3), (1, 1, 1, 1), 4, 'duplicate'),
        ((0, 1, 2, 3), (1, 0, 1, 1), 4, 'direction'),
        ((0, 1, 2, 3), (1, 1, 1, 1), 0, 'channel_count'),
    ],
)
def test_map_validation_errors(channels, directions, count, match):
    with pytest.raises(ValueError, match=match):
        ThrusterMap([ThrusterChannel(c, d, lin()) for c, d in zip(channels, directions)], count)


def test_map_needs_four_thrusters():
    with pytest.raises(ValueError, match='4 thrusters'):
        ThrusterMap([ThrusterChannel(c, 1, lin()) for c in range(3)], 4)


def test_bundled_example_curve_is_valid_symmetric_and_reaches_u_max():
    p = params_for_node(DEFAULT_DRIVER_FILE)
    for i in range(1, 5):
        curve = ThrustCurve(
            p[f'thrusters.t{i}.curve_force_n'],
            p[f'thrusters.t{i}.curve_command'],
            p[f'thrusters.t{i}.deadband_n'],
        )
        assert curve.force_range == (-3500.0, 3500.0)
        # the example is command = sqrt(F / 3500 N) at the table points
        for f in (35.0, 875.0, 2240.0):
            assert curve.command(f)[0] == pytest.approx(math.sqrt(f / 3500.0))
            assert curve.command(-f)[0] == pytest.approx(-math.sqrt(f / 3500.0))


# ---------------------------------------------------------------------------- commands, watchdog
@pytest.mark.parametrize(
    'data',
    [
        [1.0, 2.0, 3.0],
        [1.0] * 5,
        [],
        [math.nan, 0.0, 0.0, 0.0],
        [0.0, math.inf, 0.0, 0.0],
        ['a', 0.0, 0.0, 0.0],
        None,
    ],
)
def test_bad_commands_are_rejected(data):
    assert thruster_forces(data) is None


def test_good_command_is_returned():
    assert thruster_forces([1, 2.5, -3, 0]).tolist() == [1.0, 2.5, -3.0, 0.0]


def test_watchdog_expires_after_the_timeout_and_recovers():
    dog = CommandWatchdog(0.25)
    assert dog.expired(0.0)  # no command yet
    assert dog.feed(1.0) is True  # first command ends the start-up expiry
    assert not dog.expired(1.2) and not dog.expired(1.25)
    assert dog.expired(1.26) and dog.expirations == 1
    assert dog.expired(5.0) and dog.expirations == 1  # one expiry, however long it lasts
    assert dog.feed(5.1) is True and not dog.expired(5.2)
    assert dog.feed(5.2) is False
    assert dog.expired(5.6) and dog.expirations == 2
    with pytest.raises(ValueError, match='command_timeout_s'):
        CommandWatchdog(-1.0)
