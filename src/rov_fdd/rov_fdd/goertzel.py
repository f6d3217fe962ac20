"""
The generalized Goertzel algorithm: the DFT of a window at one (possibly non-integer) bin.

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

`fit_sinusoid` is the same quantity on samples with their own time stamps (jittered, with losses):
the least-squares fit of a mean and the sinusoid at f (its docstring says why this form).
"""

import cmath
from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


class Goertzel:
    """Streaming generalized Goertzel over `channels` signals at omega (rad/sample)."""

    def __init__(self, omega: float, channels: int = 1) -> None:
        if not math.isfinite(omega):
            raise ValueError(f'Goertzel: omega must be finite, got {omega}')
        if channels < 1:
            raise ValueError(f'Goertzel: channels must be >= 1, got {channels}')
        self.omega = float(omega)
        self.channels = int(channels)
        self._coeff = 2.0 * math.cos(self.omega)
        self.reset()

    @classmethod
    def for_frequency(
        cls, frequency_hz: float, sample_rate_hz: float, channels: int = 1
    ) -> 'Goertzel':
        """Return the recursion at a physical frequency (any real value below Nyquist)."""
        if not (sample_rate_hz > 0.0 and 0.0 <= frequency_hz < sample_rate_hz / 2.0):
            raise ValueError(
                f'Goertzel: need 0 <= f ({frequency_hz}) < fs/2 ({sample_rate_hz / 2.0})'
            )
        return cls(2.0 * math.pi * frequency_hz / sample_rate_hz, channels)

    def reset(self) -> None:
        self.count = 0
        self._s1 = [0.0] * self.channels
        self._s2 = [0.0] * self.channels

    def update(self, x: Sequence[float] | np.ndarray) -> None:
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
    """
    Complex DFT of x along `axis` at the real bin k (non-integer allowed), by the recursion above.

    For an integer k this equals numpy.fft.fft(x, axis=axis)[k]. The bin of frequency f for N
    samples at rate fs is k = f N / fs.
    """
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    n = x.shape[0]
    if n == 0:
        raise ValueError('goertzel: empty signal')
    if not math.isfinite(k):
        raise ValueError(f'goertzel: bin must be finite, got {k}')
    omega = 2.0 * math.pi * k / n
    coeff = 2.0 * math.cos(omega)
    # the recursion on Python floats, one signal at a time (numpy's per-sample overhead would
    # dominate)
    last, before = [], []
    for col in x.reshape(n, -1).T.tolist():
        s1 = s2 = 0.0
        for sample in col:
            s0 = sample + coeff * s1 - s2
            s2 = s1
            s1 = s0
        last.append(s1)
        before.append(s2)
    last_s1 = np.array(last).reshape(x.shape[1:])
    last_s2 = np.array(before).reshape(x.shape[1:])
    return np.exp(-1j * omega * (n - 1)) * (last_s1 - np.exp(-1j * omega) * last_s2)


def goertzel_power(x: np.ndarray, k: float, axis: int = 0) -> np.ndarray:
    """|X(k)|^2 of `goertzel`."""
    value = goertzel(x, k, axis)
    return value.real**2 + value.imag**2


def sinusoid_amplitude(dft_value: np.ndarray, n_samples: int) -> np.ndarray:
    """Amplitude of a sinusoid from its DFT value: 2 |X(k)| / N (exact for whole periods)."""
    return 2.0 * np.abs(dft_value) / float(n_samples)


@dataclass(frozen=True)
class SinusoidFit:
    """
    Least-squares fit of a sinusoid at f, one value per channel.

    x(t) ~ mean + Re(amplitude exp(j 2 pi f (t - t_ref))).

    `amplitude` is complex: for x = b cos(theta) + c sin(theta) it is b - j c, so |amplitude| is
    the sinusoid's amplitude and, on N uniform samples over whole periods, (N / 2) amplitude is the
    DFT value X(k) of `goertzel` (phase referred to t_ref). `noise_gain` is the standard deviation
    of the fitted quadratures relative to the uniform full window of `nominal_samples` (1 there;
    sqrt(1/q) for a uniform fraction q of it, more when the gaps make the cos / sin columns
    non-orthogonal).
    """

    amplitude: np.ndarray
    mean: np.ndarray
    samples: int
    noise_gain: float

    @property
    def r(self) -> np.ndarray:
        """|amplitude|: the amplitude of the sinusoid at f, r_i of (15) before R."""
        return np.abs(self.amplitude)

    def dft_value(self, n_samples: int) -> np.ndarray:
        """
        Return the DFT value X(k) = (N / 2) amplitude.

        The value N uniform samples over whole periods would give.
        """
        return 0.5 * float(n_samples) * self.amplitude


