"""
A sequential (CUSUM) detection test beside (10), matched to each thruster's fault signature.

A loss of effectiveness on thruster i (w_i < w_hat_i) changes the wrench by
-(w_hat_i - w_i) B(psi) e_i u_i (3), so the residual Xi xi_eq ~ tau - tau_c of (8)-(10) moves
along the signature g_i = LPF(B_alpha e_i u_i) (body frame; u through the thruster lag and the
LPF (9), as the residual is). Per sample, with e the residual after the nuisance below:

    z_i = -<e, g_i> / ||g_i||                               (N; theta ||g_i|| for a loss theta)
    C_i = max(0, C_i + h (z_i - kappa ||g_i|| - c0))          (N s; CUSUM, h the sample time)
    alarm when max_i C_i > threshold

No C_i grows unless the single-thruster hypothesis that explains most of e (the largest z_i^2,
the GLR's best) is a loss, z_i > 0: a W_hat that underestimates thruster j (identified 0.695
for a true 0.754) leaves e along +g_j, which projects as a loss on the others (campaign seed 11
run 12: two phases then named healthy thrusters 3 and 4), and a force along -g_j is no loss.

kappa (1) is half the smallest loss the test is built for, c0 (N) a floor for the noise of z_i:
a loss theta > kappa + c0 / ||g_i|| makes C_i grow at (theta - kappa) ||g_i|| - c0.

Nuisance (model error). A plant that differs from the model (mass, damping, common thruster gain,
thruster angle and arms) makes a residual that is, to first order, a diagonal scaling of tau_c in
the body frame: the common gain and the damping scale tau_c (which balances the drag), the angle
scales the surge and sway components differently, the arms the yaw moment. So per body axis a:
r_a ~ D_a n_a + c_a, n = LPF(B_alpha W_hat u) (tau_c in the body frame) and c a bias (the
current estimate's error), fitted by exponentially weighted least squares with time constant
`nuisance_s`, |D_a| <= `nuisance_max` and a ridge, D_a = cov(r_a, n_a) / (var(n_a) + s^2) with
s = `nuisance_spread_n`; only while the vehicle is not held (a hold's braking is another regime)
and no thruster is near its limit (see Saturation).
A fault is a change within seconds, the nuisance is learnt over `nuisance_s`, so e keeps it.

Saturation: while thruster i's command is beyond `saturation_fraction` of its limit, C_i does
not grow (a gain error makes the plant saturate at another command than the model: the residual
then moves along b_i as for a loss on i; measured: C_3, C_4 up to 960 N s on a model-error run with
thrusters 3 and 4 at their limit for 17 s, C_1, C_2 at 0), and the nuisance is not fitted.

Phases (inputs `hold` and `injecting`, the supervisor's command in force): at the end of an
injection every C_i restarts at 0 (u_aux (11) leaks through the fault being diagnosed: that is
not a new fault), and at a release (the phase has just decided what the residual was). A residual
taken as a baseline at the release was tried and dropped: the 1 s identify hold leaves the LPF's
0.5 Hz response to the injection in it (up to 120 N m), which then looked like a new fault.
Invalid input resets the test; no alarm for `warmup_s` after the first valid sample.

Odometry rate. The lag and the LPF run on the FDD's grid dt = 1 / fdd.rate_hz, as the detector's
(detector.py "Real timing"): a sample m > 1 grid periods after the last (a 25 Hz source: m = 8)
first steps them through the m - 1 grid samples between, with the last u held (the thrusters kept
it), so g_i is filtered as the residual is. The CUSUM then adds h = m dt, the time the sample
stands for, and the nuisance forgets over m dt: C_i grows at the same rate in N s at any rate.
"""

import math
from typing import Sequence

import numpy as np
from rov_fdd.lowpass import SosFilter
from rov_fdd.thruster_lag import ThrusterLag

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


