"""
The ArduSub driver's algorithms (rov_driver.ardusub), no middleware, no MAVLink.

Frames (ArduSub's NED/FRD -> the contract's ENU/FLU), the autopilot clock, the pairing of
LOCAL_POSITION_NED with ATTITUDE, force -> PWM against SITL's thrust model (README), the
parameter ledger and the session's health.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from ros_param_file import params_for_node
import rov_driver
from rov_driver.ardusub import (
    Attitude,
    attitude_quaternion,
    AutopilotTime,
    BootClock,
    MotorChannel,
    nav_sample,
    OdometryPairing,
    ParamLedger,
    Position,
    PwmMap,
    rc_override_values,
    Session,
)
from rov_driver.vehicle_driver import NavConverter
from rov_model.model import thruster_geometry, ThrusterGeometry

CONFIG = params_for_node(Path(rov_driver.__file__).with_name('config') / 'ardusub_driver.yaml')


def sitl_force(pwm):
    """SIM_Submarine's thrust per motor (README): 51.48 N u|u|, u = (PWM - 1500)/400, deadzone."""
    if 1475 <= pwm <= 1525 or pwm <= 1000 or pwm >= 2000:
        return 0.0
    u = (pwm - 1500) / 400.0
    return 51.48 * u * abs(u)


def state(pos=(0.0, 0.0, 0.0), vel=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0)):
    p = Position(1000, *pos, *vel)
    a = Attitude(1000, *rpy, *rates)
    return NavConverter('ned', twist_frame='world').convert(nav_sample(1.0, p, a))


def bundled_map():
    thrusters = [
        MotorChannel(
            CONFIG[f'thrusters.t{i}.motor'],
            CONFIG[f'thrusters.t{i}.direction'],
            CONFIG[f'thrusters.t{i}.rc_channel'],
        )
        for i in range(1, 5)
    ]
    return PwmMap(
        thrusters,
        CONFIG['thrust_curve.force_n'],
        CONFIG['thrust_curve.pwm_us'],
        CONFIG['thrust_curve.deadband_n'],
        CONFIG['neutral_pwm_us'],
    )


def test_heading_north_is_psi_half_pi_and_north_east_position_becomes_x_east_y_north():
    s = state(pos=(3.0, -2.0, 1.0))
    assert (s.x, s.y) == pytest.approx((-2.0, 3.0))
    assert s.psi == pytest.approx(math.pi / 2)
    assert state(rpy=(0.0, 0.0, math.pi / 2)).psi == pytest.approx(0.0, abs=1e-12)


def test_velocities_become_body_surge_and_sway_flu():
    # heading north, moving north: surge; moving east (to starboard): negative FLU sway
    assert (state(vel=(1.0, 0.0, 0.0)).u, state(vel=(1.0, 0.0, 0.0)).v) == pytest.approx((1, 0))
    s = state(vel=(0.0, 1.0, 0.0))
    assert (s.u, s.v) == pytest.approx((0.0, -1.0), abs=1e-12)
    # heading east, moving east: surge; x2 is the world rate: x_dot (east) = 1
    s = state(vel=(0.0, 1.0, 0.0), rpy=(0.0, 0.0, math.pi / 2))
    assert (s.u, s.v) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert s.x2[:2] == pytest.approx((1.0, 0.0), abs=1e-12)


def test_clockwise_yaw_rate_is_negative_and_roll_is_accounted_for():
    assert state(rates=(0.0, 0.0, 0.3)).r == pytest.approx(-0.3)
    # rolled 90 deg: a body pitch rate q turns the heading (Euler kinematics)
    assert state(rpy=(math.pi / 2, 0.0, 0.0), rates=(0.0, 0.2, 0.0)).r == pytest.approx(-0.2)


@pytest.mark.parametrize('rpy', [(0.3, -0.2, 2.5), (-0.1, 0.4, -1.0)])
def test_quaternion_matches_the_rotation_of_the_euler_angles(rpy):
    x, y, z, w = attitude_quaternion(*rpy)
    r, p, yaw = rpy
    rz = np.array(
        [[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]]
    )
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    q_mat = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    assert q_mat == pytest.approx(rz @ ry @ rx, abs=1e-12)


