"""
The FDD chain's rules in seconds, at any odometry rate (issue 24, "Any odometry rate").

Window coverage against the source's own sample period (rov_fdd.sampling.nominal_period), with
25 Hz and 10 Hz samples, lost and jittered stamps; the isolator deciding on a 25 Hz phase; the
detector bridging a 10 Hz source's 0.1 s intervals on its 200 Hz grid without a restart.
"""

import math

import numpy as np
import pytest
from rov_fdd.config import (
    build_detector,
    build_isolator,
    build_supervisor,
    load_fdd_params,
    window_rule,
)
from rov_fdd.sampling import check_window, gap_limit, nominal_period, SourcePeriod
from rov_model.model import ModelParameters

FDD = load_fdd_params()
VEHICLE = ModelParameters.from_yaml()
RULE = window_rule(FDD)
F = FDD['afd.frequency_hz']
WINDOW = FDD['isolation.window_s']
DURATION = FDD['afd.duration_s']
T0 = 20.0


def stamps(rate_hz: float, start: float, end: float) -> np.ndarray:
    """Stamps k / rate_hz in [start, end), as a source at that rate gives them."""
    k = np.arange(int(math.ceil(start * rate_hz - 1e-9)), int(math.ceil(end * rate_hz - 1e-9)))
    return k / rate_hz


@pytest.mark.parametrize('rate_hz', [10.0, 25.0, 50.0, 200.0])
def test_a_full_window_at_any_rate_is_covered(rate_hz):
    t = stamps(rate_hz, 0.0, WINDOW)
    assert nominal_period(t) == pytest.approx(1.0 / rate_hz, rel=1e-9)
    c = check_window(t, 0.0, WINDOW, nominal_period(t), F, RULE)
    assert c.valid, c.reason
    assert c.samples == c.expected_samples == int(round(WINDOW * rate_hz))
    assert c.coverage == 1.0


def test_coverage_of_25_hz_samples_is_measured_in_seconds():
    """
    Every 2nd of a 25 Hz record's window samples: 0.5 = min_coverage, valid; every 3rd: invalid.

    The period comes from the record around the window (here the full-rate pre-roll), so a
    window that lost samples is judged against the source's 40 ms, not its own spacing.
    """
    record = stamps(25.0, -10.0, WINDOW)
    period = nominal_period(record)
    assert period == pytest.approx(0.04)
    window = stamps(25.0, 0.0, WINDOW)
    half = check_window(window[::2], 0.0, WINDOW, period, F, RULE)
    assert half.valid and half.coverage == 0.5 and half.expected_samples == 100
    third = check_window(window[::3], 0.0, WINDOW, period, F, RULE)
    assert not third.valid
    assert '34 of 100 samples' in third.reason and 'source period 40.0 ms' in third.reason


def test_the_former_sample_count_would_have_refused_every_25_hz_window():
    """What issue 24 found: against fdd.rate_hz's 800 samples a 25 Hz window covers 0.125."""
    window = stamps(25.0, 0.0, WINDOW)
    against_200 = check_window(window, 0.0, WINDOW, 1.0 / FDD['fdd.rate_hz'], F, RULE)
    assert not against_200.valid and against_200.coverage == pytest.approx(0.125)
    assert check_window(window, 0.0, WINDOW, nominal_period(window), F, RULE).valid


def test_irregular_25_hz_stamps_give_the_period_and_a_valid_window():
    rng = np.random.default_rng(3)
    t = np.sort(stamps(25.0, -10.0, WINDOW) + rng.uniform(-0.012, 0.012, 350))
    period = nominal_period(t)
    assert period == pytest.approx(0.04, rel=0.05)
    window = t[(t >= 0.0) & (t < WINDOW)]
    c = check_window(window, 0.0, WINDOW, period, F, RULE)
    assert c.valid, c.reason
    assert c.coverage == pytest.approx(1.0, abs=0.05)


def test_a_gap_in_seconds_is_refused_at_any_rate():
    """max_gap_periods / f = 1 s: a 1.2 s outage in a 10 Hz window is invalid, 0.8 s is not."""
    t = stamps(10.0, 0.0, WINDOW)
    for outage, valid in ((0.8, True), (1.2, False)):
        kept = t[(t < 1.0) | (t >= 1.0 + outage)]
        c = check_window(kept, 0.0, WINDOW, 0.1, F, RULE)
        assert c.valid is valid, c.reason


def test_no_period_is_no_coverage():
    assert math.isnan(nominal_period([1.0]))
    c = check_window(np.zeros(0), 0.0, WINDOW, math.nan, F, RULE)
    assert not c.valid and c.expected_samples == 0


