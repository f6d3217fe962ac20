"""Fault identification after an isolated fault (the paper, 4.3, omits its method; this is ours).

Model. With W = diag(w) the true health and u = u_c + u_aux the commanded thruster forces, the
thrust actually delivered is u_bar = lag(u) (first-order thruster lag of time constant T), and
(3), (8) give per sample

    v_k+1 = M^-1 (B(psi_k) W u_bar_k + d_k - tau_c_k) = Phi_k w - c_k + M^-1 d_k,
    Phi_k = M^-1 B(psi_k) diag(u_bar_k)  (3 x 4),   c_k = M^-1 tau_c_k,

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
[w_min, 1]) its new health. The four columns B(psi) e_i are pairwise independent, so the
hypotheses are distinguishable whenever the fault response is above the noise.

Fallback: when no single thruster explains the response (a fault whose phase was missed or
invalid, then a new one), the six two-thruster hypotheses are fitted (2 real unknowns, 6 real
equations); the best is accepted only if it explains min_fit of the response with physical
health values (in [w_min - 0.05, 1.05]); the reported thruster is the one that changed most.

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
  longer than `max_gap_s` (the detector restarts its observer there, and a linear interpolation
  of the 0.5 Hz response over 0.1 s is already 1.2 % off: (2 pi f g)^2 / 8).
"""
import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from rov_fdd.goertzel import goertzel
from rov_fdd.sampling import WindowRule, check_window, on_grid, resample_on_grid
from rov_model.model import ModelParameters, effectiveness_matrices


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
    reason: str = ''