def test_readme_quaternion_example_gives_its_yaw():
    # README: yaw -173.5 deg came with q = (w -0.056, x 0, y 0, z 0.998)
    x, y, z, w = attitude_quaternion(0.0, 0.0, math.radians(-173.5))
    assert abs(w) == pytest.approx(0.056, abs=1e-3) and abs(z) == pytest.approx(0.998, abs=1e-3)


def test_pairing_pairs_each_position_with_the_attitude_of_its_time_either_order():
    pairing = OdometryPairing(0.005)
    a1, p1 = Attitude(100, 0, 0, 0, 0, 0, 0), Position(100, 0, 0, 0, 0, 0, 0)
    assert pairing.add_attitude(a1) is None
    assert pairing.add_position(p1) == (p1, a1)
    p2, a2 = Position(120, 1, 0, 0, 0, 0, 0), Attitude(121, 0, 0, 0, 0, 0, 0)
    assert pairing.add_position(p2) is None  # its attitude (t = 100) is too old
    assert pairing.add_attitude(a2) == (p2, a2)
    assert pairing.add_attitude(Attitude(140, 0, 0, 0, 0, 0, 0)) is None  # one pair per position


def test_boot_clock_takes_the_least_delayed_message_and_restarts_on_a_reboot():
    clock = BootClock(window_s=2.0)
    # boot 10.000 s arrives at 100.030 (30 ms late), then 10.020 at 100.025 (5 ms late)
    assert clock.stamp(10000, 100.030) == pytest.approx(100.000 + 0.030)
    assert clock.stamp(10020, 100.025) == pytest.approx(100.020 + 0.005)
    assert clock.stamp(10040, 100.090) == pytest.approx(100.040 + 0.005)  # jitter removed
    # the minimum leaves the window: a slower link is followed within window_s
    assert clock.stamp(13040, 103.140) == pytest.approx(103.040 + 0.100)
    # a reboot: time_boot_ms restarts
    assert clock.stamp(500, 104.0) == pytest.approx(104.0)
    assert clock.reboots == 1


def test_bundled_curve_inverts_sitls_thrust_model_within_a_pwm_step():
    pwm_map = bundled_map()
    for force in np.r_[np.linspace(-51.0, -0.3, 60), np.linspace(0.3, 51.0, 60)]:
        pwm, clamped = pwm_map.pwm([force, 0.0, 0.0, 0.0])
        motor_pwm = pwm[13]  # thruster 1 -> motor 2 on RC 13, direction -1
        assert not clamped
        assert sitl_force(motor_pwm) == pytest.approx(-force, abs=0.3)
    assert (
        pwm_map.pwm([0.1, -0.2, 0.0, 0.0])[0]
        == pwm_map.neutral()
        == {12: 1500, 13: 1500, 14: 1500, 15: 1500}
    )
    assert pwm_map.pwm([80.0, 0.0, 0.0, -80.0]) == (
        {13: 1100, 14: 1500, 15: 1500, 12: 1900},
        [1, 4],
    )


def test_bundled_motors_give_the_papers_thruster_geometry_on_sitls_frame():
    # ArduSub's vectored frame (README, FRD): motor n's force direction for PWM > 1500 and its
    # yaw sign; converted to FLU and through each thruster's motor and direction, the four
    # columns must point as B_alpha's of Fig. 2 (forward/lateral signs and yaw-moment signs)
    frd = {1: (-1, 1, 1), 2: (-1, -1, -1), 3: (1, 1, -1), 4: (1, -1, 1)}  # fwd, lat, yaw
    b = thruster_geometry(ThrusterGeometry(math.pi / 4, 0.156, 0.111, 40.0))
    for i in range(1, 5):
        fwd, lat, yaw = frd[CONFIG[f'thrusters.t{i}.motor']]
        d = CONFIG[f'thrusters.t{i}.direction']
        flu = np.array([fwd, -lat, -yaw]) * d
        assert np.sign(b[:, i - 1]).tolist() == flu.tolist(), i
    # README check: motors 1..4 = 1300, 1300, 1700, 1700 is pure surge; so is u = (1, 1, 1, 1)
    pwm, _ = bundled_map().pwm([20.0] * 4)
    motor = {
        CONFIG[f'thrusters.t{i}.motor']: pwm[CONFIG[f'thrusters.t{i}.rc_channel']]
        for i in range(1, 5)
    }
    assert motor[1] < 1500 and motor[2] < 1500 and motor[3] > 1500 and motor[4] > 1500


