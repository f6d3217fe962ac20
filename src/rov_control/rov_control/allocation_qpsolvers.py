"""
The reference allocator of (4): the same prioritized problem through qpsolvers + OSQP.

The formulation is in rov_control.allocation's docstring; tests and benchmarks check the exact
allocator (rov_control.allocation_active_set) against this one.
"""

from __future__ import annotations

import math
from typing import Any, Sequence
import warnings

import numpy as np
from rov_control.allocation import (
    AllocationResult,
    Bounds,
    ControlAllocator,
    four_w,
    line_interval,
    min_load_step,
)
from rov_model.model import ModelParameters, ThrusterGeometry
import scipy.sparse as sp


class QpsolversAllocator(ControlAllocator):
    """The same prioritized problem solved by qpsolvers + OSQP (reference; ~100x slower)."""

    def __init__(
        self,
        geometry: ThrusterGeometry | ModelParameters,
        u_max: float | None = None,
        thrust_weights: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
        moment_error_weight: float = 1.0,
        w_floor: float = 1e-6,
        eps: float = 1e-10,
        regularization: float = 1e-9,
        max_iter: int = 20000,
        min_load_n: float = 0.0,
    ) -> None:
        super().__init__(
            geometry, u_max, thrust_weights, moment_error_weight, w_floor, min_load_n
        )
        import qpsolvers  # imported here: the default allocator must not need it

        if 'osqp' not in qpsolvers.available_solvers:
            raise ValueError(
                'QpsolversAllocator needs the OSQP backend of qpsolvers (pip install osqp)'
            )
        self._qp = qpsolvers
        self.eps = float(eps)
        self.regularization = float(regularization)
        self.max_iter = int(max_iter)
        self._warm: np.ndarray | None = None

    def reset(self) -> None:
        self._warm = None

    def _solve(
        self,
        p: np.ndarray,
        q: np.ndarray,
        a: np.ndarray | None,
        b: np.ndarray | None,
        lb: np.ndarray,
        ub: np.ndarray,
    ) -> Any:
        """Return qpsolvers' Solution of one QP (OSQP, warm-started)."""
        problem = self._qp.Problem(
            sp.csc_matrix(p), q, None, None, None if a is None else sp.csc_matrix(a), b, lb, ub
        )
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')
            return self._qp.solve_problem(
                problem,
                solver='osqp',
                initvals=self._warm,
                eps_abs=self.eps,
                eps_rel=self.eps,
                polish=True,
                max_iter=self.max_iter,
                verbose=False,
            )

    def allocate(
        self,
        tau_c: Sequence[float],
        psi: float,
        w_hat: Sequence[float],
        bounds: Bounds = None,
    ) -> AllocationResult:
        tau = np.asarray(tau_c, dtype=float).reshape(-1)
        if tau.shape != (3,) or not np.all(np.isfinite(tau)) or not math.isfinite(psi):
            raise ValueError(
                f'allocation needs a finite tau_c (3) and psi, got {tau_c!r}, {psi!r}'
            )
        w = np.array(four_w(w_hat))
        lower, upper = self._bounds(bounds)
        scale = self.u_max  # decision variable x = u / u_max, demand in units of u_max
        amat = self.effectiveness(psi, w)
        lb, ub = np.array(lower) / scale, np.array(upper) / scale
        q2 = self.thrust_weights**2 / np.maximum(w, self.w_floor) ** 2 * w**2
        # stage 2 (attainable): min sum (q_i u_i)^2 s.t. A u = tau_c, bounds
        sol = self._solve(np.diag(self.thrust_weights**2), np.zeros(4), amat, tau / scale, lb, ub)
        info = sol.extras.get('info') if isinstance(sol.extras, dict) else None
        status = str(getattr(info, 'status', ''))
        iterations = int(getattr(info, 'iter', 0))
        feasible = bool(sol.found)
        result_status = 'attained'
        if not feasible:
            # primal infeasible (or OSQP could not decide within max_iter: demands on the edge of
            # the attainable set): stage 1, least allocation error, then decide attainability from
            # its error
            if not any(k in status for k in ('infeasible', 'maximum iterations', 'inaccurate')):
                raise RuntimeError(f'OSQP failed on the allocation QP: {status}')
            wv2 = self.error_weights() ** 2
            p = amat.T @ (wv2[:, None] * amat) + self.regularization * np.diag(q2)
            sol = self._solve(p, -amat.T @ (wv2 * tau / scale), None, None, lb, ub)
            info = sol.extras.get('info') if isinstance(sol.extras, dict) else None
            status1 = str(getattr(info, 'status', ''))
            if not sol.found and (
                sol.x is None
                or not any(k in status1 for k in ('maximum iterations', 'inaccurate'))
            ):
                raise RuntimeError(f'OSQP failed on the least-error allocation QP: {status1}')
            iterations += int(getattr(info, 'iter', 0))
            x1 = np.clip(np.asarray(sol.x, dtype=float), lb, ub)
            err = (amat @ x1 - tau / scale) * np.sqrt(wv2)
            feasible = bool(np.linalg.norm(err) <= self.eps * 1e3)
            # 'attained_inexact': OSQP did not converge on stage 2 but stage 1 found (almost) no
            # error; 'saturated_inexact': stage 1 did not converge either (ill-conditioned, e.g. a
            # w_hat near 0.1 with a thruster on its limit): its last iterate, clipped to the box,
            # is the answer
            if sol.found:
                result_status = 'attained_inexact' if feasible else 'saturated'
            else:
                result_status = 'attained_inexact' if feasible else 'saturated_inexact'
        x = np.clip(np.asarray(sol.x, dtype=float), lb, ub)
        x[w == 0.0] = 0.0  # a failed thruster's command is free in stage 1: command 0
        self._warm = x
        u = self._loaded(x * scale, w, lower, upper)
        attained = amat @ u
        return AllocationResult(u, attained, tau - attained, feasible, iterations, result_status)

    def _loaded(
        self, u: np.ndarray, w: np.ndarray, lower: Sequence[float], upper: Sequence[float]
    ) -> np.ndarray:
        """Return u moved along the stage-2 line by the minimum-load rule (allocation.py)."""
        if not self.min_load_n:
            return u
        n = self.geometry.null_space
        v = w * u
        lo, hi = line_interval(v.tolist(), n.tolist(), (w * lower).tolist(), (w * upper).tolist())
        s = min_load_step(v.tolist(), n.tolist(), (w * self.min_load_n).tolist(), 0.0, lo, hi)
        return np.divide(v + s * n, w, out=np.zeros(4), where=w > 0.0)