def thrust_lag_average(u: np.ndarray, time_constant_s: float, dt: float) -> np.ndarray:
    """Mean over each step of a first-order lag driven by zero-order-held u (n, 4), from steady state."""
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
    """Single-fault least squares on the DFT at f of xi_eq and of its regressor (module docstring)."""

    def __init__(self, params: ModelParameters, sos: np.ndarray, sample_rate_hz: float, frequency_hz: float,
                 thruster_time_constant_s: float, skip_s: float, w_min: float, min_fit: float,
                 min_response_n: float, *, rule: WindowRule, max_gap_s: float) -> None:
        if not (sample_rate_hz > 0.0 and 0.0 < frequency_hz < sample_rate_hz / 2.0):
            raise ValueError("identification: need 0 < f < fs/2")
        if not (thruster_time_constant_s >= 0.0 and skip_s >= 0.0):
            raise ValueError("identification: thruster time constant and skip must be >= 0")
        if not (0.0 < w_min < 1.0 and 0.0 < min_fit <= 1.0 and min_response_n >= 0.0):
            raise ValueError("identification: need 0 < w_min < 1, 0 < min_fit <= 1, min_response_n >= 0")
        if not (math.isfinite(max_gap_s) and max_gap_s > 0.0):
            raise ValueError(f"identification: max_gap_s must be > 0, got {max_gap_s}")
        self.sample_rate_hz = float(sample_rate_hz)
        self.rule = rule
        self.max_gap_s = float(max_gap_s)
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

    def identify(self, t: np.ndarray, psi: np.ndarray, u: np.ndarray, tau_c: np.ndarray, xi_eq: np.ndarray,
                 w_hat, window_start_s: float, window_end_s: float) -> IdentificationResult:
        """Identify from samples t (n), psi (n), u (n, 4), tau_c (n, 3), xi_eq (n, 3) recorded in time order
        from before the injection (the pre-roll lets the regressor's filter settle) to its end.

        The DFT uses the samples with window_start_s + skip_s <= t < window_end_s, cut to whole periods of f.
        """
        w_hat = np.asarray(w_hat, dtype=float)
        t = np.asarray(t, dtype=float)
        arrays = {'psi': np.asarray(psi, dtype=float), 'u': np.asarray(u, dtype=float),
                  'tau_c': np.asarray(tau_c, dtype=float), 'xi_eq': np.asarray(xi_eq, dtype=float)}
        n = t.shape[0]
        shapes = {'psi': (n,), 'u': (n, 4), 'tau_c': (n, 3), 'xi_eq': (n, 3)}

        def invalid(reason: str) -> IdentificationResult:
            return IdentificationResult(valid=False, thruster=None, w_hat=w_hat.copy(), reason=reason)

        if w_hat.shape != (4,) or not np.all(np.isfinite(w_hat)):
            return invalid('w_hat is not 4 finite values')
        for name, a in arrays.items():
            if a.shape != shapes[name]:
                return invalid(f'{name} has shape {a.shape}, expected {shapes[name]}')
        if n < 3:
            return invalid('fewer than 3 samples')
        finite = np.isfinite(t) & np.isfinite(arrays['psi'])
        for name in ('u', 'tau_c', 'xi_eq'):
            finite &= np.all(np.isfinite(arrays[name]), axis=1)
        left_out = int(n - np.count_nonzero(finite))
        if left_out:
            t = t[finite]
            arrays = {name: a[finite] for name, a in arrays.items()}
            n = t.shape[0]
        if n < 3:
            return invalid(f'fewer than 3 finite samples ({left_out} non-finite left out)')
        if np.any(np.diff(t) <= 0.0):
            return invalid('identification record stamps are not increasing')
        half = 0.5 * self.dt
        excluded = f'{left_out} non-finite samples left out' if left_out else ''
        if window_end_s - (window_start_s + self.skip_s) < 1.0 / self.frequency_hz - half:
            return invalid('identification window shorter than one period of f')
        in_dft = t[(t >= window_start_s + self.skip_s - half) & (t < window_end_s - half)]
        check = check_window(in_dft, window_start_s + self.skip_s, window_end_s, self.sample_rate_hz,
                             self.frequency_hz, self.rule, excluded)
        if not check.valid:
            return invalid(f'identification window: {check.reason}')
        injection = t[(t >= window_start_s - half) & (t < window_end_s - half)]
        gap = float(np.max(np.diff(np.concatenate(([window_start_s], injection, [window_end_s])))))
        if gap > self.max_gap_s + 1e-9:
            return invalid(f'{gap:.3f} s without a sample during the injection, longer than max_gap_s '
                           f'{self.max_gap_s:g} s' + (f' ({excluded})' if excluded else ''))
        if not on_grid(t, self.dt):
            t, arrays = resample_on_grid(t, self.dt, held={'u': arrays['u'], 'tau_c': arrays['tau_c']},
                                         interpolated={'psi': np.unwrap(arrays['psi']), 'xi_eq': arrays['xi_eq']})
            n = t.shape[0]
        period_samples = 1.0 / (self.frequency_hz * self.dt)
        start = int(np.searchsorted(t, window_start_s + self.skip_s - 0.5 * self.dt))
        stop = int(np.searchsorted(t, window_end_s - 0.5 * self.dt))
        stop = min(stop, n - 1)
        periods = int(math.floor((stop - start) / period_samples + 1e-9))
        if start < 1 or periods < 1:
            return invalid('identification window shorter than one period of f, or no pre-roll')
        length = int(round(periods * period_samples))
        stop = start + length

        phi = self.regressor(arrays['psi'], arrays['u']).reshape(n, 12)
        c = arrays['tau_c'] / self._m
        raw = np.hstack([phi, c])
        zi = scipy.signal.sosfilt_zi(self.sos)[:, :, None] * raw[0][None, None, :]
        filtered, _ = scipy.signal.sosfilt(self.sos, raw, axis=0, zi=zi)
        # xi_eq at k+1 answers the regressor at k (one-sample shift of the implicit SMO)
        reg = filtered[start - 1:stop - 1]
        y = arrays['xi_eq'][start:stop] + reg[:, 12:]
        bins = periods
        y_f = goertzel(y, bins) * self._m
        p_f = goertzel(reg[:, :12], bins).reshape(3, 4) * self._m[:, None]
        r = y_f - p_f @ w_hat
        r_norm2 = float(np.real(np.vdot(r, r)))
        scale = 2.0 / length
        response = math.sqrt(r_norm2) * scale
        delta = np.zeros(4)
        fit = np.zeros(4)
        rss = np.zeros(4)
        for i in range(4):
            col = p_f[:, i]
            den = float(np.real(np.vdot(col, col)))
            delta[i] = float(np.real(np.vdot(col, r))) / den if den > 0.0 else 0.0
            res = r - col * delta[i]
            rss[i] = float(np.real(np.vdot(res, res)))
            fit[i] = 1.0 - rss[i] / r_norm2 if r_norm2 > 0.0 else 0.0
        best = int(np.argmin(rss))
        result = IdentificationResult(valid=True, thruster=best + 1, w_hat=w_hat.copy(), delta=delta, fit=fit,
                                      response_n=response)
        if response < self.min_response_n:
            result.valid, result.thruster = False, None
            result.reason = (f'fault response at f ({response:.1f} N) below min_response_n '
                             f'({self.min_response_n:.1f} N): nothing to identify')
            return result
        if fit[best] >= self.min_fit:
            result.thrusters = (best + 1,)
            result.w_hat[best] = min(1.0, max(self.w_min, w_hat[best] + delta[best]))
            return result
        pair = self._best_pair(p_f, r, r_norm2, w_hat)
        if pair is not None:
            (i, j), pair_fit, w_pair = pair
            result.thrusters = (i + 1, j + 1)
            result.thruster = (i if abs(w_pair[0] - w_hat[i]) >= abs(w_pair[1] - w_hat[j]) else j) + 1
            result.w_hat[i] = min(1.0, max(self.w_min, w_pair[0]))
            result.w_hat[j] = min(1.0, max(self.w_min, w_pair[1]))
            result.reason = (f'no single thruster explains the response (best {fit[best]:.2f}); thrusters '
                             f'{i + 1} and {j + 1} together explain {pair_fit:.2f}')
            return result
        result.valid, result.thruster = False, None
        result.reason = (f'best single-fault hypothesis (thruster {best + 1}) explains only {fit[best]:.2f} of '
                         f'the response, no pair explains {self.min_fit:.2f} with physical health values: '
                         f'disturbance or several faults')
        return result

    def _best_pair(self, p_f: np.ndarray, r: np.ndarray, r_norm2: float, w_hat: np.ndarray):
        """The best two-thruster hypothesis ((i, j), fit, (w_i, w_j)) meeting min_fit with physical w, or None."""
        b = np.concatenate([r.real, r.imag])
        best = None
        for i, j in itertools.combinations(range(4), 2):
            a = np.column_stack([np.concatenate([p_f[:, k].real, p_f[:, k].imag]) for k in (i, j)])
            x, *_ = np.linalg.lstsq(a, b, rcond=None)
            fit = 1.0 - float(np.sum((a @ x - b) ** 2)) / r_norm2
            w_pair = w_hat[[i, j]] + x
            physical = bool(np.all((w_pair >= self.w_min - 0.05) & (w_pair <= 1.05)))
            if physical and fit >= self.min_fit and (best is None or fit > best[1]):
                best = ((i, j), fit, w_pair)
        return best
