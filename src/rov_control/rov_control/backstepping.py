"""
Backstepping trajectory-tracking law for the compact model (2).

The paper cites Baldini et al. 2018a for it.

Model (2): x1_dot = x2, x2_dot = f(x1, x2, V_c_hat) + M^-1 tau, with the nominal current estimate.

Step 1: z1 = x1 - x_d (heading component wrapped to [-pi, pi)), virtual control
        alpha = x_d_dot - K1 z1, so that z1_dot = -K1 z1 + z2 with z2 = x2 - alpha.
Step 2: alpha_dot = x_d_ddot - K1 (x2 - x_d_dot) and
        tau_c = M (alpha_dot - f(x1, x2, V_c_hat) - Lambda z1 - K2 z2),
        giving z2_dot = -Lambda z1 - K2 z2.
Lyapunov: V = 1/2 z1^T Lambda z1 + 1/2 z2^T z2 has V_dot = -z1^T Lambda K1 z1 - z2^T K2 z2 < 0 (the
cross terms z1^T Lambda z2 cancel), hence exponential convergence, V(t) <= V(0) exp(-2 min(k1, k2)
t). Per axis the error obeys e_ddot + (k1 + k2) e_dot + (k1 k2 + lambda) e = 0 (natural frequency
sqrt(k1 k2 + lambda), damping (k1 + k2) / (2 sqrt(k1 k2 + lambda))). Lambda = I is the textbook
law; Lambda is a gain here so that the closed-loop bandwidth can be set below 1 rad/s (see
controller.yaml).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Sequence

import numpy as np
from rov_control.reference import ReferenceSample
from rov_model.heading import wrap_angle
from rov_model.model import drift_terms, drift_trig, inertia_matrix, MarineCurrent, ModelParameters


def _gain_vector(name: str, value: Any, allow_zero: bool = False) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(
            f'gains.{name} must be 3 finite numbers [x, y, psi], got {value!r}'
        ) from None
    if arr.shape == (1,):
        arr = np.repeat(arr, 3)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f'gains.{name} must be 3 finite numbers [x, y, psi], got {value!r}')
    if not (np.all(arr >= 0.0) if allow_zero else np.all(arr > 0.0)):
        raise ValueError(
            f'gains.{name} must be {">= 0" if allow_zero else "> 0"}, got {arr.tolist()}'
        )
    return arr


@dataclass(frozen=True)
class BacksteppingGains:
    """K1 (1/s), K2 (1/s), Lambda (1/s^2): diagonal gains [x, y, psi] of the two-step law."""

    k1: np.ndarray
    k2: np.ndarray
    lam: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, 'k1', _gain_vector('k1', self.k1))
        object.__setattr__(self, 'k2', _gain_vector('k2', self.k2))
        object.__setattr__(self, 'lam', _gain_vector('lambda', self.lam))

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> 'BacksteppingGains':
        """From the `gains` section: keys k1, k2, lambda (each 3 numbers or one)."""
        unknown = sorted(set(d) - {'k1', 'k2', 'lambda'})
        missing = sorted({'k1', 'k2', 'lambda'} - set(d))
        if unknown or missing:
            raise ValueError(f'gains: missing {missing}, unknown {unknown}')
        return cls(k1=d['k1'], k2=d['k2'], lam=d['lambda'])

    def natural_frequency(self) -> np.ndarray:
        """sqrt(k1 k2 + lambda) per axis, rad/s."""
        return np.sqrt(self.k1 * self.k2 + self.lam)

    def damping(self) -> np.ndarray:
        return (self.k1 + self.k2) / (2.0 * self.natural_frequency())

    def lyapunov_rate(self) -> float:
        """Guaranteed decay rate of sqrt(V): min over axes of min(k1, k2), 1/s."""
        return float(min(np.min(self.k1), np.min(self.k2)))


class BacksteppingController:
    """tau_c of the two-step backstepping law above, in the world frame (N, N, N m)."""

    def __init__(self, params: ModelParameters, gains: BacksteppingGains) -> None:
        self.params = params
        self._m = np.diag(inertia_matrix(params)).copy()
        self._m_values = tuple(self._m.tolist())
        self.set_gains(gains)
        # drift_terms of the last current estimate (f(.) of (2) is evaluated once per step with it)
        self._terms_current: MarineCurrent | None = None
        self._terms_params = params
        self._terms = drift_terms(0.0, 0.0, params)

    def set_gains(self, gains: BacksteppingGains) -> None:
        """Use `gains` from the next step on (validated by BacksteppingGains)."""
        if not isinstance(gains, BacksteppingGains):
            raise TypeError(f'expected BacksteppingGains, got {type(gains).__name__}')
        self.gains = gains
        self._k1 = tuple(gains.k1.tolist())
        self._k2 = tuple(gains.k2.tolist())
        self._lam = tuple(gains.lam.tolist())

    def errors(
        self,
        x1: Sequence[float] | np.ndarray,
        x2: Sequence[float] | np.ndarray,
        ref: ReferenceSample,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(z1, z2) of the law: tracking error and velocity error w.r.t. the virtual control."""
        x1 = np.asarray(x1, dtype=float)
        x2 = np.asarray(x2, dtype=float)
        z1 = x1 - ref.pos
        z1[2] = wrap_angle(z1[2])
        alpha = ref.vel - self.gains.k1 * z1
        return z1, x2 - alpha

    def lyapunov(self, x1: Sequence[float], x2: Sequence[float], ref: ReferenceSample) -> float:
        """V = 1/2 z1^T Lambda z1 + 1/2 z2^T z2."""
        z1, z2 = self.errors(x1, x2, ref)
        return 0.5 * float(np.dot(self.gains.lam * z1, z1) + np.dot(z2, z2))

    def wrench(
        self,
        x1: Sequence[float],
        x2: Sequence[float],
        ref: ReferenceSample,
        current: MarineCurrent,
    ) -> np.ndarray:
        """tau_c = M (x_d_ddot - K1 (x2 - x_d_dot) - f(x1, x2, V_c_hat) - Lambda z1 - K2 z2)."""
        tau = self.wrench_components(
            np.asarray(x1, dtype=float).tolist(),
            np.asarray(x2, dtype=float).tolist(),
            np.asarray(ref.pos, dtype=float).tolist(),
            np.asarray(ref.vel, dtype=float).tolist(),
            np.asarray(ref.acc, dtype=float).tolist(),
            current,
        )
        if tau is None:
            return np.full(3, math.nan)
        return np.array(tau)

    def wrench_components(
        self,
        x1: Sequence[float],
        x2: Sequence[float],
        pos: Sequence[float],
        vel: Sequence[float],
        acc: Sequence[float],
        current: MarineCurrent,
    ) -> tuple[float, float, float] | None:
        """
        `wrench` on plain floats (x1, x2 and the reference's pos, vel, acc, 3 each).

        tau_c as 3 floats, or None when the law gives a non-finite value. The controller's
        per-step path: the same operations in the same order as the vector form, without
        numpy's per-call overhead.
        """
        x, y, psi = x1
        xd, yd, psid = x2
        k10, k11, k12 = self._k1
        k20, k21, k22 = self._k2
        l0, l1, l2 = self._lam
        m0, m1, m2 = self._m_values
        # z1 = x1 - x_d (heading wrapped), z2 = x2 - alpha, alpha = x_d_dot - K1 z1
        z10, z11, z12 = x - pos[0], y - pos[1], wrap_angle(psi - pos[2])
        z20, z21, z22 = (
            xd - (vel[0] - k10 * z10),
            yd - (vel[1] - k11 * z11),
            psid - (vel[2] - k12 * z12),
        )
        # alpha_dot = x_d_ddot - K1 (x2 - x_d_dot)
        ad0, ad1, ad2 = (
            acc[0] - k10 * (xd - vel[0]),
            acc[1] - k11 * (yd - vel[1]),
            acc[2] - k12 * (psid - vel[2]),
        )
        if current is not self._terms_current or self.params is not self._terms_params:
            self._terms = drift_terms(current.vx, current.vy, self.params)
            self._terms_current, self._terms_params = current, self.params
        f0, f1, f2 = drift_trig(x, y, psi, xd, yd, psid, math.cos(psi), math.sin(psi), self._terms)
        t0 = m0 * (ad0 - f0 - l0 * z10 - k20 * z20)
        t1 = m1 * (ad1 - f1 - l1 * z11 - k21 * z21)
        t2 = m2 * (ad2 - f2 - l2 * z12 - k22 * z22)
        if not (math.isfinite(t0) and math.isfinite(t1) and math.isfinite(t2)):
            return None
        return t0, t1, t2
