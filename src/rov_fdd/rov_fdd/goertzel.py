"""The generalized Goertzel algorithm: the DFT of a window at one (possibly non-integer) bin.

The isolation residual r of (15) is the DFT at the injection frequency f of the last 4 s of the
measured velocities. The paper (5.1) evaluates it with the Goertzel algorithm to avoid an FFT
online. This is the generalized form (P. Sysel and P. Rajmic, "Goertzel algorithm generalized
to non-integer multiples of fundamental frequency", EURASIP J. Adv. Signal Process. 2012:56):
for any real bin k (omega = 2 pi k / N) it returns the complex value

    X(k) = sum_{n=0}^{N-1} x[n] exp(-j 2 pi k n / N),

equal to numpy.fft.fft(x)[k] when k is an integer. One second-order recursion per sample
(O(1) work and O(1) memory per sample, usable while the samples arrive):

    s[n] = x[n] + 2 cos(omega) s[n-1] - s[n-2]
    y    = s[N-1] - exp(-j omega) s[N-2]        (= sum x[m] exp(j omega (N-1-m)))
    X(k) = exp(-j omega (N-1)) y

Hand-written because neither numpy nor scipy offers a single-bin streaming DFT.
"""
import cmath
import math

import numpy as np


class Goertzel:
    """Streaming generalized Goertzel over `channels` signals at angular frequency omega (rad/sample)."""

    def __init__(self, omega: float, channels: int = 1) -> None:
        if not math.isfinite(omega):
            raise ValueError(f"Goertzel: omega must be finite, got {omega}")
        if channels < 1:
            raise ValueError(f"Goertzel: channels must be >= 1, got {channels}")
        self.omega = float(omega)
        self.channels = int(channels)
        self._coeff = 2.0 * math.cos(self.omega)
        self.reset()

    @classmethod
    def for_frequency(cls, frequency_hz: float, sample_rate_hz: float, channels: int = 1) -> 'Goertzel':
        """The recursion at a physical frequency (any real value below Nyquist)."""
        if not (sample_rate_hz > 0.0 and 0.0 <= frequency_hz < sample_rate_hz / 2.0):
            raise ValueError(f"Goertzel: need 0 <= f ({frequency_hz}) < fs/2 ({sample_rate_hz / 2.0})")
        return cls(2.0 * math.pi * frequency_hz / sample_rate_hz, channels)

    def reset(self) -> None:
        self.count = 0
        self._s1 = [0.0] * self.channels
        self._s2 = [0.0] * self.channels

    def update(self, x) -> None:
        """Feed one sample (a sequence of `channels` floats)."""
        c = self._coeff
        s1, s2 = self._s1, self._s2
        for i in range(self.channels):
            s0 = float(x[i]) + c * s1[i] - s2[i]
            s2[i] = s1[i]
            s1[i] = s0
        self.count += 1

    def value(self) -> np.ndarray:
        """Complex DFT X(k) of the samples fed since the last reset, one per channel."""
        if self.count == 0:
            return np.zeros(self.channels, dtype=complex)
        w = self.omega
        back = cmath.exp(-1j * w)
        rot = cmath.exp(-1j * w * (self.count - 1))
        return np.array([rot * (self._s1[i] - back * self._s2[i]) for i in range(self.channels)])


def goertzel(x: np.ndarray, k: float, axis: int = 0) -> np.ndarray:
    """Complex DFT of x along `axis` at the real bin k (non-integer allowed), by the recursion above.

    For an integer k this equals numpy.fft.fft(x, axis=axis)[k]. The bin of frequency f for N
    samples at rate fs is k = f N / fs.
    """
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    n = x.shape[0]
    if n == 0:
        raise ValueError("goertzel: empty signal")
    if not math.isfinite(k):
        raise ValueError(f"goertzel: bin must be finite, got {k}")
    omega = 2.0 * math.pi * k / n
    coeff = 2.0 * math.cos(omega)
    # the recursion on Python floats, one signal at a time (numpy's per-sample overhead would dominate)
    last, before = [], []
    for col in x.reshape(n, -1).T.tolist():
        s1 = s2 = 0.0
        for sample in col:
            s0 = sample + coeff * s1 - s2
            s2 = s1
            s1 = s0
        last.append(s1)
        before.append(s2)
    s1 = np.array(last).reshape(x.shape[1:])
    s2 = np.array(before).reshape(x.shape[1:])
    return np.exp(-1j * omega * (n - 1)) * (s1 - np.exp(-1j * omega) * s2)


def goertzel_power(x: np.ndarray, k: float, axis: int = 0) -> np.ndarray:
    """|X(k)|^2 of `goertzel`."""
    value = goertzel(x, k, axis)
    return value.real ** 2 + value.imag ** 2


def sinusoid_amplitude(dft_value: np.ndarray, n_samples: int) -> np.ndarray:
    """Amplitude of a sinusoid from its DFT value: 2 |X(k)| / N (exact for a whole number of periods)."""
    return 2.0 * np.abs(dft_value) / float(n_samples)