def test_servo_functions_and_rc_override_fields():
    pwm_map = bundled_map()
    assert pwm_map.servo_functions() == {
        'SERVO1_FUNCTION': 62,
        'SERVO2_FUNCTION': 63,
        'SERVO3_FUNCTION': 64,
        'SERVO4_FUNCTION': 65,
    }
    values = rc_override_values({12: 1600, 15: 1400})
    assert len(values) == 18 and values[:8] == [65535] * 8
    assert values[8:] == [0, 0, 0, 1600, 0, 0, 1400, 0, 0, 0]


@pytest.mark.parametrize(
    'thrusters, match',
    [
        ([(1, 1, 12), (1, 1, 13), (3, 1, 14), (4, 1, 15)], 'motor: each must be different'),
        ([(1, 1, 12), (2, 1, 12), (3, 1, 14), (4, 1, 15)], 'rc_channel: each must be different'),
        ([(1, 1, 9), (2, 1, 13), (3, 1, 14), (4, 1, 15)], 'MANUAL_CONTROL'),
        ([(1, 0, 12), (2, 1, 13), (3, 1, 14), (4, 1, 15)], 'direction'),
    ],
)
def test_pwm_map_validation(thrusters, match):
    with pytest.raises(ValueError, match=match):
        PwmMap(
            [MotorChannel(*t) for t in thrusters], [-1.0, 0.0, 1.0], [1100, 1500, 1900], 0, 1500
        )


def test_ledger_keeps_the_first_value_read_and_restores_it():
    ledger = ParamLedger(
        {'SERVO1_FUNCTION': 62.0, 'RC_OVERRIDE_TIME': 1.0}, {'SERVO1_FUNCTION': 33.0}
    )
    assert ledger.unread() == ['SERVO1_FUNCTION', 'RC_OVERRIDE_TIME']
    assert ledger.observe('SERVO1_FUNCTION', 33.0, 4) is None
    assert ledger.observe('RC_OVERRIDE_TIME', 3.0, 9) is None
    assert ledger.observe('OTHER', 1.0, 9) is None
    assert ledger.to_set() == {'SERVO1_FUNCTION': 62.0, 'RC_OVERRIDE_TIME': 1.0}
    ledger.observe('SERVO1_FUNCTION', 62.0, 4)
    ledger.observe('RC_OVERRIDE_TIME', 1.0, 9)
    assert ledger.applied() and ledger.to_set() == {}
    assert ledger.to_restore() == {'SERVO1_FUNCTION': 33.0, 'RC_OVERRIDE_TIME': 3.0}
    ledger.reset_session()  # a reboot kept the saved values: the originals stay
    ledger.observe('SERVO1_FUNCTION', 62.0, 4)
    assert ledger.original['SERVO1_FUNCTION'] == 33.0


def test_ledger_uses_the_fallback_when_a_previous_driver_did_not_restore():
    ledger = ParamLedger({'SERVO1_FUNCTION': 62.0}, {'SERVO1_FUNCTION': 33.0})
    assert 'did not restore' in ledger.observe('SERVO1_FUNCTION', 62.0, 4)
    assert ledger.to_restore() == {'SERVO1_FUNCTION': 33.0}


def test_session_health_names_the_reason():
    s = Session(link_timeout_s=3.0, require_armed=True)
    assert s.status(0.0)[0] == 'error' and 'no link' in s.status(0.0)[1]
    s.connected = True
    assert 'no HEARTBEAT' in s.status(0.0)[1]
    s.last_heartbeat = 0.0
    assert 'parameters' in s.status(1.0)[1]
    s.params_applied = True
    assert 'disarmed' in s.status(1.0)[1] and not s.may_publish(1.0)
    s.armed = True
    assert s.status(1.0) == ('warn', 'waiting for the EKF origin: no LOCAL_POSITION_NED yet')
    assert s.may_publish(1.0)
    s.first_position = 1.0
    assert s.status(1.0)[0] == 'ok'
    assert s.status(3.5)[0] == 'error' and 'link lost' in s.status(3.5)[1]
    assert not s.may_publish(3.5)


def test_autopilot_time_never_goes_back_across_a_reboot():
    clock = AutopilotTime()
    assert clock.time(5000) == 5.0 and clock.time(5020) == pytest.approx(5.02)
    assert clock.time(100) == pytest.approx(5.02)  # rebooted: goes on from where it was
    assert clock.time(600) == pytest.approx(5.52)
