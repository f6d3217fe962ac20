"""
The exact allocator of (4): closed form when tau_c is attainable, a primal active set otherwise.

The formulation, the scaled variable v = W_hat u and why it is hand-written (DAQP measured against
it) are in rov_control.allocation's docstring.
"""

from __future__ import annotations

import itertools
import math
from typing import Sequence

import numpy as np
from rov_control.allocation import (
    AllocationResult,
    Bounds,
    ControlAllocator,
    Four,
    four_w,
    line_interval,
    min_load_step,
)
from rov_model.model import ModelParameters, ThrusterGeometry


class ActiveSetAllocator(ControlAllocator):
    """
    Exact prioritized allocation.

    Closed form when attainable, warm-started primal active set otherwise.
    """

    def __init__(
        self,
        geometry: ThrusterGeometry | ModelParameters,
        u_max: float | None = None,
        thrust_weights: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
        moment_error_weight: float = 1.0,
        w_floor: float = 1e-6,
        max_iterations: int = 20,
        min_load_n: float = 0.0,
    ) -> None:
        super().__init__(
            geometry, u_max, thrust_weights, moment_error_weight, w_floor, min_load_n
        )
        if not (isinstance(max_iterations, int) and max_iterations >= 1):
            raise ValueError(
                f'allocation.max_iterations must be an integer >= 1, got {max_iterations!r}'
            )
        self.max_iterations = max_iterations
        # attainability tolerance, N (and N m): roundoff level of the scalar arithmetic at u_max
        self._tol = 1e-9 * max(self.u_max, self.limits.largest)
        ba = self.b_alpha
        pinv = np.linalg.pinv(ba)
        self._ba = tuple(tuple(float(x) for x in row) for row in ba)
        self._pinv = tuple(tuple(float(x) for x in row) for row in pinv)
        n = self.geometry.null_space
        self._n = tuple(float(x) for x in n)
        self._nn = float(n @ n)
        self._q2 = tuple(float(x) ** 2 for x in self.thrust_weights)
        wv2 = np.array([1.0, 1.0, self.moment_error_weight**2])
        hess = ba.T @ (wv2[:, None] * ba)
        self._wv2 = tuple(float(x) for x in wv2)
        self._h = tuple(tuple(float(x) for x in row) for row in hess)
        # Inverses of the reduced Hessians H_FF for every free set F with 1..3 members (H is rank
        # 3, but any 3 columns of B_alpha are independent, so each H_FF is positive definite).
        self._hinv: dict[tuple[int, ...], tuple[tuple[float, ...], ...]] = {}
        for size in (1, 2, 3):
            for free in itertools.combinations(range(4), size):
                sub = hess[np.ix_(free, free)]
                if np.linalg.cond(sub) > 1e10:
                    raise ValueError(
                        f'reduced allocation Hessian for thrusters {free} is singular'
                    )
                self._hinv[free] = tuple(
                    tuple(float(x) for x in row) for row in np.linalg.inv(sub)
                )
        self._warm: dict[int, float] = {}
        self._full_bounds = (self.limits.lower, self.limits.upper)
        self._setup_w: tuple | None = None
        self._setup_b: tuple | None = None
        self._w_given: object = _NOT_GIVEN
        self._w_checked = (1.0, 1.0, 1.0, 1.0)
        self._bounds_given: object = _NOT_GIVEN
        self._bounds_checked = self._full_bounds

    def _setup(self, w: Four, b: tuple[Four, Four]) -> None:
        """
        Compute what depends only on (W_hat, bounds), when they change.

        The box w_i lower_i <= v_i <= w_i upper_i of the scaled variable v = W_hat u (`_lows`,
        `_caps`), the stage-2 weights omega_i and sum omega_i n_i^2.
        """
        lo, hi = b
        self._lows = (w[0] * lo[0], w[1] * lo[1], w[2] * lo[2], w[3] * lo[3])
        self._caps = (w[0] * hi[0], w[1] * hi[1], w[2] * hi[2], w[3] * hi[3])
        fl = self.w_floor
        q0, q1, q2, q3 = self._q2
        w0, w1, w2, w3 = w
        o0 = q0 / (w0 * w0 if w0 > fl else fl * fl)
        o1 = q1 / (w1 * w1 if w1 > fl else fl * fl)
        o2 = q2 / (w2 * w2 if w2 > fl else fl * fl)
        o3 = q3 / (w3 * w3 if w3 > fl else fl * fl)
        n0, n1, n2, n3 = self._n
        self._loads = tuple(wi * self.min_load_n for wi in w)
        self._omega = (o0, o1, o2, o3)
        self._omega_nn = o0 * n0 * n0 + o1 * n1 * n1 + o2 * n2 * n2 + o3 * n3 * n3

    def reset(self) -> None:
        self._warm = {}

    def _checked(self, w_hat: Sequence[float], bounds: Bounds) -> tuple[Four, tuple[Four, Four]]:
        """
        Return (w, (lower, upper)) validated, with `_setup` done for them.

        W_hat and bounds given as the same (immutable) tuples as in the last call are validated
        already.
        """
        if w_hat is self._w_given:
            w = self._w_checked
        else:
            w = four_w(w_hat)
            if type(w_hat) is tuple and all(type(x) is float for x in w_hat):
                self._w_given, self._w_checked = w_hat, w
        if bounds is None:
            b = self._full_bounds
        elif bounds is self._bounds_given:
            b = self._bounds_checked
        else:
            b = self._bounds(bounds)
            if _immutable(bounds):
                self._bounds_given, self._bounds_checked = bounds, b
        if (w is not self._setup_w or b is not self._setup_b) and (
            w != self._setup_w or b != self._setup_b
        ):
            self._setup(w, b)
        self._setup_w, self._setup_b = w, b
        return w, b

    def _saturated(
        self,
        vp: list[float],
        n: tuple[float, ...],
        lo: float,
        hi: float,
        lows: tuple[float, ...],
        caps: tuple[float, ...],
        tau_b: tuple[float, float, float],
    ) -> tuple[list[float], float, float, int, bool, bool]:
        """
        Stage 1 when tau_c is not attainable from vp's line.

        Returns (v, lo, hi, iterations, converged, feasible): [lo, hi] the stage-2 interval of s
        along n at v.
        """
        tol = self._tol
        bx, by, mz = tau_b
        v, iterations, converged = self._stage1(vp, n, lo, hi, lows, caps, tau_b)
        lo, hi = line_interval(v, n, lows, caps)
        if lo > hi:  # roundoff: v is in the box up to ~1e-12 N, the segment is {v}
            lo = hi = 0.0
        # attainable after all when stage 1 leaves no error (demand on the boundary, roundoff)
        r0, r1, r2 = self._ba
        ex = r0[0] * v[0] + r0[1] * v[1] + r0[2] * v[2] + r0[3] * v[3] - bx
        ey = r1[0] * v[0] + r1[1] * v[1] + r1[2] * v[2] + r1[3] * v[3] - by
        ez = r2[0] * v[0] + r2[1] * v[1] + r2[2] * v[2] + r2[3] * v[3] - mz
        feasible = converged and abs(ex) <= tol and abs(ey) <= tol and abs(ez) <= tol
        return v, lo, hi, iterations, converged, feasible

    def allocate(
        self,
        tau_c: Sequence[float],
        psi: float,
        w_hat: Sequence[float],
        bounds: Bounds = None,
    ) -> AllocationResult:
        # Hand-unrolled scalar code on purpose (see the module docstring: numpy per-call overhead).
        tx, ty, mz = _three(tau_c)
        psi = float(psi)
        if not (
            math.isfinite(tx) and math.isfinite(ty) and math.isfinite(mz) and math.isfinite(psi)
        ):
            raise ValueError(f'allocation needs a finite tau_c and psi, got {tau_c!r}, {psi!r}')
        w, b = self._checked(w_hat, bounds)
        w0, w1, w2, w3 = w
        caps, lows = self._caps, self._lows
        c, s = math.cos(psi), math.sin(psi)
        bx, by = c * tx + s * ty, c * ty - s * tx
        (p00, p01, p02), (p10, p11, p12), (p20, p21, p22), (p30, p31, p32) = self._pinv
        vp = [
            p00 * bx + p01 * by + p02 * mz,
            p10 * bx + p11 * by + p12 * mz,
            p20 * bx + p21 * by + p22 * mz,
            p30 * bx + p31 * by + p32 * mz,
        ]
        n = self._n
        n0, n1, n2, n3 = n
        iterations = 0
        lo, hi = line_interval(vp, n, lows, caps)
        tol = self._tol
        if lo <= hi + tol:
            feasible = True
            converged = True
            v = vp
            if lo > hi:  # attainable on the edge of the box, up to roundoff
                lo = hi = 0.5 * (lo + hi)
        else:
            v, lo, hi, iterations, converged, feasible = self._saturated(
                vp, n, lo, hi, lows, caps, (bx, by, mz)
            )
        # stage 2 along n: min sum omega_i (v_i + s n_i)^2, omega_i = q_i^2 / max(w_i, w_floor)^2
        o0, o1, o2, o3 = self._omega
        v0, v1, v2, v3 = v
        st = -(o0 * v0 * n0 + o1 * v1 * n1 + o2 * v2 * n2 + o3 * v3 * n3) / self._omega_nn
        st = lo if st < lo else (hi if st > hi else st)
        if self.min_load_n:  # every working thruster loaded (module rov_control.allocation)
            st = min_load_step(v, n, self._loads, st, lo, hi)
        d0, d1, d2, d3 = v0 + st * n0, v1 + st * n1, v2 + st * n2, v3 + st * n3
        # a failed thruster (w_i = 0) has the box |v_i| <= 0 and is commanded 0
        u0 = d0 / w0 if w0 else 0.0
        u1 = d1 / w1 if w1 else 0.0
        u2 = d2 / w2 if w2 else 0.0
        u3 = d3 / w3 if w3 else 0.0
        (a0, a1, a2, a3), (b0, b1, b2, b3) = b
        u0 = a0 if u0 < a0 else (b0 if u0 > b0 else u0)
        u1 = a1 if u1 < a1 else (b1 if u1 > b1 else u1)
        u2 = a2 if u2 < a2 else (b2 if u2 > b2 else u2)
        u3 = a3 if u3 < a3 else (b3 if u3 > b3 else u3)
        # attained = B_psi B_alpha W_hat u
        d0, d1, d2, d3 = w0 * u0, w1 * u1, w2 * u2, w3 * u3
        r0, r1, r2 = self._ba
        ax_b = r0[0] * d0 + r0[1] * d1 + r0[2] * d2 + r0[3] * d3
        ay_b = r1[0] * d0 + r1[1] * d1 + r1[2] * d2 + r1[3] * d3
        az = r2[0] * d0 + r2[1] * d1 + r2[2] * d2 + r2[3] * d3
        ax, ay = c * ax_b - s * ay_b, s * ax_b + c * ay_b
        if feasible:
            if self._warm:
                self._warm = {}
            status = 'attained'
        else:
            status = 'saturated' if converged else 'max_iterations'
        return AllocationResult(
            np.array((u0, u1, u2, u3)),
            np.array((ax, ay, az)),
            np.array((tx - ax, ty - ay, mz - az)),
            feasible,
            iterations,
            status,
        )

    def _start(
        self,
        vp: list[float],
        n: tuple[float, ...],
        sm: float,
        lows: tuple[float, ...],
        caps: tuple[float, ...],
    ) -> tuple[list[float], list[float]]:
        """
        Return stage 1's start (v, sign): vp + sm n clipped to the box, the warm set on its bounds.

        sign: the working set, as in `_stage1`.
        """
        v = [0.0, 0.0, 0.0, 0.0]
        sign = [0.0, 0.0, 0.0, 0.0]
        for i in range(4):
            vi = vp[i] + sm * n[i]
            ci = caps[i]
            if vi >= ci:
                v[i], sign[i] = ci, 1.0
            elif vi <= lows[i]:
                v[i], sign[i] = lows[i], -1.0
            else:
                v[i] = vi
        for i, sg in self._warm.items():
            v[i] = caps[i] if sg > 0.0 else lows[i]
            sign[i] = sg
        return v, sign

    def _target(
        self,
        v: list[float],
        sign: list[float],
        free: tuple[int, ...],
        vp: list[float],
        n: tuple[float, ...],
        g0: list[float],
    ) -> list[float]:
        """Return the minimizer of stage 1 with the working set's v_i fixed (free ones moved)."""
        nfree = len(free)
        target = list(v)
        if nfree == 4:
            # zero-error solution line closest to v: v + B_alpha^+ (tau_b - B_alpha v)
            proj = (v[0] * n[0] + v[1] * n[1] + v[2] * n[2] + v[3] * n[3]) / self._nn
            target = [
                vp[0] + proj * n[0],
                vp[1] + proj * n[1],
                vp[2] + proj * n[2],
                vp[3] + proj * n[3],
            ]
        elif nfree:
            # v_hat_F = H_FF^-1 (g0_F - H_FW v_W), the reduced Hessian inverses are precomputed
            hmat = self._h
            rhs = []
            for i in free:
                hr = hmat[i]
                acc = g0[i]
                for j in range(4):
                    if sign[j] != 0.0:
                        acc -= hr[j] * v[j]
                rhs.append(acc)
            inv = self._hinv[free]
            for k in range(nfree):
                row = inv[k]
                acc = 0.0
                for m in range(nfree):
                    acc += row[m] * rhs[m]
                target[free[k]] = acc
        return target

    def _stage1(
        self,
        vp: list[float],
        n: tuple[float, ...],
        lo: float,
        hi: float,
        lows: tuple[float, ...],
        caps: tuple[float, ...],
        tau_b: tuple[float, float, float],
    ) -> tuple[list[float], int, bool]:
        """
        Primal active set for min ||W_v (B_alpha v - tau_b)||^2 s.t. lows_i <= v_i <= caps_i.

        Stage 1; lows_i = -caps_i for symmetric limits.

        Working set: sign[i] = +1 / -1 for v_i fixed at its upper / lower bound, 0 for free.
        """
        hmat = self._h
        r0, r1, r2 = self._ba
        wv2 = self._wv2
        e0, e1, e2 = wv2[0] * tau_b[0], wv2[1] * tau_b[1], wv2[2] * tau_b[2]
        g0 = [r0[i] * e0 + r1[i] * e1 + r2[i] * e2 for i in range(4)]  # B_alpha^T W_v^2 tau_b
        v, sign = self._start(vp, n, 0.5 * (lo + hi), lows, caps)
        tol_mu = 1e-10 * (max(max(caps), -min(lows)) + 1e-300)
        converged = False
        it = 0
        while it < self.max_iterations:
            it += 1
            free = tuple(i for i in range(4) if sign[i] == 0.0)
            target = self._target(v, sign, free, vp, n, g0)
            alpha = 1.0
            block = -1
            bsign = 0.0
            for i in free:
                pi = target[i] - v[i]
                if pi > 0.0:
                    if target[i] > caps[i]:
                        a = (caps[i] - v[i]) / pi
                        if a < alpha:
                            alpha, block, bsign = a, i, 1.0
                elif pi < 0.0 and target[i] < lows[i]:
                    a = (lows[i] - v[i]) / pi
                    if a < alpha:
                        alpha, block, bsign = a, i, -1.0
            if block >= 0:
                for i in free:
                    v[i] += alpha * (target[i] - v[i])
                v[block] = caps[block] if bsign > 0.0 else lows[block]
                sign[block] = bsign
                continue
            for i in free:
                v[i] = target[i]
            # multipliers mu_j = -sign_j grad_j, grad = H v - B_alpha^T W_v^2 tau_b; release the
            # worst
            worst = -tol_mu
            release = -1
            for j in range(4):
                sg = sign[j]
                if sg != 0.0:
                    hj = hmat[j]
                    mu = -sg * (hj[0] * v[0] + hj[1] * v[1] + hj[2] * v[2] + hj[3] * v[3] - g0[j])
                    if mu < worst:
                        worst, release = mu, j
            if release < 0:
                converged = True
                break
            sign[release] = 0.0
        self._warm = {i: sign[i] for i in range(4) if sign[i] != 0.0}
        for i in range(4):
            ci, li = caps[i], lows[i]
            v[i] = li if v[i] < li else (ci if v[i] > ci else v[i])
        return v, it, converged


def _immutable(bounds: object) -> bool:
    """Return whether bounds are a tuple of floats, or a pair of such tuples (kept as given)."""
    if type(bounds) is not tuple:
        return False
    if len(bounds) == 2 and all(type(b) is tuple for b in bounds):
        return all(type(x) is float for b in bounds for x in b)
    return all(type(x) is float for x in bounds)


_NOT_GIVEN = object()
"""
Marks the validated-input caches of ActiveSetAllocator.allocate as empty (matches no argument).
"""


def _three(x: Sequence[float]) -> tuple[float, float, float]:
    if isinstance(x, np.ndarray):
        x = x.tolist()
    try:
        a, b, c = x
        return float(a), float(b), float(c)
    except (TypeError, ValueError):
        raise ValueError(f'tau_c must be 3 numbers [T_x, T_y, M_z], got {x!r}') from None
