"""
Fault identification after an isolated fault (the paper, 4.3, omits its method; this is ours).

Model. With W = diag(w) the true health and u = u_c + u_aux the commanded thruster forces, the
thrust actually delivered is u_bar = lag(u) (first-order thruster lag of time constant T), and
(3), (8) give per sample

    v_k+1 = M^-1 (B(psi_k) W u_bar_k + d_k - tau_bar_k) = Phi_k w - c_k + M^-1 d_k,
    Phi_k = M^-1 B(psi_k) diag(u_bar_k)  (3 x 4),   c_k = M^-1 tau_bar_k,

with tau_bar the observer's input: tau_c passed through the same lag when the detector models it
(detector.py, "Thruster lag"; `lagged_tau_c`), else tau_c itself,

where v is the observer's implicit injection (observer.py: v_k+1 equals the mismatch of step k,
hence the one-sample shift) and u_bar_k the lag output averaged over the step (exact for a
zero-order-held u). The detector publishes xi_eq = LPF(v); the regressor is passed through the
same LPF (9) so both sides see the same filter, transients included:

    xi_eq_k+1 + LPF(c)_k = LPF(Phi)_k w + LPF(M^-1 d)_k.

Estimator. The complex DFT at the injection frequency f over whole periods of the injection
(Goertzel, goertzel.py) removes what is constant or slow in the window: a constant disturbance
d, the hold's steady thrust and the observer's steady offsets. In the frequency domain, with
Y = DFT(xi_eq + LPF(c)) and P_i = DFT(LPF(Phi)[:, i]) (3 complex values each, scaled by M to N):

    R = Y - sum_i P_i w_hat_i = sum_i P_i (w_i - w_hat_i).

The injection excites exactly the direction the hold's steady thrust cannot (the null space,
along which all four w would otherwise be confounded). As the paper assumes one new abrupt
fault per AFD phase, each single-thruster hypothesis i (w = w_hat + delta_i e_i) is fitted by
least squares, delta_i = Re(P_i^H R) / ||P_i||^2, and the hypothesis with the smallest residual
sum of squares wins: its thruster is the isolated one and w_hat_i + delta_i (clipped to
[0, 1]; at or below w_min reported as 0, a total failure) its new health. The four columns
B(psi) e_i are pairwise independent, so the hypotheses are distinguishable whenever the fault
response is above the noise.

Two thrusters: below consistent_fit the six two-thruster hypotheses are fitted too (2 real
unknowns, 6 real equations) with physical health values (in [-pair_margin, 1 + pair_margin]);
the best pair is taken when it explains consistent_fit (a small earlier fault that was never
detected), or min_fit when no single thruster does (a fault whose phase was missed or invalid,
then a new one); the reported thruster is the one that changed most.

Stationarity: the accepted hypothesis is fitted again on each half of the window (whole periods
each); healths that differ by more than max_drift mean the response changed inside the window (a
fault began, or a disturbance began or ended, during the injection) and the result is invalid
(the supervisor repeats the injection). Values and measurements: rov_fdd README, "Fault
identification".

Assumptions, and what happens when they fail:
- no disturbance varies at f during the window (the paper's assumption that a disturbance and
  a fault do not coincide): a disturbance constant or slow over the window is rejected by the
  DFT; one that is not shows up as a poor fit of the best hypothesis (fit < min_fit), and the
  result is reported invalid: W_hat is then not updated;
- one new fault per phase, or two (the fallback); more give a poor fit (same outcome as above);
- the thruster lag model (time constant T) is known; T = 0 models ideal thrusters;
- enough data: the record is taken from the samples' own stamps. Rows with a non-finite value
  are left out; the rest is put on the grid t_0 + j / rate_hz the LPF (9) and the thruster lag
  are discrete at (sampling.resample_on_grid: u and tau_c held, as the thrusters and the
  observer hold them between commands; psi and xi_eq interpolated linearly). A record already on
  the grid is used unchanged. The result is invalid when the DFT window fails the window rule
  (sampling.WindowRule: coverage, longest gap, minimum samples) or when the injection has a gap
  over the gap limit max(`max_gap_s`, `max_gap_periods` T) of the detector (sampling.gap_limit;
  the detector restarts its observer there, and a linear interpolation of the 0.5 Hz response
  over 0.1 s is already 1.2 % off: (2 pi f g)^2 / 8).
"""

from dataclasses import dataclass, field
import itertools
import math
from typing import Sequence