class SequentialTest:
    """CUSUM of the module docstring. `step(...)` once per residual sample, in time order."""

    def __init__(
        self,
        b_alpha: np.ndarray,
        lowpass: SosFilter,
        dt: float,
        *,
        kappa: float,
        floor_n: float,
        threshold_ns: float,
        nuisance_s: float,
        nuisance_max: float,
        nuisance_spread_n: float,
        saturation_fraction: float,
        limits: tuple[Vector, Vector],
        warmup_s: float,
        thruster_time_constant_s: float,
    ) -> None:
        """b_alpha: B_alpha of (3) (3 x 4); limits: (lower, upper) thrust per thruster, N."""
        b_alpha = np.asarray(b_alpha, dtype=float)
        if b_alpha.shape != (3, 4) or lowpass.channels != 4:
            raise ValueError('sequential test: B_alpha must be 3 x 4 and the LPF 4 channels')
        for name, value in (
            ('dt', dt),
            ('kappa', kappa),
            ('threshold_ns', threshold_ns),
            ('nuisance_s', nuisance_s),
            ('nuisance_max', nuisance_max),
            ('nuisance_spread_n', nuisance_spread_n),
        ):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'sequential test: {name} must be > 0, got {value}')
        if not (math.isfinite(floor_n) and floor_n >= 0.0 and warmup_s >= 0.0):
            raise ValueError('sequential test: floor_n and warmup_s must be >= 0')
        if not (0.0 < saturation_fraction <= 1.0):
            raise ValueError(
                'sequential test: saturation_fraction must be in (0, 1], got '
                f'{saturation_fraction}'
            )
        if not (math.isfinite(thruster_time_constant_s) and thruster_time_constant_s >= 0.0):
            raise ValueError('sequential test: thruster_time_constant_s must be >= 0')
        self.columns = [tuple(float(v) for v in b_alpha[:, i]) for i in range(4)]
        self.lowpass = lowpass
        self.dt = float(dt)
        self.kappa, self.floor_n = float(kappa), float(floor_n)
        self.threshold_ns = float(threshold_ns)
        self.forget = math.exp(-self.dt / float(nuisance_s))
        self.nuisance_max = float(nuisance_max)
        self.spread2 = float(nuisance_spread_n) ** 2
        lower, upper = (np.asarray(v, dtype=float) for v in limits)
        self.saturation = (
            tuple(float(v) for v in saturation_fraction * lower),
            tuple(float(v) for v in saturation_fraction * upper),
        )
        self.warmup_s = float(warmup_s)
        self._lag = ThrusterLag(self.dt, float(thruster_time_constant_s))
        self.reset()

    def reset(self) -> None:
        """Forget everything: filters, nuisance, CUSUM, warm-up."""
        self.lowpass.reset()
        self._lag.reset()
        # exponentially weighted sums per body axis: 1, n, n^2, r, r n
        self._sums = [[1e-9, 0.0, 1e-9, 0.0, 0.0] for _ in range(3)]
        self._nuisance = [(0.0, 0.0)] * 3  # (D_a, c_a)
        self.cusum = [0.0] * 4
        self._armed_at: float | None = None
        self._last: tuple[float, list[float]] | None = None  # (t, u) of the last sample
        self._held = False
        self._injecting = False
        self.statistic = 0.0
        self.residual = [0.0, 0.0, 0.0]
        self.z = [0.0] * 4

    def step(
        self,
        t: float,
        residual: Vector,
        psi: float,
        u: Vector,
        w_hat: Vector,
        hold: bool = False,
        injecting: bool = False,
        valid: bool = True,
    ) -> bool:
        """
        One sample: Xi xi_eq (world, N, N, N m), heading psi (rad), thrust u (4, N), W_hat (4).

        hold / injecting: the supervisor's command in force (reference held, u_aux on). Return
        whether the test alarms (max_i C_i > threshold_ns, after the warm-up).
        """
        values = [*residual, psi, *u, *w_hat]
        if not (valid and len(values) == 12 and all(math.isfinite(float(v)) for v in values)):
            self.reset()
            return False
        if self._armed_at is None:
            self._armed_at = float(t) + self.warmup_s
        periods = self._bridge(float(t), [float(v) for v in u])
        released = self._held and not hold
        if (self._injecting and not injecting) or released:
            self.cusum = [0.0] * 4
        self._held, self._injecting = bool(hold), bool(injecting)
        ub = self.lowpass.step(self._lag.step([float(v) for v in u]))
        c, s = math.cos(psi), math.sin(psi)
        rb = (c * residual[0] + s * residual[1], -s * residual[0] + c * residual[1], residual[2])
        g = [[col[a] * ub[i] for a in range(3)] for i, col in enumerate(self.columns)]
        n = [sum(float(w_hat[i]) * g[i][a] for i in range(4)) for a in range(3)]
        e = [rb[a] - self._nuisance[a][0] * n[a] - self._nuisance[a][1] for a in range(3)]
        self.residual = e  # body frame, after the nuisance (for a trace)
        lo, hi = self.saturation
        limited = [v <= a or v >= b for v, a, b in zip(u, lo, hi)]
        if not hold and not any(limited):
            self._learn(rb, n, periods)
        h, kappa, floor = periods * self.dt, self.kappa, self.floor_n
        norms = [math.sqrt(gi[0] * gi[0] + gi[1] * gi[1] + gi[2] * gi[2]) for gi in g]
        z = [
            -(e[0] * gi[0] + e[1] * gi[1] + e[2] * gi[2]) / ni if ni > 0.0 else 0.0
            for gi, ni in zip(g, norms)
        ]
        self.z = z  # N; the projections of this sample (for a trace and the calibration)
        # the single-thruster hypothesis that explains most of e (largest z_i^2) must be a loss
        loss = max(z, key=abs) > 0.0
        for i in range(4):
            if norms[i] <= 0.0:
                continue
            step = z[i] - kappa * norms[i] - floor
            if (limited[i] or not loss) and step > 0.0:
                step = 0.0
            self.cusum[i] = max(0.0, self.cusum[i] + h * step)
        self.statistic = max(self.cusum)
        return t >= self._armed_at and self.statistic > self.threshold_ns

    def _bridge(self, t: float, u: list[float]) -> int:
        """
        Step the lag and the LPF through the grid samples since the last sample, u held.

        Return the grid periods m this sample stands for (1 at fdd.rate_hz; rounded, as the
        detector's bridge; at least 1).
        """
        last, self._last = self._last, (t, u)
        if last is None:
            return 1
        periods = max(1, int(round((t - last[0]) / self.dt)))
        for _ in range(periods - 1):
            self.lowpass.step(self._lag.step(last[1]))
        return periods

    def _learn(self, rb: tuple[float, float, float], n: list[float], periods: int) -> None:
        """Update the nuisance r_a ~ D_a n_a + c_a (exponentially weighted least squares)."""
        lam, dmax, v0 = self.forget**periods, self.nuisance_max, self.spread2
        out = []
        for a in range(3):
            s = self._sums[a]
            na, ra = n[a], rb[a]
            s[0] = lam * s[0] + 1.0
            s[1] = lam * s[1] + na
            s[2] = lam * s[2] + na * na
            s[3] = lam * s[3] + ra
            s[4] = lam * s[4] + ra * na
            # ridge: D_a = cov(r, n) / (var(n) + spread^2), so an axis whose n hardly varies
            # keeps D_a ~ 0 and its bias c_a takes the residual
            d = (s[0] * s[4] - s[1] * s[3]) / (s[0] * s[2] - s[1] * s[1] + s[0] * s[0] * v0)
            d = min(max(d, -dmax), dmax)
            out.append((d, (s[3] - d * s[1]) / s[0]))
        self._nuisance = out