def fit_sinusoid(
    t: Vector,
    x: Vector,
    frequency_hz: float,
    t_ref: float,
    nominal_samples: int | None = None,
) -> SinusoidFit:
    """
    Return the residual r of (15) on stamped samples.

    Least squares of [1, cos, sin](2 pi f (t - t_ref)).

    t (n,) are the samples' own stamps (any order is accepted, duplicates are not), x (n, channels)
    or (n,) their values. Solved with numpy.linalg.lstsq (an SVD: no normal equations formed).

    Why this estimator rather than the DFT sum sum_n x(t_n) exp(-j omega t_n) on the stamps:
    - on N uniform samples covering whole periods of f (the paper's window, 5.1: 800 samples at
      200 Hz, 2 periods of 0.5 Hz) the columns 1, cos and sin are orthogonal, with squared norms N,
      N/2 and N/2, so the fit is (2/N) sum x cos, (2/N) sum x sin: exactly the DFT of (15) at f
      (the Goertzel value, to roundoff) and the constant is rejected exactly, as the DFT does;
    - on samples with losses or bursts that orthogonality is gone: the stamped DFT sum then leaks
      the mean velocity (and the other quadrature) into the bin, by |mean| |sum_kept exp(-j omega
      t_n)| / N, e.g. 4 % of the mean for 20 % random loss of 800 samples, far above c3 for a
      drifting vehicle; the least-squares fit separates the mean from the sinusoid whatever the
      sampling, and is the minimum-variance unbiased estimate for white noise (Gauss-Markov);
    - jittered stamps enter through the regressors' exact times, not through a sample index.
    No linear trend is fitted: the DFT of (15) (and c3, calibrated on it) does not reject one, and
    a trend column would make the fit differ from the DFT on uniform samples.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or x.shape[0] != t.shape[0]:
        raise ValueError(
            f'fit_sinusoid: t must be (n,) and x (n, ...), got {t.shape} and {x.shape}'
        )
    if t.shape[0] < 3:
        raise ValueError(f'fit_sinusoid: need at least 3 samples for 3 unknowns, got {t.shape[0]}')
    if not (math.isfinite(frequency_hz) and frequency_hz > 0.0 and math.isfinite(t_ref)):
        raise ValueError(
            f'fit_sinusoid: need f > 0 and a finite t_ref, got {frequency_hz}, {t_ref}'
        )
    theta = 2.0 * math.pi * frequency_hz * (t - t_ref)
    design = np.column_stack([np.ones_like(theta), np.cos(theta), np.sin(theta)])
    values = x.reshape(t.shape[0], -1)
    coef, _res, rank, sv = np.linalg.lstsq(design, values, rcond=None)
    n_ref = t.shape[0] if nominal_samples is None else int(nominal_samples)
    if rank < 3:
        noise_gain = math.inf
    else:
        # (D^T D)^-1 = V diag(1/sv^2) V^T; its quadrature block against 2 / n_ref of the uniform
        # window
        vt = np.linalg.svd(design, full_matrices=False)[2]
        cov = (vt.T / sv**2) @ vt
        noise_gain = math.sqrt(float(np.max(np.linalg.eigvalsh(cov[1:, 1:]))) * n_ref / 2.0)
    shape = x.shape[1:]
    return SinusoidFit(
        amplitude=(coef[1] - 1j * coef[2]).reshape(shape),
        mean=coef[0].reshape(shape),
        samples=int(t.shape[0]),
        noise_gain=noise_gain,
    )