import numpy as np
from rov_fdd.goertzel import goertzel
from rov_fdd.sampling import (
    check_window,
    gap_limit,
    nominal_period,
    on_grid,
    resample_on_grid,
    WindowRule,
)
from rov_model.model import effectiveness_matrices, ModelParameters
import scipy.signal

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


@dataclass
class IdentificationResult:
    """Outcome of one identification: isolated thruster (1..4, or None) and the new diag(W_hat)."""

    valid: bool
    thruster: int | None
    w_hat: np.ndarray
    thrusters: tuple[int, ...] = ()
    delta: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    fit: np.ndarray = field(default_factory=lambda: np.full(4, math.nan))
    response_n: float = math.nan
    drift: float = math.nan
    reason: str = ''


def thrust_lag_average(u: np.ndarray, time_constant_s: float, dt: float) -> np.ndarray:
    """Mean over each step of a first-order lag driven by zero-order-held u (n, 4)."""
    u = np.asarray(u, dtype=float)
    if time_constant_s <= 0.0:
        return u.copy()
    alpha = math.exp(-dt / time_constant_s)
    beta = time_constant_s / dt * (1.0 - alpha)
    gain = 1.0 - alpha
    # the recursion on Python floats, column by column (numpy's per-row overhead would dominate)
    columns = u.reshape(u.shape[0], -1).T.tolist()
    out = []
    for col in columns:
        state = col[0]
        lagged = []
        for x in col:
            lagged.append(x + (state - x) * beta)
            state = alpha * state + gain * x
        out.append(lagged)
    return np.array(out).T.reshape(u.shape)


