"""Detection (10) and the detector's reaction to bad input."""

import math

import numpy as np
import pytest
from rov_fdd.config import build_detector
from test_fdd_support import DT, FDD, simulate, VEHICLE

NOISE = [0.01, 0.01, 1e-3, 1e-3, 1e-3, 1.745e-3]


def run_detector(duration, **kwargs):
    det = build_detector(FDD, VEHICLE)
    outs = []
    simulate(
        duration,
        noise=NOISE,
        on_sample=lambda k, t, x1, x2, tau_c, u: outs.append(det.step(t, x1, x2, tau_c)),
        **kwargs,
    )
    return outs


def test_no_detection_fault_free_and_a_detection_after_a_large_disturbance():
    quiet = run_detector(20.0)
    assert all(o.valid for o in quiet) and not any(o.detected for o in quiet)
    assert (
        max(o.norm for o in quiet[int(FDD['detection.warmup_s'] / DT):]) < FDD['detection.c1'] / 3
    )
    hit = run_detector(
        20.0, d_of_t=lambda t: [1500.0, -800.0, 400.0] if t >= 10.0 else [0.0, 0.0, 0.0]
    )
    first = next(o.t for o in hit if o.detected)
    assert 10.0 < first < 12.0  # the 8th-order LPF delays by ~1 s
    o = hit[-1]
    assert o.threshold == pytest.approx(
        FDD['detection.c1'] + FDD['detection.c2'] * np.linalg.norm([1500.0, -800.0, 400.0]),
        rel=0.1,
    )
    assert o.as_list()[3:5] == [o.norm, o.threshold] and o.as_list()[-1] == o.t


def test_nan_input_is_invalid_never_a_detection_and_restarts_with_warmup():
    det = build_detector(FDD, VEHICLE)
    outs = []
    bad_at = int(12.0 / DT)

    def on(k, t, x1, x2, tau_c, u):
        if bad_at <= k < bad_at + 5:
            x2 = x2.copy()
            x2[1] = math.nan
        outs.append(det.step(t, x1, x2, tau_c))

    simulate(
        20.0,
        noise=NOISE,
        d_of_t=lambda t: [1500.0, -800.0, 400.0] if t >= 8.0 else [0.0, 0.0, 0.0],
        on_sample=on,
    )
    assert outs[bad_at - 1].detected
    for o in outs[bad_at:bad_at + 5]:
        assert not o.valid and not o.detected and o.reason
        assert all(math.isnan(v) for v in o.as_list()[:5])
    after = outs[bad_at + 5:]
    warm = [o for o in after if o.t < outs[bad_at + 5].t + FDD['detection.warmup_s']]
    assert all(o.valid and not o.detected for o in warm)
    assert any(o.detected for o in after[len(warm):])


def test_time_not_advancing_and_gaps():
    det = build_detector(FDD, VEHICLE)
    x1, x2, tau = [0.0, 0.0, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    assert det.step(0.0, x1, x2, tau).valid
    assert det.step(0.005, x1, x2, tau).valid
    stale = det.step(0.005, x1, x2, tau)
    assert not stale.valid and not stale.detected
    gap = det.step(1.0, x1, x2, tau)
    # a restart is signalled by one invalid sample (the supervisor restarts its warm-up on it)
    assert not gap.valid and 'gap' in gap.reason and not gap.detected and math.isnan(gap.norm)
    assert det.step(1.005, x1, x2, tau).valid
    assert not det.step(1.01, x1, [0.0, 0.0], tau).valid
    assert not det.step(math.nan, x1, x2, tau).valid
    assert not det.step(1.015, x1, x2, ['a', 0.0, 0.0]).valid


def test_lost_samples_are_bridged_on_the_grid():
    """
    20 % of the samples lost at random plus bursts of 10.

    No false alarm, the same detection and, once settled, the residual of the full stream.
    """
    full, lossy = build_detector(FDD, VEHICLE), build_detector(FDD, VEHICLE)
    rng = np.random.default_rng(3)
    pairs = []

    def on(k, t, x1, x2, tau_c, u):
        ref = full.step(t, x1, x2, tau_c)
        if rng.random() < 0.2 or 2000 <= k % 2500 < 2010:
            return
        pairs.append((ref, lossy.step(t, x1, x2, tau_c)))

    simulate(
        30.0,
        noise=NOISE,
        d_of_t=lambda t: [1500.0, -800.0, 400.0] if t >= 15.0 else [0.0, 0.0, 0.0],
        on_sample=on,
    )
    assert lossy.filled > 0.2 * len(pairs)
    assert all(b.valid for _, b in pairs)
    warm = [b for _, b in pairs if FDD['detection.warmup_s'] <= b.t < 15.0]
    assert max(b.norm for b in warm) < FDD['detection.c1'] / 3 and not any(
        b.detected for b in warm
    )
    first = [next(o.t for o in outs if o.detected) for outs in zip(*pairs)]
    assert abs(first[0] - first[1]) < 0.1
    settled = [(a, b) for a, b in pairs if b.t >= 22.0]
    err = max(abs(b.norm - a.norm) for a, b in settled)
    assert err < 0.02 * np.linalg.norm([1500.0, -800.0, 400.0])


def test_warmup_counts_from_the_first_stamp_on_a_vehicle_clock():
    """
    A vehicle's wall clock starts at ~1.7e9 s.

    Detection is still off for warmup_s from the first sample.
    """
    det = build_detector(FDD, VEHICLE)
    t0 = 1.7e9
    outs = []
    simulate(
        12.0,
        noise=NOISE,
        d_of_t=lambda t: [3000.0, 0.0, 0.0],
        on_sample=lambda k, t, x1, x2, tau_c, u: outs.append(det.step(t0 + t, x1, x2, tau_c)),
    )
    above = [o for o in outs if o.norm > o.threshold]
    assert above and above[0].t - t0 < FDD['detection.warmup_s']  # the residual is over (10) early
    first = next(o.t for o in outs if o.detected)
    assert first - t0 == pytest.approx(FDD['detection.warmup_s'], abs=2 * DT)
    assert all(o.reason == 'warming up' for o in outs if o.t - t0 < FDD['detection.warmup_s'] - DT)
