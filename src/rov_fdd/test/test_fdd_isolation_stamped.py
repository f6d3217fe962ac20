"""Isolation (15) on stamped windows: validity rule, typed result, jitter / loss / reordering."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_isolator, window_rule
from rov_fdd.goertzel import goertzel
from rov_fdd.sampling import check_window, on_grid, resample_on_grid, WindowRule
from test_fdd_support import FDD, VEHICLE

RATE = FDD['fdd.rate_hz']
F = FDD['afd.frequency_hz']
WINDOW = FDD['isolation.window_s']
DURATION = FDD['afd.duration_s']
RULE = window_rule(FDD)
EXPECTED = int(round(WINDOW * RATE))
T0 = 20.0


def grid(start=0.0, end=WINDOW):
    return start + np.arange(int(round((end - start) * RATE))) / RATE


def test_the_rule_of_fdd_yaml():
    assert RULE == WindowRule(
        min_coverage=FDD['isolation.min_coverage'],
        max_gap_periods=FDD['isolation.max_gap_periods'],
        min_samples=FDD['isolation.min_samples'],
    )
    assert 0.0 < RULE.min_coverage <= 1.0 and RULE.min_samples >= 3
    with pytest.raises(ValueError):
        WindowRule(min_coverage=0.0, max_gap_periods=0.5, min_samples=16)
    with pytest.raises(ValueError):
        WindowRule(min_coverage=0.5, max_gap_periods=0.5, min_samples=2.5)


def test_a_full_uniform_window_is_valid():
    c = check_window(grid(), 0.0, WINDOW, 1.0 / RATE, F, RULE)
    assert c.valid and c.reason == '' and c.samples == c.expected_samples == EXPECTED
    assert c.coverage == 1.0 and c.largest_gap_s == pytest.approx(1.0 / RATE)


@pytest.mark.parametrize('keep_every,valid', [(2, True), (3, False)])
def test_coverage_at_the_bound(keep_every, valid):
    """
    Every 2nd sample.

    Coverage 0.5 = min_coverage, valid; every 3rd: 0.33, invalid with the numbers.
    """
    t = grid()[::keep_every]
    c = check_window(t, 0.0, WINDOW, 1.0 / RATE, F, RULE)
    assert c.valid is valid and c.coverage == pytest.approx(1.0 / keep_every, abs=1e-3)
    if not valid:
        assert (
            'coverage 0.33 below min_coverage 0.50' in c.reason
            and f'{t.shape[0]} of {EXPECTED}' in c.reason
        )


@pytest.mark.parametrize('where', ['start', 'middle', 'end'])
def test_largest_gap_relative_to_the_period(where):
    """
    A gap of max_gap_periods / f is accepted, one 10 ms longer is not.

    Wherever it is (the edges count).
    """
    limit = RULE.max_gap_periods / F
    for length, valid in ((limit - 1.0 / RATE, True), (limit + 0.01, False)):
        at = {'start': 0.0, 'middle': 1.3, 'end': WINDOW - length}[where]
        t = grid()
        t = t[(t < at) | (t >= at + length)]
        c = check_window(t, 0.0, WINDOW, 1.0 / RATE, F, RULE)
        assert c.valid is valid, (where, length, c)
        if not valid:
            assert 'without a sample' in c.reason and c.largest_gap_s > limit


def test_min_samples_whatever_the_rate():
    t = np.linspace(0.0, WINDOW, RULE.min_samples - 1, endpoint=False)
    c = check_window(t, 0.0, WINDOW, WINDOW / (RULE.min_samples - 1), F, RULE)
    assert not c.valid and 'fewer than min_samples' in c.reason
    assert not check_window(np.zeros(0), 0.0, WINDOW, 1.0 / RATE, F, RULE).valid


def test_resampling_leaves_a_grid_record_alone_and_holds_or_interpolates_the_rest():
    t = grid()
    u = np.arange(t.shape[0], dtype=float)[:, None] * np.ones((1, 4))
    same_t, same = resample_on_grid(t, 1.0 / RATE, {'u': u}, {'x': 2.0 * t})
    assert same_t is t and same['u'] is u and on_grid(t, 1.0 / RATE)
    lossy = np.delete(np.arange(t.shape[0]), [5, 6, 7, 300])
    t2, out = resample_on_grid(t[lossy], 1.0 / RATE, {'u': u[lossy]}, {'x': 2.0 * t[lossy]})
    np.testing.assert_allclose(t2, t, atol=1e-12)
    assert out['u'][6, 0] == 4.0 and out['u'][300, 0] == 299.0  # held: the last command sent
    np.testing.assert_allclose(out['x'], 2.0 * t, atol=1e-12)  # a straight line is exact


def isolator():
    iso = build_isolator(FDD, VEHICLE)
    iso.identifier = None
    return iso


def run_phase(iso, stamps, x2_of_t):
    iso.announce(T0, DURATION, [1.0] * 4)
    result = None
    for t in stamps:
        r = iso.step(t, x2_of_t(t), 0.0, np.zeros(4), np.zeros(3), np.zeros(3))
        result = result or r
    return result


def velocity(amp):
    return lambda t: 0.02 + amp * np.sin(2 * math.pi * F * (t - T0) + np.array([0.3, -1.0, 2.0]))


def test_uniform_phase_equals_the_goertzel_residual_of_15():
    stamps = T0 - 1.0 + np.arange(int((DURATION + 1.5) * RATE)) / RATE
    amp = np.array([2e-4, 9e-4, 3e-3])
    res = run_phase(isolator(), stamps, velocity(amp))
    assert res.valid and res.window.samples == EXPECTED and res.reason == ''
    g = 2.0 * np.abs(goertzel(res.velocities, F * EXPECTED / RATE)) / EXPECTED
    np.testing.assert_allclose(res.r, g, rtol=1e-9)
    np.testing.assert_allclose(res.r, amp, rtol=1e-9)
    assert res.decision == 'fault' and res.noise_gain == pytest.approx(1.0)


@pytest.mark.parametrize('seed', range(3))
def test_jittered_lossy_bursty_reordered_phase_decides_like_the_uniform_one(seed):
    rng = np.random.default_rng(seed)
    n = int((DURATION + 1.5) * RATE)
    stamps = T0 - 1.0 + np.arange(n) / RATE + rng.uniform(0.0, 0.002, n)
    keep = rng.random(n) >= 0.2
    for start in rng.uniform(T0, T0 + DURATION, 3):
        keep &= ~((stamps >= start) & (stamps < start + 0.05))
    stamps = stamps[keep]
    swap = rng.choice(stamps.shape[0] - 1, 10, replace=False)
    order = np.arange(stamps.shape[0])
    order[swap], order[swap + 1] = swap + 1, swap  # 10 samples arrive after their successor
    for amp, decision in (
        (np.array([2e-4, 9e-4, 3e-3]), 'fault'),
        (np.array([1e-4, 2e-4, 1e-4]), 'disturbance'),
    ):
        iso = isolator()
        res = run_phase(iso, stamps[order], velocity(amp))
        assert res.valid and res.decision == decision
        np.testing.assert_allclose(res.r, amp, rtol=0.01)
        assert iso.out_of_order > 0 and res.window.samples < 0.85 * EXPECTED


def test_a_window_starved_of_samples_is_invalid_with_the_reason():
    stamps = T0 - 1.0 + np.arange(int((DURATION + 1.5) * RATE)) / RATE
    window = (stamps >= T0 + DURATION - WINDOW) & (stamps < T0 + DURATION)
    starved = stamps[~window | (np.arange(stamps.shape[0]) % 5 == 0)]  # 20 % of the window left
    res = run_phase(isolator(), starved, velocity(np.array([2e-4, 9e-4, 3e-3])))
    assert not res.valid and res.decision is None and res.isolated_thruster is None
    assert (
        res.reason.startswith('isolation window invalid: 160 of 800 samples')
        and 'coverage 0.20' in res.reason
    )
    assert res.as_list()[-1] == 0.0 and res.as_list()[2] == 0.0
    assert np.all(np.isfinite(res.r))  # r is still reported, not used