@pytest.mark.parametrize('amp,decision', [(3e-3, 'fault'), (1e-5, 'disturbance')])
def test_the_isolator_decides_on_a_25_hz_phase(amp, decision):
    iso = build_isolator(FDD, VEHICLE)
    iso.identifier = None
    iso.announce(T0, DURATION, [1.0] * 4)
    result = None
    for t in stamps(25.0, T0 - 5.0, T0 + DURATION + 0.5):
        x2 = 0.02 + amp * np.sin(2.0 * math.pi * F * (t - T0) + np.array([0.3, -1.0, 2.0]))
        r = iso.step(t, x2, 0.0, np.zeros(4), np.zeros(3), np.zeros(3))
        result = result or r
    assert result is not None and result.valid, result
    assert result.window.samples == 100 and result.window.coverage == 1.0
    assert result.decision == decision
    np.testing.assert_allclose(result.r, amp, rtol=1e-6)


def test_the_isolator_buffer_keeps_seconds_not_samples():
    iso = build_isolator(FDD, VEHICLE)
    for t in stamps(25.0, 0.0, 3.0 * iso.span_s):
        iso.step(t, np.zeros(3), 0.0, np.zeros(4), np.zeros(3), np.zeros(3))
    kept = [row[0] for row in iso._buffer]
    assert kept[-1] - kept[0] == pytest.approx(iso.span_s, abs=0.04)
    assert len(kept) == pytest.approx(iso.span_s * 25.0, abs=2)


def test_the_detector_bridges_a_10_hz_source_without_restarting():
    det = build_detector(FDD, VEHICLE)
    invalid = []
    t = stamps(10.0, 0.0, 8.0)
    for k, tk in enumerate(t):
        out = det.step(tk, [0.1 * tk, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0])
        if not out.valid:
            invalid.append((k, out.reason))
    assert invalid == []
    assert det.filled == (t.shape[0] - 1) * 19  # 19 grid steps of 5 ms bridged per 0.1 s
    assert out.reason == '' and math.isfinite(out.norm)


def mavlink_10_hz(n: int, seed: int = 0) -> np.ndarray:
    """
    Return n stamps of ArduSub's 10 Hz odometry: 10.3 Hz, jitter up to +35 ms, 1 in 20 lost.

    The intervals over 0.1 s are what restarted the detector 52 times on SITL (issue 25).
    """
    rng = np.random.default_rng(seed)
    steps = 1.0 / 10.3 + rng.uniform(-0.02, 0.035, n)
    steps[0] = 1.0 / 10.3
    t = np.cumsum(steps)
    return t[rng.random(n) >= 0.05]


def test_the_gap_limit_is_max_gap_s_or_periods_of_the_source():
    max_gap, periods = FDD['detection.max_gap_s'], FDD['detection.max_gap_periods']
    assert gap_limit(max_gap, periods, 0.005) == max_gap  # 200 Hz: the paper's 0.1 s
    assert gap_limit(max_gap, periods, 0.097) == pytest.approx(periods * 0.097)
    assert gap_limit(max_gap, periods, math.nan) == max_gap
    rule = SourcePeriod(max_gap, periods)
    assert rule.long(0.12)  # no period known yet: max_gap_s
    for _ in range(10):
        rule.long(0.097)
    assert not rule.long(0.2) and rule.long(periods * 0.097 + 0.01)


def test_the_detector_bridges_jittered_10_hz_mavlink_odometry():
    """Intervals of 0.06..0.23 s, many over max_gap_s: no restart; a 1 s outage still restarts."""
    t = mavlink_10_hz(300)
    assert np.max(np.diff(t)) > 2.0 * FDD['detection.max_gap_s']
    det = build_detector(FDD, VEHICLE)
    invalid = []
    for k, tk in enumerate(t):
        out = det.step(tk, [0.1 * tk, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0])
        if not out.valid:
            invalid.append((k, out.reason))
    assert invalid == []
    late = t[-1] + 1.0
    out = det.step(late, [0.1 * late, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert not out.valid and 'restarted after a 1.000 s gap' in out.reason


def test_the_detector_at_200_hz_keeps_max_gap_s():
    """At 200 Hz the limit is max_gap_s: a 0.1 s gap is bridged, 0.12 s restarts."""
    det = build_detector(FDD, VEHICLE)
    x1, x2, tau = [0.0, 0.0, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    t = stamps(200.0, 0.0, 1.0)
    assert all(det.step(tk, x1, x2, tau).valid for tk in t)
    assert det.step(t[-1] + 0.1, x1, x2, tau).valid
    assert not det.step(t[-1] + 0.22, x1, x2, tau).valid


def test_the_supervisor_takes_jittered_10_hz_residuals_as_no_restart():
    sup = build_supervisor(FDD)
    for tk in mavlink_10_hz(300):
        sup.step(float(tk), 0.1, 1.0, True)
    assert not any('without a residual sample' in e.message for e in sup.drain_events())
