"""
Stamped samples.

When a window of them supports a decision, and their resampling onto the rate grid.

The AFD decision (15) and the identification use the samples' own stamps. Real timing (a vehicle's
odometry on wall time, a lossy link) gives windows with jitter, losses and bursts; a window is
rejected only when the data really cannot support a decision (`WindowRule`, whose numbers and their
derivation live in config/fdd.yaml `isolation.*`):

    samples >= min_samples,
    samples * T >= min_coverage * window_s                 (coverage of the full window, in s),
    longest interval of [start, end) without a sample <= max_gap_periods / f   (edges count).

T is the source's own sample period, measured from the stamps that arrived (`nominal_period`: the
median interval of the record around the window), not a configured rate: the rule is one of time,
so it holds for a 200 Hz simulator and a 25 Hz navigation source alike, with jittered stamps too
(the median of jittered intervals is the period). samples * T is the time the window's samples
account for at the source's own spacing; with no loss it is the window's length. The median is
the period while the record keeps more than half of its samples (intervals of one period are
then the majority); a source that loses more than half of them throughout looks like one at half
the rate (its coverage is over-estimated; the gap rule and min_samples still apply).
On the uniform 200 Hz record, T = 0.005 s to roundoff and the rule is the former count
samples >= min_coverage * round(window_s * 200) exactly.

`check_window` returns a `WindowCheck` (valid or not, with the reason and the measured numbers).

`gap_limit` is the longest interval between samples the detector bridges, the supervisor takes
as no restart and the identification accepts: max(detection.max_gap_s, detection.max_gap_periods
T), T the source's period (`SourcePeriod` on a stream, `nominal_period` on a record). A 200 Hz
source keeps max_gap_s; a 10 Hz one with MAVLink's jitter gets periods of its own.

`resample_on_grid` puts a record onto the uniform grid t_0 + j / fdd.rate_hz (the FDD's processing
rate, whatever the source's) for the algorithms that are discrete filters at that rate (the LPF
(9) and the thruster lag in the identification regressor): levels (a zero-order-held command)
are held, smooth signals are interpolated linearly. A record already on the grid is returned
unchanged (bit for bit), so uniform data gives the uniform result.
"""

from collections import deque
from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""

GRID_TOLERANCE_S = 1e-9
"""
s; a stamp this close to its grid point is on the grid (stamps computed as k * (1/200) differ by
~1e-14).
"""

PERIOD_INTERVALS = 15
"""
Intervals `SourcePeriod` takes the median of (odd: the median is one of them). Chosen: 1.5 s at
10 Hz, 75 ms at 200 Hz; the median is the period while fewer than 8 of the 15 are lost or late.
"""


@dataclass(frozen=True)
class WindowRule:
    """When a window of stamped samples supports a decision (fdd.yaml isolation.*)."""

    min_coverage: float
    max_gap_periods: float
    min_samples: int

    def __post_init__(self) -> None:
        if not (0.0 < self.min_coverage <= 1.0):
            raise ValueError(
                f'window rule: min_coverage must be in (0, 1], got {self.min_coverage}'
            )
        if not (math.isfinite(self.max_gap_periods) and self.max_gap_periods > 0.0):
            raise ValueError(
                f'window rule: max_gap_periods must be > 0, got {self.max_gap_periods}'
            )
        if (
            isinstance(self.min_samples, bool)
            or int(self.min_samples) != self.min_samples
            or self.min_samples < 3
        ):
            raise ValueError(
                f'window rule: min_samples must be an integer >= 3, got {self.min_samples}'
            )


@dataclass(frozen=True)
class WindowCheck:
    """
    The outcome of `check_window`.

    Valid, or invalid with the reason; the measured numbers either way.
    """

    valid: bool
    reason: str
    samples: int
    expected_samples: int
    coverage: float
    largest_gap_s: float


def nominal_period(t: Vector) -> float:
    """
    Return the source's sample period T (s) of sorted stamps t: the median interval.

    NaN with fewer than 2 stamps or no positive interval (a record that cannot say).
    """
    steps = np.diff(np.asarray(t, dtype=float))
    steps = steps[steps > 0.0]
    return float(np.median(steps)) if steps.shape[0] else math.nan


def gap_limit(max_gap_s: float, max_gap_periods: float, period_s: float) -> float:
    """
    Return the longest interval between samples that is bridged, s (the module docstring).

    max(max_gap_s, max_gap_periods period_s); max_gap_s alone for a period_s that is not a
    finite positive number (a source that has not said its period yet).
    """
    if math.isfinite(period_s) and period_s > 0.0:
        return max(max_gap_s, max_gap_periods * period_s)
    return max_gap_s


