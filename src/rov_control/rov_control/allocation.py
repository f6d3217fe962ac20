"""
Constrained control allocation (4): u_c with B(psi) W_hat u_c = tau_c, |u_i| <= u_max.

Formulation (prioritized / sequential least squares, the exact limit of Haerkegaard's QCAT
`wls_alloc` for gamma -> infinity):

  stage 1 (allocation error first):
      e* = min_u ||W_v (B(psi) W_hat u - tau_c)||^2  s.t. |u_i| <= b_i
  stage 2 (thrust effort):
      min_u sum_i (q_i u_i)^2  s.t. stage-1 optimal, |u_i| <= b_i

with W_v = diag(1, 1, k_m) (k_m: moment_error_weight, N per N m) and q the thrust weights. When
tau_c is attainable, e* = 0 and stage 2 is the weighted minimum-norm solution of (4) inside the
bounds.

Minimum load (not in the paper; `min_load_n` beta, default 0: off). Along the stage-2 line
v = v* + s n every s gives the same B(psi) W_hat u; with beta > 0 stage 2 takes the s closest
to its minimizer s_0 (within the box) at which every working thruster has |u_i| >= beta, when
there is one (s outside each band |s + v*_i / n_i| < w_i beta / |n_i|: among s_0, the bands'
ends and the box's, the nearest admissible; else s_0). Why: a loss of effectiveness on
thruster i leaves the residual (1 - w_i) b_i u_i, so a thruster the loop hardly asks to push (a
pool mission's station keeping, or the weak one after a fault, whose demand the minimum-norm
allocation moves to the others) hides its loss from every passive test. Its cost: thrusters
pushing against each other (power) and, when s jumps across a band (2 beta / |n_i| at most), a
step of the command along n that adds no force in the model.

Conditioning. The problem is solved in the scaled variable v = W_hat u ("delivered thrust"):
B(psi) W_hat u = B_psi(psi) B_alpha v with the *constant*, well-conditioned B_alpha, and the bounds
become |v_i| <= w_hat_i b_i. A small w_hat_i therefore only shrinks thruster i's box; no inverse of
a near-singular B W_hat is ever formed (the failure mode of pseudo-inverse allocators such as PX4's
before its saturation handling), |u_i| = |v_i| / w_hat_i <= b_i always holds, and the demand that
the weakened thruster can no longer deliver comes out as `unattained` = tau_c - B(psi) W_hat u_c
(the lost authority). The stage-2 weights q_i^2 / w_hat_i^2 use max(w_hat_i, w_floor) so they stay
finite.

The vehicle enters only through a `rov_model.model.ThrusterGeometry` (B_alpha, B(psi), its null
space n and u_max, derived there from alpha, l_x, l_y). W_hat is accepted with 0 <= w_i <= 1: w_i =
0 (a thruster that has failed completely: a zero column of B(psi) W_hat, rank 2 when two have)
closes that thruster's box, it is commanded 0 and the others give the least allocation error they
can.

Two solvers behind one interface (`ControlAllocator.allocate(tau_c, psi, w_hat, bounds=None)`, this
module), one per file as PX4's control_allocator keeps them:
 * `ActiveSetAllocator` (rov_control.allocation_active_set, the default): exact, hand-written.
   Attainable case in closed form: the equality set is the line v = v_p + s n (v_p = B_alpha^+
   B_psi^T tau_c, n spanning null(B_alpha), cf. (11)); the box gives an interval for s and stage 2
   is a scalar quadratic. Otherwise a primal active-set method on the 8 bounds solves stage 1 (a
   4-variable box-constrained least squares whose reduced Hessians are precomputed: at least one
   bound is active at the optimum, and any 3 columns of B_alpha are independent), warm-started from
   the previous working set; stage 2 is then the same line search along n. Plain-Python arithmetic
   on scalars: at this size numpy's per-call overhead (~1 us per operation) would dominate the
   whole solve. Why hand-written although DAQP (pip `daqp`, a dual active-set QP solver in C)
   exists: the same whole problem as DAQP QPs in warm-started daqp.Model workspaces
   (scripts/bench_allocation.py: stage 2 as an equality-constrained QP, stage 1 over the attainable
   body wrenches) is exact as well (same u_c to 3e-11 N) but, measured interleaved on 2000 problems
   per set, 5 passes, in two runs on the shared 2-core machine, 2-2.6x as slow when tau_c is
   attainable (the common case: 12.1-12.2 against 23.9-31.4 us median) and not faster when it is
   not (36.9-48.3 against 37.7-63.2 us); through qpsolvers 52-61 / 113-156 us, OSQP 0.9 / 1.3-6.7
   ms. The Python side of one daqp.Model call (update, solve) already costs what the closed form
   does. DAQP also reports the degenerate stage-2 QPs of zero boxes (failed thrusters, B_alpha v =
   a* on the boundary of the attainable set, consistent only up to roundoff) infeasible; the line
   search along n has no such case.
 * `QpsolversAllocator` (rov_control.allocation_qpsolvers): the same problem through qpsolvers +
   OSQP (the reference of tests, benchmarks and the configuration solver: qpsolvers): stage 2 as an
   equality-constrained QP; if OSQP reports it primal infeasible, stage 1 as a box QP with a 1e-9
   thrust-effort regularization (i.e. wls_alloc with gamma = 1e9 in normalized units).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from rov_model.model import effectiveness_matrix, ModelParameters, ThrusterGeometry


@dataclass(frozen=True)
class AllocationResult:
    """
    The result of one allocation (4).

    u_c (4, N); attained = B(psi) W_hat u_c and unattained = tau_c - attained (3, world frame, N,
    N, N m); feasible: tau_c attainable within the bounds; iterations: active-set iterations (0:
    closed form); status: 'attained', 'saturated' (lost authority), 'max_iterations' (active set
    stopped early, u_c within bounds but not optimal) or, for the OSQP reference only,
    'attained_inexact' or 'saturated_inexact' (OSQP stopped at max_iter; its last iterate clipped
    to the box).
    """

    u_c: np.ndarray
    attained: np.ndarray
    unattained: np.ndarray
    feasible: bool
    iterations: int
    status: str

    def __init__(
        self,
        u_c: np.ndarray,
        attained: np.ndarray,
        unattained: np.ndarray,
        feasible: bool,
        iterations: int,
        status: str,
    ) -> None:
        # frozen per-step result: filling the instance dict at once is cheaper than the generated
        # __init__'s object.__setattr__ per field; same signature, instances stay frozen
        self.__dict__.update(
            u_c=u_c,
            attained=attained,
            unattained=unattained,
            feasible=feasible,
            iterations=iterations,
            status=status,
        )


def _number(name: str, value: object) -> float:
    if isinstance(value, bool):
        raise ValueError(f'{name} must be a number, got {value!r}')
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a number, got {value!r}') from None


def validate_w_hat(w_hat: Sequence[float]) -> tuple[float, float, float, float]:
    """
    diag(W_hat) as 4 floats; raises ValueError unless 4 finite values with 0 <= w_i <= 1.

    w_i = 0 is a thruster identified as failed (rov_fdd identification): the allocators take it
    (module docstring) and run on the other thrusters. null(B(psi) W_hat) is then span(e_i), so the
    auxiliary input (11) has no direction that excites a working thruster without moving the
    vehicle: the FDD supervisor stops AFD once a w_hat_i is 0 (rov_fdd README "Total failure").
    """
    try:
        w = tuple(float(x) for x in w_hat)
    except (TypeError, ValueError):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {w_hat!r}') from None
    if len(w) != 4 or not all(0.0 <= x <= 1.0 for x in w):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {list(w)}')
    return w


Four = tuple[float, float, float, float]
Bounds = Sequence[float] | Sequence[Sequence[float]] | float | None
"""`ControlAllocator.allocate`'s bounds: see ControlAllocator._bounds."""


