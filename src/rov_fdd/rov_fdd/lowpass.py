"""
The low-pass filter of (9): LPF(Gamma s/||s||) ~ xi_eq.

The paper (5.1) specifies a minimum-order IIR Butterworth filter: 200 Hz sampling, 0.5 Hz
passband edge with at most 0.05 dB attenuation, 5 Hz stopband edge with 140 dB attenuation,
"the resulting filter order is 8". `design_residual_filter` derives it with
scipy.signal.buttord/butter from that specification and returns second-order sections.

Why second-order sections: the cutoff is 0.66 Hz at 200 Hz sampling (normalized 0.0066), so
the eight poles sit within 0.01 of z = 1. Expanded into one transfer-function polynomial, the
denominator's coefficients lose the digits that place those poles: in double precision the
roots of the expanded denominator leave the unit circle (|z| = 1.0004) and the passband gain
is off by 0.3 dB (test/test_fdd_lowpass.py shows both). Each section only carries one pole
pair, which double precision represents faithfully.
"""

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.signal


@dataclass(frozen=True)
class FilterSpec:
    """The design specification of (9) (paper 5.1)."""

    sample_rate_hz: float = 200.0
    passband_hz: float = 0.5
    stopband_hz: float = 5.0
    passband_attenuation_db: float = 0.05
    stopband_attenuation_db: float = 140.0

    def __post_init__(self) -> None:
        nyquist = self.sample_rate_hz / 2.0
        if not (0.0 < self.passband_hz < self.stopband_hz < nyquist):
            raise ValueError(
                f'lowpass: need 0 < passband ({self.passband_hz}) < stopband ({self.stopband_hz})'
                f' < Nyquist ({nyquist}) Hz'
            )
        if not (0.0 < self.passband_attenuation_db < self.stopband_attenuation_db):
            raise ValueError('lowpass: need 0 < passband attenuation < stopband attenuation (dB)')


def design_residual_filter(spec: FilterSpec = FilterSpec()) -> tuple[np.ndarray, int, float]:
    """
    Minimum-order digital Butterworth meeting `spec`: (sos, order, -3 dB cutoff in Hz).

    scipy.signal.buttord picks the order and the natural frequency so that the passband edge is
    met exactly; butter(output='sos') designs it by the bilinear transform with pre-warping,
    as MATLAB's Digital Filter Design tool does. For the paper's spec the order is 8.
    """
    order, cutoff = scipy.signal.buttord(
        spec.passband_hz,
        spec.stopband_hz,
        spec.passband_attenuation_db,
        spec.stopband_attenuation_db,
        fs=spec.sample_rate_hz,
    )
    sos = scipy.signal.butter(order, cutoff, btype='low', output='sos', fs=spec.sample_rate_hz)
    return sos, int(order), float(cutoff)


class SosFilter:
    """
    A cascade of second-order sections applied one sample at a time to `channels` signals.

    Direct form II transposed per section, the structure scipy.signal.sosfilt uses, so `step`
    and `filter_block` give the same numbers. `step` is written on Python floats: for three
    channels and four sections it is several times faster than numpy, whose per-call overhead
    (~1 us) would dominate the 60 multiply-adds per sample (the reason it is hand-written).
    """

    def __init__(self, sos: np.ndarray, channels: int) -> None:
        sos = np.asarray(sos, dtype=float)
        if sos.ndim != 2 or sos.shape[1] != 6 or sos.shape[0] < 1:
            raise ValueError(f'SosFilter: sos must have shape (n_sections, 6), got {sos.shape}')
        if not np.allclose(sos[:, 3], 1.0):
            raise ValueError('SosFilter: sections must be normalized (a0 = 1)')
        if channels < 1:
            raise ValueError(f'SosFilter: channels must be >= 1, got {channels}')
        self.sos = sos
        self.channels = int(channels)
        self._coef = [tuple(float(c) for c in row) for row in sos]
        self._b_a = [(b0, b1, b2, a1, a2) for b0, b1, b2, _a0, a1, a2 in self._coef]
        self._zi_unit = scipy.signal.sosfilt_zi(sos)
        self.reset()

    def reset(self, value: np.ndarray | None = None) -> None:
        """Zero state, or the steady state of a constant input `value` (one per channel)."""
        n = len(self._coef)
        if value is None:
            self._z = [[0.0, 0.0] * n for _ in range(self.channels)]
            return
        value = np.broadcast_to(np.asarray(value, dtype=float), (self.channels,))
        self._z = [(self._zi_unit * v).ravel().tolist() for v in value]

    def step(self, x: Sequence[float] | np.ndarray) -> list[float]:
        """Filter one sample (a sequence of `channels` floats); returns the filtered sample."""
        if self.channels == 3:
            return self._step3(float(x[0]), float(x[1]), float(x[2]))
        out = []
        b_a = self._b_a
        for ch in range(self.channels):
            z = self._z[ch]
            v = float(x[ch])
            j = 0
            for b0, b1, b2, a1, a2 in b_a:
                y = b0 * v + z[j]
                z[j] = b1 * v - a1 * y + z[j + 1]
                z[j + 1] = b2 * v - a2 * y
                v = y
                j += 2
            out.append(v)
        return out

    def _step3(self, v0: float, v1: float, v2: float) -> list[float]:
        """
        Do `step` for three channels (the detector's xi_eq).

        The channels are side by side in each section.
        """
        za, zb, zc = self._z
        j = 0
        for b0, b1, b2, a1, a2 in self._b_a:
            k = j + 1
            y = b0 * v0 + za[j]
            za[j] = b1 * v0 - a1 * y + za[k]
            za[k] = b2 * v0 - a2 * y
            v0 = y
            y = b0 * v1 + zb[j]
            zb[j] = b1 * v1 - a1 * y + zb[k]
            zb[k] = b2 * v1 - a2 * y
            v1 = y
            y = b0 * v2 + zc[j]
            zc[j] = b1 * v2 - a1 * y + zc[k]
            zc[k] = b2 * v2 - a2 * y
            v2 = y
            j += 2
        return [v0, v1, v2]

    def filter_block(self, x: np.ndarray) -> np.ndarray:
        """Filter samples x of shape (n, channels), continuing from (and updating) the state."""
        x = np.asarray(x, dtype=float)
        if x.ndim != 2 or x.shape[1] != self.channels:
            raise ValueError(
                f'SosFilter.filter_block: expected shape (n, {self.channels}), got {x.shape}'
            )
        zi = np.array(self._z).reshape(self.channels, len(self._coef), 2).transpose(1, 2, 0)
        y, zf = scipy.signal.sosfilt(self.sos, x, axis=0, zi=zi)
        self._z = zf.transpose(2, 0, 1).reshape(self.channels, -1).tolist()
        return y
