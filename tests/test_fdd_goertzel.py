"""The generalized Goertzel algorithm (15): equal to numpy's FFT bin, non-integer bins, streaming."""
import math

import numpy as np
import pytest

from rov_fdd.goertzel import Goertzel, goertzel, goertzel_power, sinusoid_amplitude


@pytest.mark.parametrize('seed', range(5))
def test_equals_numpy_fft_bin_on_random_signals(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(16, 1200))
    x = rng.standard_normal((n, 3)) + rng.uniform(-5, 5)
    spectrum = np.fft.fft(x, axis=0)
    for k in (0, 1, 2, n // 3, n // 2):
        np.testing.assert_allclose(goertzel(x, k), spectrum[k], rtol=0, atol=1e-9 * max(1.0, np.abs(spectrum).max()))
    assert np.allclose(goertzel_power(x, 2), np.abs(spectrum[2]) ** 2, rtol=1e-9)


def test_window_of_the_paper_800_samples_bin_2():
    rng = np.random.default_rng(11)
    x = rng.standard_normal(800)
    assert abs(goertzel(x, 2) - np.fft.fft(x)[2]) < 1e-9


@pytest.mark.parametrize('k', [0.37, 2.5, 7.25, 101.9])
def test_non_integer_bin_equals_the_direct_dft_sum(k):
    rng = np.random.default_rng(int(k * 100))
    x = rng.standard_normal(500)
    n = np.arange(500)
    direct = np.sum(x * np.exp(-2j * math.pi * k * n / 500))
    assert abs(goertzel(x, k) - direct) < 1e-9 * max(1.0, abs(direct))


def test_streaming_equals_batch_and_gives_amplitude_and_phase():
    fs, f, n = 200.0, 0.5, 800
    t = np.arange(n) / fs
    amp, phase = np.array([3e-3, 1e-3, 5e-3]), np.array([0.3, -1.2, 2.0])
    x = amp * np.sin(2 * math.pi * f * t[:, None] + phase) + 0.7
    g = Goertzel.for_frequency(f, fs, 3)
    for row in x:
        g.update(row)
    batch = goertzel(x, f * n / fs)
    np.testing.assert_allclose(g.value(), batch, atol=1e-12)
    np.testing.assert_allclose(sinusoid_amplitude(g.value(), n), amp, rtol=1e-9)
    # sin(w t + phi) = cos(w t + phi - pi/2): the DFT phase is phi - pi/2
    np.testing.assert_allclose(np.angle(g.value()), np.angle(np.exp(1j * (phase - math.pi / 2))), atol=1e-9)
    g.reset()
    assert g.count == 0 and np.all(g.value() == 0)


def test_bad_arguments():
    with pytest.raises(ValueError):
        goertzel(np.zeros(0), 1)
    with pytest.raises(ValueError):
        Goertzel.for_frequency(150.0, 200.0)
    with pytest.raises(ValueError):
        goertzel(np.ones(8), math.nan)
