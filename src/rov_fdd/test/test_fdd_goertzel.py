"""The generalized Goertzel algorithm (15): numpy's FFT bin, non-integer bins, streaming."""

import math

import numpy as np
import pytest
from rov_fdd.goertzel import fit_sinusoid, Goertzel, goertzel, goertzel_power, sinusoid_amplitude


@pytest.mark.parametrize('seed', range(5))
def test_equals_numpy_fft_bin_on_random_signals(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(16, 1200))
    x = rng.standard_normal((n, 3)) + rng.uniform(-5, 5)
    spectrum = np.fft.fft(x, axis=0)
    for k in (0, 1, 2, n // 3, n // 2):
        np.testing.assert_allclose(
            goertzel(x, k), spectrum[k], rtol=0, atol=1e-9 * max(1.0, np.abs(spectrum).max())
        )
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
    np.testing.assert_allclose(
        np.angle(g.value()), np.angle(np.exp(1j * (phase - math.pi / 2))), atol=1e-9
    )
    g.reset()
    assert g.count == 0 and np.all(g.value() == 0)


def test_bad_arguments():
    with pytest.raises(ValueError):
        goertzel(np.zeros(0), 1)
    with pytest.raises(ValueError):
        Goertzel.for_frequency(150.0, 200.0)
    with pytest.raises(ValueError):
        goertzel(np.ones(8), math.nan)


# --- the stamped form of (15): least squares of mean + sinusoid at f on the samples' own stamps
# ---
FS, F, N = 200.0, 0.5, 800  # the paper's window (5.1): 4 s at 200 Hz, 2 periods of 0.5 Hz


@pytest.mark.parametrize('seed', range(4))
def test_stamped_fit_equals_goertzel_on_uniform_samples(seed):
    """
    Equal to the exact DFT bin to roundoff, and to the Goertzel value.

    Equal to the exact DFT bin to roundoff (1e-13 of it), and to the Goertzel value within the
    Goertzel recursion's own roundoff (its test above: 1e-9 of the spectrum, the DC term included).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(N) / FS
    x = rng.standard_normal((N, 3)) * 1e-3 + rng.uniform(-0.1, 0.1, 3)
    fit = fit_sinusoid(t, x, F, t_ref=t[0])
    spectrum = np.fft.fft(x, axis=0)
    exact = spectrum[int(F * N / FS)]
    np.testing.assert_allclose(fit.dft_value(N), exact, rtol=0, atol=1e-13 * np.max(np.abs(exact)))
    g = goertzel(x, F * N / FS)
    np.testing.assert_allclose(fit.dft_value(N), g, rtol=0, atol=1e-9 * np.max(np.abs(spectrum)))
    np.testing.assert_allclose(fit.r, sinusoid_amplitude(exact, N), rtol=1e-12)
    assert fit.noise_gain == pytest.approx(1.0, abs=1e-9) and fit.samples == N
    # the same window stamped on a vehicle's wall clock: float64 stamps near 1.7e9 s resolve 0.24
    # us, a phase error of 2 pi f 0.24 us = 7.5e-7 rad at most
    t_wall = 1.7e9 + rng.uniform(0.0, 1e6) + t
    wall = fit_sinusoid(t_wall, x, F, t_ref=t_wall[0])
    np.testing.assert_allclose(wall.r, fit.r, rtol=2e-6)


def _stamped_signal(rng, t, amp, phase, mean):
    return mean + amp * np.sin(2 * math.pi * F * t[:, None] + phase)


def _lossy_stamps(rng, loss=0.2, burst_s=0.05, bursts=4, jitter_s=0.002):
    """
    Return 800 grid instants with random loss, bursts and jitter.

    20 % random loss, bursts of 50 ms, and each stamp jittered by up to 2 ms.
    """
    t = np.arange(N) / FS + rng.uniform(0.0, jitter_s, N)
    keep = rng.random(N) >= loss
    for start in rng.uniform(0.0, 4.0 - burst_s, bursts):
        keep &= ~((t >= start) & (t < start + burst_s))
    return t[keep]


@pytest.mark.parametrize('seed', range(6))
def test_stamped_fit_recovers_amplitude_and_phase_on_jittered_lossy_bursty_samples(seed):
    """
    Without noise the fit is exact on any stamps; with noise it stays within 4 sigma.

    Without noise the fit is exact on any stamps (1e-9 of the amplitude, 1e-9 rad; measured
    ~1e-14); with the velocity noise of the paper's scenario (1e-3 m/s per sample) the error stays
    within 4 standard deviations of the fit, 1e-3 sqrt(2/800) noise_gain = 6e-5 m/s per quadrature
    (noise_gain 1.13-1.20).
    """
    rng = np.random.default_rng(100 + seed)
    t = _lossy_stamps(rng)
    amp, phase = np.array([3e-3, 1e-3, 5e-3]), rng.uniform(-math.pi, math.pi, 3)
    mean = np.array([0.05, -0.03, 0.01])  # a drifting vehicle: the mean must not leak in
    x = _stamped_signal(rng, t, amp, phase, mean)
    fit = fit_sinusoid(t, x, F, t_ref=0.0, nominal_samples=N)
    assert 0.6 * N < fit.samples < 0.85 * N
    np.testing.assert_allclose(fit.r, amp, rtol=1e-9)
    # sin(w t + phi) = Re(exp(j (w t + phi - pi/2)))
    np.testing.assert_allclose(
        np.angle(fit.amplitude * np.exp(-1j * (phase - math.pi / 2))), 0.0, atol=1e-9
    )
    np.testing.assert_allclose(fit.mean, mean, atol=1e-6)
    sigma = 1e-3
    noisy = fit_sinusoid(
        t, x + rng.standard_normal(x.shape) * sigma, F, t_ref=0.0, nominal_samples=N
    )
    std = sigma * math.sqrt(2.0 / N) * noisy.noise_gain  # per quadrature
    assert np.all(np.abs(noisy.amplitude - fit.amplitude) < 4 * math.sqrt(2) * std)
    assert 1.0 < noisy.noise_gain < 1.5


def test_the_stamped_dft_sum_would_leak_the_mean_on_lossy_samples():
    """
    Why the fit: the plain DFT sum on the kept stamps leaks the mean.

    It picks up a constant velocity, the fit does not.
    """
    rng = np.random.default_rng(7)
    t = _lossy_stamps(rng)
    x = np.full((t.shape[0], 1), 0.05)  # 5 cm/s and no sinusoid at all
    dft_sum = 2.0 * np.abs(np.sum(x[:, 0] * np.exp(-2j * math.pi * F * t))) / t.shape[0]
    assert dft_sum > 7.0e-4  # c3 of fdd.yaml: a false alarm
    assert fit_sinusoid(t, x, F, t_ref=0.0).r[0] < 1e-12


def test_fit_rejects_bad_input():
    with pytest.raises(ValueError):
        fit_sinusoid(np.arange(2.0), np.zeros(2), F, 0.0)
    with pytest.raises(ValueError):
        fit_sinusoid(np.arange(5.0), np.zeros(4), F, 0.0)
    with pytest.raises(ValueError):
        fit_sinusoid(np.arange(5.0), np.zeros(5), 0.0, 0.0)
    same = fit_sinusoid(np.zeros(5), np.arange(5.0), F, 0.0)  # one instant: not identifiable
    assert same.noise_gain == math.inf