class FaultIdentifier:
    """Single-fault least squares on the DFT at f of xi_eq and of its regressor."""

    def __init__(
        self,
        params: ModelParameters,
        sos: np.ndarray,
        sample_rate_hz: float,
        frequency_hz: float,
        thruster_time_constant_s: float,
        skip_s: float,
        w_min: float,
        min_fit: float,
        min_response_n: float,
        *,
        rule: WindowRule,
        max_gap_s: float,
        max_gap_periods: float = 0.0,
        max_drift: float = math.inf,
        pair_margin: float = 0.05,
        consistent_fit: float | None = None,
        lagged_tau_c: bool = False,
    ) -> None:
        """
        Set the identification thresholds (see the module docstring).

        max_drift = inf (no stationarity check), pair_margin = 0.05 and consistent_fit = min_fit
        (the keyword defaults) are the behaviour before they were parameters;
        rov_fdd.config.build_identifier passes fdd.yaml's values. max_gap_periods: the gap
        limit in periods of the record's source as the detector's (sampling.gap_limit; 0:
        max_gap_s alone). lagged_tau_c: the detector's
        observer takes tau_c through the lag.
        """
        if not (sample_rate_hz > 0.0 and 0.0 < frequency_hz < sample_rate_hz / 2.0):
            raise ValueError('identification: need 0 < f < fs/2')
        if not (thruster_time_constant_s >= 0.0 and skip_s >= 0.0):
            raise ValueError('identification: thruster time constant and skip must be >= 0')
        if not (0.0 < w_min < 1.0 and 0.0 < min_fit <= 1.0 and min_response_n >= 0.0):
            raise ValueError(
                'identification: need 0 < w_min < 1, 0 < min_fit <= 1, min_response_n >= 0'
            )
        if not (math.isfinite(max_gap_s) and max_gap_s > 0.0):
            raise ValueError(f'identification: max_gap_s must be > 0, got {max_gap_s}')
        if not (max_drift > 0.0 and pair_margin >= 0.0):
            raise ValueError(
                f'identification: need max_drift > 0 and pair_margin >= 0, got {max_drift}, '
                f'{pair_margin}'
            )
        consistent_fit = min_fit if consistent_fit is None else consistent_fit
        if not min_fit <= consistent_fit <= 1.0:
            raise ValueError(
                f'identification: need min_fit <= consistent_fit <= 1, got {consistent_fit}'
            )
        self.consistent_fit = float(consistent_fit)
        self.lagged_tau_c = bool(lagged_tau_c)
        self.max_drift = float(max_drift)
        self.pair_margin = float(pair_margin)
        self.sample_rate_hz = float(sample_rate_hz)
        self.rule = rule
        self.max_gap_s = float(max_gap_s)
        self.max_gap_periods = float(max_gap_periods)
        self.params = params
        self.sos = np.asarray(sos, dtype=float)
        self.dt = 1.0 / sample_rate_hz
        self.frequency_hz = float(frequency_hz)
        self.time_constant_s = float(thruster_time_constant_s)
        self.skip_s = float(skip_s)
        self.w_min = float(w_min)
        self.min_fit = float(min_fit)
        self.min_response_n = float(min_response_n)
        self._m = np.array([params.p1, params.p1, params.p6])

    def regressor(self, psi: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Phi_k = M^-1 B(psi_k) diag(u_bar_k), shape (n, 3, 4)."""
        u_bar = thrust_lag_average(u, self.time_constant_s, self.dt)
        b = effectiveness_matrices(psi, self.params)
        return b * u_bar[:, None, :] / self._m[None, :, None]

    def identify(
        self,
        t: np.ndarray,
        psi: np.ndarray,
        u: np.ndarray,
        tau_c: np.ndarray,
        xi_eq: np.ndarray,
        w_hat: Vector,
        window_start_s: float,
        window_end_s: float,
    ) -> IdentificationResult:
        """
        Identify the thruster health from the samples of an AFD phase.

        Identify from samples t (n), psi (n), u (n, 4), tau_c (n, 3), xi_eq (n, 3) recorded in time
        order from before the injection (the pre-roll lets the regressor's filter settle) to its
        end.

        The DFT uses the samples with window_start_s + skip_s <= t < window_end_s, cut to whole
        periods of f.
        """
        w_hat = np.asarray(w_hat, dtype=float)
        t = np.asarray(t, dtype=float)
        arrays = {
            'psi': np.asarray(psi, dtype=float),
            'u': np.asarray(u, dtype=float),
            'tau_c': np.asarray(tau_c, dtype=float),
            'xi_eq': np.asarray(xi_eq, dtype=float),
        }

        def invalid(reason: str) -> IdentificationResult:
            return IdentificationResult(
                valid=False, thruster=None, w_hat=w_hat.copy(), reason=reason
            )

        if w_hat.shape != (4,) or not np.all(np.isfinite(w_hat)):
            return invalid('w_hat is not 4 finite values')
        samples = self._samples(t, arrays, window_start_s, window_end_s)
        if isinstance(samples, str):
            return invalid(samples)
        t, arrays = samples
        window = self._dft_window(t, window_start_s, window_end_s)
        if isinstance(window, str):
            return invalid(window)
        start, stop, length, periods = window
        y, reg = self._filtered(arrays, t.shape[0], start, stop)
        y_f, p_f = self._dft(y, reg, 0, length, periods)
        r = y_f - p_f @ w_hat
        r_norm2 = float(np.real(np.vdot(r, r)))
        scale = 2.0 / length
        response = math.sqrt(r_norm2) * scale
        delta, fit = self._single_fits(p_f, r, r_norm2)
        best = int(np.argmax(fit))
        result = IdentificationResult(
            valid=True,
            thruster=best + 1,
            w_hat=w_hat.copy(),
            delta=delta,
            fit=fit,
            response_n=response,
        )
        if response < self.min_response_n:
            result.valid, result.thruster = False, None
            result.reason = (
                f'fault response at f ({response:.1f} N) below min_response_n '
                f'({self.min_response_n:.1f} N): nothing to identify'
            )
            return result
        hypothesis = self._hypothesis(result, p_f, r, r_norm2, w_hat)
        if hypothesis is None:
            return result
        changed, w_new = hypothesis
        return self._checked_and_applied(result, y, reg, length, periods, w_hat, changed, w_new)

    def _samples(
        self, t: np.ndarray, arrays: dict, window_start_s: float, window_end_s: float
    ) -> tuple[np.ndarray, dict] | str:
        """
        Return the record's usable samples (t, arrays) on the grid of dt, or why there are none.

        Non-finite samples are left out; the window must hold enough of them (check_window)
        and no gap over max_gap_s; samples off the grid are resampled onto it.
        """
        n = t.shape[0]
        shapes = {'psi': (n,), 'u': (n, 4), 'tau_c': (n, 3), 'xi_eq': (n, 3)}
        for name, a in arrays.items():
            if a.shape != shapes[name]:
                return f'{name} has shape {a.shape}, expected {shapes[name]}'
        if n < 3:
            return 'fewer than 3 samples'
        finite = np.isfinite(t) & np.isfinite(arrays['psi'])
        for name in ('u', 'tau_c', 'xi_eq'):
            finite &= np.all(np.isfinite(arrays[name]), axis=1)
        left_out = int(n - np.count_nonzero(finite))
        if left_out:
            t = t[finite]
            arrays = {name: a[finite] for name, a in arrays.items()}
            n = t.shape[0]
        if n < 3:
            return f'fewer than 3 finite samples ({left_out} non-finite left out)'
        if np.any(np.diff(t) <= 0.0):
            return 'identification record stamps are not increasing'
        half = 0.5 * self.dt
        excluded = f'{left_out} non-finite samples left out' if left_out else ''
        if window_end_s - (window_start_s + self.skip_s) < 1.0 / self.frequency_hz - half:
            return 'identification window shorter than one period of f'
        in_dft = t[(t >= window_start_s + self.skip_s - half) & (t < window_end_s - half)]
        period = nominal_period(t)
        check = check_window(
            in_dft,
            window_start_s + self.skip_s,
            window_end_s,
            period,
            self.frequency_hz,
            self.rule,
            excluded,
        )
        if not check.valid:
            return f'identification window: {check.reason}'
        injection = t[(t >= window_start_s - half) & (t < window_end_s - half)]
        gap = float(np.max(np.diff(np.concatenate(([window_start_s], injection, [window_end_s])))))
        limit = gap_limit(self.max_gap_s, self.max_gap_periods, period)
        if gap > limit + 1e-9:
            return (
                f'{gap:.3f} s without a sample during the injection, longer than the gap limit '
                f'{limit:g} s' + (f' ({excluded})' if excluded else '')
            )
        if not on_grid(t, self.dt):
            t, arrays = resample_on_grid(
                t,
                self.dt,
                held={'u': arrays['u'], 'tau_c': arrays['tau_c']},
                interpolated={'psi': np.unwrap(arrays['psi']), 'xi_eq': arrays['xi_eq']},
            )
        return t, arrays

    def _dft_window(
        self, t: np.ndarray, window_start_s: float, window_end_s: float
    ) -> tuple[int, int, int, int] | str:
        """Return (start, stop, length, periods) of the DFT's whole periods, or why not."""
        n = t.shape[0]
        period_samples = 1.0 / (self.frequency_hz * self.dt)
        start = int(np.searchsorted(t, window_start_s + self.skip_s - 0.5 * self.dt))
        stop = int(np.searchsorted(t, window_end_s - 0.5 * self.dt))
        stop = min(stop, n - 1)
        periods = int(math.floor((stop - start) / period_samples + 1e-9))
        if start < 1 or periods < 1:
            return 'identification window shorter than one period of f, or no pre-roll'
        length = int(round(periods * period_samples))
        stop = start + length
        return start, stop, length, periods

    def _filtered(
        self, arrays: dict, n: int, start: int, stop: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return y and the regressor [Phi, M^-1 tau_c] through the LPF, over [start, stop)."""
        phi = self.regressor(arrays['psi'], arrays['u']).reshape(n, 12)
        tau = arrays['tau_c']
        if self.lagged_tau_c:
            tau = thrust_lag_average(tau, self.time_constant_s, self.dt)
        c = tau / self._m
        raw = np.hstack([phi, c])
        zi = scipy.signal.sosfilt_zi(self.sos)[:, :, None] * raw[0][None, None, :]
        filtered, _ = scipy.signal.sosfilt(self.sos, raw, axis=0, zi=zi)
        # xi_eq at k+1 answers the regressor at k (one-sample shift of the implicit SMO)
        reg = filtered[start - 1:stop - 1]
        y = arrays['xi_eq'][start:stop] + reg[:, 12:]
        return y, reg

    def _hypothesis(self, result, p_f, r, r_norm2, w_hat):
        """
        Return (thrusters changed, their new health) that explains the response, else None.

        One thruster if its fit reaches min_fit (and, below consistent_fit, no pair explains
        more); else a pair; None (``result`` made invalid, with the reason) if neither does.
        """
        fit, delta = result.fit, result.delta
        best = int(np.argmax(fit))
        pair = self._best_pair(p_f, r, r_norm2, w_hat) if fit[best] < self.consistent_fit else None
        if pair is not None and (pair[1] >= self.consistent_fit or fit[best] < self.min_fit):
            changed, pair_fit, w_new = pair
            result.reason = (
                f'no single thruster explains the response (best {fit[best]:.2f}); thrusters '
                f'{changed[0] + 1} and {changed[1] + 1} together explain {pair_fit:.2f}'
            )
            return changed, w_new
        if fit[best] >= self.min_fit:
            return (best,), w_hat[[best]] + delta[[best]]
        result.valid, result.thruster = False, None
        result.reason = (
            f'best single-fault hypothesis (thruster {best + 1}) explains only '
            f'{fit[best]:.2f} '
            f'of the response, no pair explains {self.min_fit:.2f} with physical health '
            'values: '
            f'disturbance or several faults'
        )
        return None

    def _checked_and_applied(self, result, y, reg, length, periods, w_hat, changed, w_new):
        """Check that the response held over the window (max_drift); then set the new W_hat."""
        drift = result.drift = self._drift(y, reg, length, periods, w_hat, changed)
        if drift > self.max_drift:
            result.valid, result.thruster = False, None
            result.reason = (
                f'the response changed within the window (health of thruster(s) '
                f'{", ".join(str(i + 1) for i in changed)} differs by {drift:.3f} between its '
                'halves, '
                f'more than max_drift {self.max_drift:g}): a fault or a disturbance began or '
                'ended '
                f'during the injection'
            )
            return result
        result.thrusters = tuple(i + 1 for i in changed)
        for i, w_i in zip(changed, w_new):
            result.w_hat[i] = self.health(float(w_i))
        result.thruster = max(changed, key=lambda i: abs(result.w_hat[i] - w_hat[i])) + 1
        return result

    def health(self, estimate: float) -> float:
        """
        Return the reported health of an estimate.

        Clipped to [0, 1], and 0 (total failure) at or below w_min.
        """
        return 0.0 if estimate <= self.w_min else min(1.0, estimate)

    def _dft(
        self, y: np.ndarray, reg: np.ndarray, start: int, length: int, periods: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """
        Return (Y, P) of the module docstring in N.

        Over samples [start, start + length) holding `periods` periods.
        """
        y_f = goertzel(y[start:start + length], periods) * self._m
        p_f = goertzel(reg[start:start + length, :12], periods).reshape(3, 4) * self._m[:, None]
        return y_f, p_f

    @staticmethod
    def _single_fits(
        p_f: np.ndarray, r: np.ndarray, r_norm2: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Per thruster i: delta_i = Re(P_i^H R) / ||P_i||^2 and the share of ||R||^2 explained."""
        delta = np.zeros(4)
        fit = np.zeros(4)
        for i in range(4):
            col = p_f[:, i]
            den = float(np.real(np.vdot(col, col)))
            delta[i] = float(np.real(np.vdot(col, r))) / den if den > 0.0 else 0.0
            res = r - col * delta[i]
            fit[i] = 1.0 - float(np.real(np.vdot(res, res))) / r_norm2 if r_norm2 > 0.0 else 0.0
        return delta, fit

    def _drift(
        self,
        y: np.ndarray,
        reg: np.ndarray,
        length: int,
        periods: int,
        w_hat: np.ndarray,
        changed: tuple[int, ...],
    ) -> float:
        """
        Max |w_first - w_second| of the changed thrusters, fitted on each half of the window alone.

        One abrupt fault before the window (the paper's setting) gives the same health on both
        halves up to noise; a fault that began, or a disturbance that began or ended, inside the
        window does not. 0 when the window is too short to split into whole periods.
        """
        half_periods = periods // 2
        if half_periods < 1:
            return 0.0
        half = int(round(length * half_periods / periods))
        fitted = []
        for start in (0, length - half):
            y_f, p_f = self._dft(y, reg, start, half, half_periods)
            r = y_f - p_f @ w_hat
            a = np.vstack(
                [
                    np.column_stack([p_f[:, i] for i in changed]).real,
                    np.column_stack([p_f[:, i] for i in changed]).imag,
                ]
            )
            b = np.concatenate([r.real, r.imag])
            x, *_ = np.linalg.lstsq(a, b, rcond=None)
            fitted.append(x)
        return float(np.max(np.abs(fitted[0] - fitted[1])))

    def _best_pair(
        self, p_f: np.ndarray, r: np.ndarray, r_norm2: float, w_hat: np.ndarray
    ) -> tuple[tuple[int, ...], float, np.ndarray] | None:
        """
        Return the best two-thruster hypothesis ((i, j), fit, (w_i, w_j)), or None.

        The hypothesis must meet min_fit with physical w.
        """
        b = np.concatenate([r.real, r.imag])
        best = None
        for i, j in itertools.combinations(range(4), 2):
            a = np.column_stack([np.concatenate([p_f[:, k].real, p_f[:, k].imag]) for k in (i, j)])
            x, *_ = np.linalg.lstsq(a, b, rcond=None)
            fit = 1.0 - float(np.sum((a @ x - b) ** 2)) / r_norm2
            w_pair = w_hat[[i, j]] + x
            physical = bool(
                np.all((w_pair >= -self.pair_margin) & (w_pair <= 1.0 + self.pair_margin))
            )
            if physical and fit >= self.min_fit and (best is None or fit > best[1]):
                best = ((i, j), fit, w_pair)
        return best
