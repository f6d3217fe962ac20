"""
The ArduSub driver's thrust curves: thrust_curve.profile sitl (SITL's model) or t200_16v.

t200_16v is Blue Robotics' published T200 bollard thrust at 16 V (config/ardusub_driver.yaml,
thrust_curve.t200_16v, with its source): the force -> PWM map must give back each published
row's PWM for its force, keep the T200's asymmetry (5.25 kgf forward, 4.07 kgf reverse at full
command) and saturate at the table's ends, counting the clamped commands.
"""

import numpy as np
import pytest
from ros_param_file import params_for_node
import rov_driver
from rov_driver.ardusub_settings import curve_prefix, DriverConfig

CONFIG = params_for_node(rov_driver.__path__[0] + '/config/ardusub_driver.yaml')
KGF = 9.80665  # N per kgf
T200 = 'thrust_curve.t200_16v'


def pwm_map(profile):
    return DriverConfig.from_values(dict(CONFIG, **{'thrust_curve.profile': profile})).pwm_map


def motor_pwm(m, force):
    """PWM of thruster 1 (motor 2, direction -1 in the bundled map) for its own force."""
    pwm, clamped = m.pwm([-force, 0.0, 0.0, 0.0])
    return pwm[CONFIG['thrusters.t1.rc_channel']], clamped


def test_the_t200_table_is_the_published_16_v_curve_asymmetric_and_increasing():
    pwm, force = np.array(CONFIG[f'{T200}.pwm_us']), np.array(CONFIG[f'{T200}.force_n'])
    assert pwm.size == force.size == 187  # 93 rows each way every 4 us, and neutral
    assert np.all(np.diff(pwm) > 0) and np.all(np.diff(force) > 0)
    assert (pwm[0], pwm[-1]) == (1100.0, 1900.0) and force[pwm == 1500.0] == 0.0
    assert force[-1] / KGF == pytest.approx(5.25, abs=0.01)  # forward, full command
    assert -force[0] / KGF == pytest.approx(4.07, abs=0.01)  # reverse, full command
    # the dead band: nothing published between 1468 and 1532 but neutral
    assert set(pwm[(pwm > 1468) & (pwm < 1532)]) == {1500.0}


def test_the_t200_map_inverts_every_published_row():
    m = pwm_map('t200_16v')
    for p, f in zip(CONFIG[f'{T200}.pwm_us'], CONFIG[f'{T200}.force_n']):
        if abs(f) <= CONFIG[f'{T200}.deadband_n']:
            assert motor_pwm(m, f) == (1500, []), (p, f)
            continue
        assert motor_pwm(m, f) == (int(p), []), (p, f)
    # between two rows: between their PWMs, by linear interpolation
    assert motor_pwm(m, 0.5 * (17.882 + 18.416))[0] == 1702  # rows 1700 and 1704


def test_the_t200_map_saturates_at_each_end_of_the_table_and_counts_it():
    m = pwm_map('t200_16v')
    assert motor_pwm(m, 51.436) == (1900, [])
    assert motor_pwm(m, 60.0) == (1900, [1])
    assert motor_pwm(m, -39.908) == (1100, [])
    assert motor_pwm(m, -45.0) == (1100, [1])  # beyond the reverse thrust: clamped
    assert motor_pwm(m, 45.0)[1] == []  # within the forward thrust: not clamped
    assert m.clamped_commands == 2


def test_the_profile_chooses_the_curve_and_sitl_stays_the_default():
    assert CONFIG['thrust_curve.profile'] == 'sitl'
    sitl, t200 = pwm_map('sitl'), pwm_map('t200_16v')
    assert motor_pwm(sitl, 51.48) == (1900, []) and motor_pwm(sitl, -45.0)[1] == []
    assert motor_pwm(t200, 12.87)[0] == 1663  # the T200 at 16 V needs less PWM for it
    assert motor_pwm(sitl, 12.87)[0] == 1700
    assert curve_prefix('t200_16v') == T200 and curve_prefix('sitl') == 'thrust_curve'
    with pytest.raises(ValueError, match='thrust_curve.profile'):
        curve_prefix('t100')
