"""
The LPF (9): designed from the paper's spec (5.1), order 8.

The per-sample SOS equals the design; the tf form is unusable.
"""

import math

import numpy as np
import pytest
from rov_fdd.lowpass import design_residual_filter, FilterSpec, SosFilter
import scipy.signal

FS = 200.0


def measured_gain(frequency_hz, seconds=60.0):
    """
    Return the steady-state gain of the per-sample SOS filter on a sinusoid.

    The least-squares amplitude of the output.
    """
    sos, _, _ = design_residual_filter()
    filt = SosFilter(sos, 3)
    t = np.arange(int(seconds * FS)) / FS
    x = np.sin(2 * math.pi * frequency_hz * t)
    y = np.array([filt.step((v, 0.0, -v))[0] for v in x])
    tail = t > seconds / 2
    basis = np.column_stack(
        [
            np.sin(2 * math.pi * frequency_hz * t[tail]),
            np.cos(2 * math.pi * frequency_hz * t[tail]),
        ]
    )
    coef, *_ = np.linalg.lstsq(basis, y[tail], rcond=None)
    return float(np.hypot(*coef))


def test_minimum_order_butterworth_from_the_paper_spec_is_order_8():
    sos, order, cutoff = design_residual_filter(FilterSpec())
    assert order == 8
    assert sos.shape == (4, 6)
    assert 0.5 < cutoff < 5.0


def test_filter_meets_the_spec_at_0p5_and_5_hz_measured_per_sample():
    assert 20 * math.log10(measured_gain(0.5)) >= -0.05 - 1e-6
    assert 20 * math.log10(measured_gain(5.0)) <= -140.0


def test_sos_form_matches_the_analog_butterworth_design():
    sos, order, cutoff = design_residual_filter()
    f = np.array([0.05, 0.2, 0.5, 0.66, 1.0, 2.0, 5.0])
    _, h = scipy.signal.sosfreqz(sos, worN=f, fs=FS)
    # bilinear transform of the analog Butterworth |H(j Omega)|^2 = 1 / (1 + (Omega /
    # Omega_c)^(2N)), Omega = tan(pi f / fs) (pre-warped cutoff)
    ratio = np.tan(math.pi * f / FS) / math.tan(math.pi * cutoff / FS)
    expected = 1.0 / np.sqrt(1.0 + ratio ** (2 * order))
    np.testing.assert_allclose(np.abs(h), expected, rtol=1e-6, atol=1e-12)
    for freq in (0.5, 1.0):
        idx = list(f).index(freq)
        assert measured_gain(freq) == pytest.approx(expected[idx], rel=1e-5)


def test_transfer_function_form_is_numerically_unusable():
    spec = FilterSpec()
    order, cutoff = scipy.signal.buttord(
        spec.passband_hz,
        spec.stopband_hz,
        spec.passband_attenuation_db,
        spec.stopband_attenuation_db,
        fs=FS,
    )
    b, a = scipy.signal.butter(order, cutoff, output='ba', fs=FS)
    # the expanded denominator no longer places the poles: some leave the unit circle
    assert np.max(np.abs(np.roots(a))) > 1.0
    # and the passband specification is lost (the SOS form meets it)
    _, h_tf = scipy.signal.freqz(b, a, worN=[0.5], fs=FS)
    assert 20 * math.log10(abs(h_tf[0])) < -0.1
    # a unit step does not settle to 1 within 100 s (the SOS form does, to 1e-9)
    step = np.ones(20000)
    assert abs(scipy.signal.lfilter(b, a, step)[-1] - 1.0) > 1e-3
    sos, _, _ = design_residual_filter(spec)
    assert abs(scipy.signal.sosfilt(sos, step)[-1] - 1.0) < 1e-9


def test_per_sample_step_equals_block_filtering_and_continues_state():
    sos, _, _ = design_residual_filter()
    rng = np.random.default_rng(3)
    x = rng.standard_normal((600, 3))
    a = SosFilter(sos, 3)
    per_sample = np.array([a.step(row) for row in x])
    reference = scipy.signal.sosfilt(sos, x, axis=0)
    np.testing.assert_allclose(per_sample, reference, rtol=1e-9, atol=1e-12)
    b = SosFilter(sos, 3)
    first = b.filter_block(x[:250])
    rest = np.array([b.step(row) for row in x[250:400]])
    last = b.filter_block(x[400:])
    np.testing.assert_allclose(np.vstack([first, rest, last]), reference, rtol=1e-9, atol=1e-12)


def test_reset_to_steady_state_of_a_constant_input():
    sos, _, _ = design_residual_filter()
    f = SosFilter(sos, 3)
    f.reset([2.0, -1.0, 0.5])
    for _ in range(50):
        y = f.step([2.0, -1.0, 0.5])
    np.testing.assert_allclose(y, [2.0, -1.0, 0.5], rtol=1e-9)


@pytest.mark.parametrize(
    'kwargs', [{'passband_hz': 6.0}, {'stopband_hz': 150.0}, {'passband_attenuation_db': 200.0}]
)
def test_bad_specification_is_rejected(kwargs):
    with pytest.raises(ValueError):
        FilterSpec(**kwargs)


def test_bad_sos_is_rejected():
    with pytest.raises(ValueError):
        SosFilter(np.ones((2, 5)), 3)
    with pytest.raises(ValueError):
        SosFilter(np.ones((2, 6)) * 2.0, 3)