class SourcePeriod:
    """
    A stream's gap rule: `long(gap)` notes each interval and says if it is over `gap_limit`.

    T is the median of the last PERIOD_INTERVALS intervals before this one (none yet:
    max_gap_s alone); it is computed only for an interval over max_gap_s, so a fast source pays
    one append per sample.
    """

    def __init__(self, max_gap_s: float, max_gap_periods: float = 0.0) -> None:
        if not max_gap_s > 0.0:  # inf: no gap is long
            raise ValueError(f'gap rule: max_gap_s must be > 0, got {max_gap_s}')
        if not (math.isfinite(max_gap_periods) and max_gap_periods >= 0.0):
            raise ValueError(f'gap rule: max_gap_periods must be >= 0, got {max_gap_periods}')
        self.max_gap_s = float(max_gap_s)
        self.max_gap_periods = float(max_gap_periods)
        self._steps: deque[float] = deque(maxlen=PERIOD_INTERVALS)

    def reset(self) -> None:
        """Forget the source's intervals."""
        self._steps.clear()

    def limit_s(self) -> float:
        """Return the gap limit now, s (`gap_limit` with the period of the intervals noted)."""
        return gap_limit(self.max_gap_s, self.max_gap_periods, self.period_s())

    def period_s(self) -> float:
        """Return T, s: the median of the intervals noted (NaN before the first)."""
        steps = sorted(self._steps)
        return steps[len(steps) // 2] if steps else math.nan

    def long(self, gap: float) -> bool:
        """Note the interval gap (s); return True if it is longer than the gap limit."""
        over = gap > self.max_gap_s + GRID_TOLERANCE_S and gap > self.limit_s() + GRID_TOLERANCE_S
        self._steps.append(gap)
        return over


def check_window(
    t: Vector,
    start: float,
    end: float,
    period_s: float,
    frequency_hz: float,
    rule: WindowRule,
    excluded: str = '',
) -> WindowCheck:
    """
    Apply `rule` to the sorted stamps t (s) of a window [start, end).

    period_s: the source's sample period T (`nominal_period` of the record the window is part
    of); the window's expected samples are round((end - start) / T), 0 for a T that is not a
    finite positive number. `excluded` (e.g. '3 non-finite samples left out') is appended to an
    invalid reason.
    """
    t = np.asarray(t, dtype=float)
    expected = (
        int(round((end - start) / period_s))
        if math.isfinite(period_s) and period_s > 0.0
        else 0
    )
    n = int(t.shape[0])
    edges = np.concatenate(([start], t, [end])) if n else np.array([start, end])
    gap = float(np.max(np.diff(edges)))
    coverage = n / expected if expected > 0 else 0.0
    max_gap_s = rule.max_gap_periods / frequency_hz
    reason = ''
    if n < rule.min_samples:
        reason = f'{n} samples in the window, fewer than min_samples {rule.min_samples}'
    elif coverage < rule.min_coverage - 1e-12:
        reason = (
            f'{n} of {expected} samples in the window: coverage {coverage:.2f} below min_coverage '
            f'{rule.min_coverage:.2f}'
            + (f' (source period {period_s * 1e3:.1f} ms)' if expected else '')
        )
    elif gap > max_gap_s + GRID_TOLERANCE_S:
        reason = (
            f'{gap:.3f} s without a sample in the window, longer than max_gap_periods '
            f'{rule.max_gap_periods:g} / f = {max_gap_s:.3f} s'
        )
    if reason and excluded:
        reason += f' ({excluded})'
    return WindowCheck(
        valid=not reason,
        reason=reason,
        samples=n,
        expected_samples=expected,
        coverage=coverage,
        largest_gap_s=gap,
    )


def on_grid(t: np.ndarray, dt: float) -> bool:
    """Return True if the stamps are t_0 + j dt, j = 0, ..., n-1 (within GRID_TOLERANCE_S)."""
    t = np.asarray(t, dtype=float)
    steps = np.arange(t.shape[0]) * dt
    return bool(np.all(np.abs(t - t[0] - steps) <= GRID_TOLERANCE_S)) if t.shape[0] else True


def resample_on_grid(
    t: np.ndarray, dt: float, held: dict, interpolated: dict
) -> tuple[np.ndarray, dict]:
    """
    Return the record on the grid t_0 + j dt up to t[-1].

    The record: sorted stamps t and arrays of shape (n, ...).

    `held` arrays take the value of the last sample at or before each grid point (zero-order hold);
    `interpolated` arrays are interpolated linearly between the neighbouring samples. A record
    already on the grid comes back unchanged.
    """
    t = np.asarray(t, dtype=float)
    if on_grid(t, dt):
        return t, {**held, **interpolated}
    count = int(math.floor((t[-1] - t[0]) / dt + GRID_TOLERANCE_S / dt)) + 1
    grid = t[0] + np.arange(count) * dt
    last = np.searchsorted(t, grid + GRID_TOLERANCE_S, side='right') - 1
    out = {name: np.asarray(a)[last] for name, a in held.items()}
    for name, a in interpolated.items():
        a = np.asarray(a, dtype=float)
        flat = a.reshape(a.shape[0], -1)
        out[name] = np.column_stack(
            [np.interp(grid, t, flat[:, i]) for i in range(flat.shape[1])]
        ).reshape((count,) + a.shape[1:])
    return grid, out
