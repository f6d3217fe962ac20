"""Reference generator (Fig. 5 ellipse) and freeze/hold/resume (Section 4, Fig. 8)."""

import math

import numpy as np
import pytest
from rov_control.reference import EllipseReference, HoldableReference, smoothstep
from rov_model.heading import wrap_angle

PAPER = {
    'type': 'ellipse',
    'center_x': 5.0,
    'center_y': -3.0,
    'semi_axis_x': 30.0,
    'semi_axis_y': 20.0,
    'period_s': 120.0,
    'heading': 'tangent',
    'ramp_s': 10.0,
}


def ref(**over):
    d = dict(PAPER)
    d.update(over)
    return EllipseReference.from_dict(d)


def central(fun, t, h=1e-4):
    return (fun(t + h) - fun(t - h)) / (2.0 * h)


def test_starts_at_rest_on_the_major_axis_with_tangent_heading():
    r = ref()
    s = r.sample(0.0)
    np.testing.assert_allclose(s.pos, [35.0, -3.0, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(s.vel, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.acc, 0.0, atol=1e-12)


def test_counter_clockwise_and_periodic_after_the_ramp():
    r = ref()
    for t in np.linspace(12.0, 200.0, 50):
        s = r.sample(t)
        rel = s.pos[:2] - [5.0, -3.0]
        assert (
            rel[0] * s.vel[1] - rel[1] * s.vel[0] > 0.0
        )  # angular momentum about the centre > 0: CCW
        np.testing.assert_allclose(((rel[0] / 30.0) ** 2 + (rel[1] / 20.0) ** 2), 1.0, atol=1e-12)
        later = r.sample(t + 120.0)
        np.testing.assert_allclose(later.pos[:2], s.pos[:2], atol=1e-9)
        np.testing.assert_allclose(later.pos[2], s.pos[2] + 2 * math.pi, atol=1e-9)
        np.testing.assert_allclose(later.vel, s.vel, atol=1e-9)


@pytest.mark.parametrize('t', [0.3, 2.0, 5.0, 9.7, 10.0, 17.0, 44.4, 83.0, 131.0])
def test_velocity_and_acceleration_are_the_derivatives(t):
    r = ref()
    vel_num = central(lambda x: r.sample(x).pos, t)
    acc_num = central(lambda x: r.sample(x).vel, t)
    s = r.sample(t)
    np.testing.assert_allclose(s.vel, vel_num, atol=1e-6)
    np.testing.assert_allclose(s.acc, acc_num, atol=1e-6)


def test_tangent_heading_follows_the_path_velocity_and_is_unwrapped():
    r = ref()
    ts = np.linspace(0.5, 250.0, 5001)
    psi = np.array([r.sample(t).pos[2] for t in ts])
    assert np.max(np.abs(np.diff(psi))) < 0.01  # continuous, no 2 pi jumps
    assert psi[-1] - psi[0] > 2 * 2 * math.pi - 0.5  # two laps worth of heading
    for t in ts[::250]:
        s = r.sample(t)
        assert abs(wrap_angle(math.atan2(s.vel[1], s.vel[0]) - s.pos[2])) < 1e-9


def test_ramp_speed_grows_smoothly_to_the_nominal_rate():
    r = ref()
    theta = [r.path_parameter(t) for t in (0.0, 5.0, 10.0, 30.0)]
    assert theta[0] == (0.0, 0.0, 0.0)
    assert 0.0 < theta[1][1] < r.rate
    assert theta[2][1] == pytest.approx(r.rate) and theta[2][2] == pytest.approx(0.0, abs=1e-15)
    assert theta[3][0] == pytest.approx(r.rate * (5.0 + 20.0))  # R/2 lost to the ramp
    integral, s, ds, dds = smoothstep(0.5)
    assert (s, ds) == (0.5, 1.875) and integral == pytest.approx(
        0.25 * 0.5**4 * 10 - 0.5**5 * 3 + 0.5**6
    )
    assert dds == pytest.approx(0.0)


def test_fixed_heading_and_no_ramp():
    r = ref(heading='fixed', heading_rad=0.7, ramp_s=0.0)
    s = r.sample(3.0)
    assert s.pos[2] == 0.7 and s.vel[2] == 0.0 and s.acc[2] == 0.0
    np.testing.assert_allclose(np.hypot(*((s.pos[:2] - [5.0, -3.0]) / [30.0, 20.0])), 1.0)
    np.testing.assert_allclose(
        r.sample(1e-9).vel[1], 20.0 * r.rate, rtol=1e-6
    )  # jumps to full speed


@pytest.mark.parametrize(
    'bad, match',
    [
        ({'type': 'circle'}, 'type'),
        ({'semi_axis_x': -1.0}, 'semi_axis_x'),
        ({'period_s': 0.0}, 'period_s'),
        ({'ramp_s': -2.0}, 'ramp_s'),
        ({'heading': 'north'}, 'heading'),
        ({'center_x': 'zero'}, 'center_x'),
        ({'center_y': float('nan')}, 'center_y'),
        ({'speed': 1.0}, 'unknown'),
    ],
)
def test_bad_reference_blocks_are_rejected_with_the_key_named(bad, match):
    with pytest.raises(ValueError, match=match):
        ref(**bad)


def test_missing_key_is_rejected():
    d = dict(PAPER)
    del d['period_s']
    with pytest.raises(ValueError, match='period_s'):
        EllipseReference.from_dict(d)


def test_hold_freezes_at_the_vehicle_pose():
    h = HoldableReference(ref())
    before = h.sample(40.0)
    vehicle = before.pos + [0.3, -0.2, 0.05]
    vehicle[2] = wrap_angle(vehicle[2]) - 4 * math.pi  # the same heading, another branch
    h.hold(40.0, vehicle)
    assert h.held
    for t in (40.0, 45.0, 80.0):
        s = h.sample(t)
        np.testing.assert_allclose(s.pos[:2], vehicle[:2])
        assert s.pos[2] == pytest.approx(
            before.pos[2] + 0.05
        )  # equivalent heading nearest the reference
        np.testing.assert_allclose(s.vel, 0.0)
        np.testing.assert_allclose(s.acc, 0.0)
    h.hold(50.0, vehicle + 1.0)  # already held: first pose kept
    np.testing.assert_allclose(h.sample(60.0).pos[:2], vehicle[:2])


def test_release_resumes_without_a_jump_and_re_timed():
    base = ref()
    h = HoldableReference(base, resume_ramp_s=8.0)
    t_hold, t_rel = 40.0, 55.0
    pose = base.sample(t_hold).pos + [0.2, 0.1, -0.03]
    h.hold(t_hold, pose)
    h.release(t_rel)
    assert not h.held
    eps = 1e-6
    held, resumed = h.sample(t_rel - eps), h.sample(t_rel + eps)
    h_at = h.sample(t_rel)
    np.testing.assert_allclose(h_at.pos, pose, atol=1e-12)
    np.testing.assert_allclose(h_at.vel, 0.0, atol=1e-12)
    np.testing.assert_allclose(resumed.pos, pose, atol=1e-5)
    np.testing.assert_allclose(resumed.vel, held.vel, atol=1e-5)
    # derivatives stay consistent through the resume ramp
    for t in (t_rel + 0.5, t_rel + 3.0, t_rel + 7.9, t_rel + 12.0):
        s = h.sample(t)
        np.testing.assert_allclose(s.vel, central(lambda x: h.sample(x).pos, t), atol=1e-6)
        np.testing.assert_allclose(s.acc, central(lambda x: h.sample(x).vel, t), atol=1e-6)
    # after the ramp: the base reference delayed by the stop plus half the ramp, offset faded out
    delay = (t_rel - t_hold) + 8.0 / 2.0
    for t in (t_rel + 8.0, t_rel + 30.0, t_rel + 100.0):
        s, b = h.sample(t), base.sample(t - delay)
        np.testing.assert_allclose(s.pos, b.pos, atol=1e-9)
        np.testing.assert_allclose(s.vel, b.vel, atol=1e-9)
        np.testing.assert_allclose(s.acc, b.acc, atol=1e-9)


def test_sampled_reference_has_no_jump_across_hold_release_cycles():
    h = HoldableReference(ref())
    dt = 0.005
    prev = None
    for k in range(int(90.0 / dt)):
        t = k * dt
        if abs(t - 20.0) < dt / 2:
            h.hold(t, h.sample(t).pos + [0.05, -0.05, 0.01])
        if abs(t - 30.0) < dt / 2 or abs(t - 62.0) < dt / 2:
            h.release(t)
        if abs(t - 50.0) < dt / 2:
            h.hold(t, h.sample(t).pos)
        s = h.sample(t)
        if prev is not None and not (abs(t - 20.0) < dt / 2 or abs(t - 50.0) < dt / 2):
            # outside the (intended) stop instants, position and velocity change only by O(dt)
            assert np.max(np.abs(s.pos - prev.pos)) < 2.0 * dt
            assert np.max(np.abs(s.vel - prev.vel)) < 0.05 * dt * 20
        prev = s


def test_resume_ramp_must_be_positive():
    with pytest.raises(ValueError, match='resume_ramp_s'):
        HoldableReference(ref(ramp_s=0.0))
    with pytest.raises(ValueError, match='resume_ramp_s'):
        HoldableReference(ref(), resume_ramp_s=-1.0)
    with pytest.raises(ValueError, match='finite pose'):
        HoldableReference(ref()).hold(1.0, [0.0, math.nan, 0.0])