class ControlAllocator(ABC):
    """Interface and shared set-up of the allocation problem (see module docstring)."""

    def __init__(
        self,
        geometry: ThrusterGeometry | ModelParameters,
        u_max: float | None = None,
        thrust_weights: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
        moment_error_weight: float = 1.0,
        w_floor: float = 1e-6,
        min_load_n: float = 0.0,
    ) -> None:
        if isinstance(geometry, ModelParameters):
            # the form (ModelParameters, u_max) of callers not yet moved to ThrusterGeometry; only
            # the geometry is kept
            u_max = _number('u_max', u_max)
            if not (math.isfinite(u_max) and u_max > 0.0):
                raise ValueError(f'u_max must be a finite force > 0 N, got {u_max}')
            geometry = geometry.thrusters(u_max)
        elif not isinstance(geometry, ThrusterGeometry):
            raise ValueError(f'allocation needs a ThrusterGeometry, got {geometry!r}')
        elif u_max is not None and _number('u_max', u_max) != geometry.u_max:
            raise ValueError(f"u_max {u_max} differs from the geometry's {geometry.u_max}")
        try:
            q = np.asarray(thrust_weights, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            q = np.zeros(0)
        if q.shape != (4,) or not np.all(np.isfinite(q)) or not np.all(q > 0.0):
            raise ValueError(
                f'allocation.thrust_weights must be 4 positive numbers, got {thrust_weights!r}'
            )
        moment_error_weight = _number('allocation.moment_error_weight', moment_error_weight)
        if not (math.isfinite(moment_error_weight) and moment_error_weight > 0.0):
            raise ValueError(
                f'allocation.moment_error_weight must be > 0, got {moment_error_weight}'
            )
        w_floor = _number('allocation.w_floor', w_floor)
        if not (math.isfinite(w_floor) and 0.0 < w_floor < 1.0):
            raise ValueError(f'allocation.w_floor must be in (0, 1), got {w_floor}')
        min_load_n = _number('allocation.min_load_n', min_load_n)
        if not (math.isfinite(min_load_n) and 0.0 <= min_load_n <= 0.5 * geometry.u_max):
            raise ValueError(
                f'allocation.min_load_n must be a force in [0, u_max / 2 = '
                f'{0.5 * geometry.u_max}] N, got {min_load_n}'
            )
        self.geometry = geometry
        self.u_max = geometry.u_max
        self.limits = geometry.bounds
        self.thrust_weights = q
        self.moment_error_weight = float(moment_error_weight)
        self.w_floor = float(w_floor)
        self.min_load_n = float(min_load_n)
        self.b_alpha = geometry.matrix

    def effectiveness(self, psi: float, w_hat: Sequence[float] | np.ndarray) -> np.ndarray:
        """B(psi) W_hat of (4)."""
        return effectiveness_matrix(psi, self.geometry) * np.asarray(w_hat, dtype=float)

    def error_weights(self) -> np.ndarray:
        """diag(W_v) of stage 1."""
        return np.array([1.0, 1.0, self.moment_error_weight])

    def _bounds(self, bounds: Bounds) -> tuple[Four, Four]:
        """
        Return (lower, upper) bounds on u: the geometry's limits, within the caller's `bounds`.

        bounds: None (the limits), b or 4 values b_i in [0, u_max] (|u_i| <= b_i), or a pair
        (lower, upper) of 4 values each with lower_i <= 0 <= upper_i (an asymmetric box).
        """
        lim_lo, lim_hi = self.limits.lower, self.limits.upper
        if bounds is None:
            return lim_lo, lim_hi
        if isinstance(bounds, (int, float)):
            bounds = (float(bounds),) * 4
        try:
            if len(bounds) == 2:
                lower = tuple(float(x) for x in bounds[0])  # type: ignore[union-attr]
                upper = tuple(float(x) for x in bounds[1])  # type: ignore[union-attr]
            else:
                upper = tuple(float(x) for x in bounds)  # type: ignore[arg-type]
                if not all(0.0 <= x <= self.u_max for x in upper):
                    raise ValueError
                lower = tuple(-x for x in upper)
        except (TypeError, ValueError):
            lower = upper = ()
        if not (
            len(lower) == len(upper) == 4
            and all(lo <= 0.0 <= hi for lo, hi in zip(lower, upper))
        ):
            raise ValueError(
                f'allocation bounds must be 4 values in [0, u_max = {self.u_max}] or a pair '
                f'(lower, upper) of 4 values with lower <= 0 <= upper, got {bounds!r}'
            )
        lo = tuple(a if a > b else b for a, b in zip(lower, lim_lo))
        hi = tuple(a if a < b else b for a, b in zip(upper, lim_hi))
        return lo, hi  # type: ignore[return-value]

    @abstractmethod
    def allocate(
        self,
        tau_c: Sequence[float],
        psi: float,
        w_hat: Sequence[float],
        bounds: Bounds = None,
    ) -> AllocationResult:
        """
        U_c for the demand tau_c (world frame) at heading psi with health estimate w_hat.

        bounds: see `_bounds` (None: the geometry's thrust limits).
        """

    def reset(self) -> None:
        """Forget any warm-start state."""


def four_w(w_hat: Sequence[float]) -> tuple[float, float, float, float]:
    """diag(W_hat) for the allocators: 4 values, 0 <= w_i <= 1 (w_i = 0: thruster i failed)."""
    if isinstance(w_hat, np.ndarray):
        w_hat = w_hat.tolist()
    try:
        a, b, c, d = w_hat
        a, b, c, d = float(a), float(b), float(c), float(d)
    except (TypeError, ValueError):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {w_hat!r}') from None
    if not (0.0 <= a <= 1.0 and 0.0 <= b <= 1.0 and 0.0 <= c <= 1.0 and 0.0 <= d <= 1.0):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {[a, b, c, d]}')
    return a, b, c, d


def min_load_step(
    v: Sequence[float], n: Sequence[float], loads: Sequence[float], s0: float, lo: float, hi: float
) -> float:
    """
    Return the s in [lo, hi] nearest s0 with |v_i + s n_i| >= loads_i for all i, else s0.

    The minimum-load rule of stage 2 (module docstring): v the delivered thrust on the stage-2
    line, n its direction, loads_i = w_i beta (0 for a failed thruster: no condition).
    """
    bands = [(-v[i] / n[i], loads[i] / abs(n[i])) for i in range(4) if n[i] and loads[i] > 0.0]
    candidates = [s0]
    for c, h in bands:
        candidates += (c - h, c + h)
    best = s0
    best_gap = math.inf
    for s in candidates:
        if lo <= s <= hi and abs(s - s0) < best_gap:
            # the ends of a band are admissible: roundoff of c +- h tolerated
            if all(abs(s - c) >= h * (1.0 - 1e-12) for c, h in bands):
                best, best_gap = s, abs(s - s0)
    return best


def line_interval(
    v: Sequence[float], n: Sequence[float], lows: Sequence[float], caps: Sequence[float]
) -> tuple[float, float]:
    """
    Return [lo, hi]: the s with lows_i <= v_i + s n_i <= caps_i for all i (n_i != 0).

    Empty if lo > hi.
    """
    lo = -math.inf
    hi = math.inf
    for i in (0, 1, 2, 3):
        ni = n[i]
        vi = v[i]
        ci = caps[i]
        li = lows[i]
        if ni > 0.0:
            a, b = (li - vi) / ni, (ci - vi) / ni
        else:
            a, b = (ci - vi) / ni, (li - vi) / ni
        if a > lo:
            lo = a
        if b < hi:
            hi = b
    return lo, hi
