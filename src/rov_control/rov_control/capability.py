"""
What the vehicle can still do (issue 26 section 3): the attainable body wrench set of (3)-(4).

With the health estimate W_hat and the thrust limits u_min <= u <= u_max (per thruster, possibly
asymmetric; u_min_i <= 0 <= u_max_i, so u = 0 is allowed), the body wrenches (X, Y, N) the
allocation (4) can still command are

    A(W_hat) = {B_alpha W_hat u : u_min <= u <= u_max}
             = {c + G xi : |xi_i| <= 1},  c = B_alpha W_hat (u_max + u_min) / 2,
                                          G = B_alpha W_hat diag(u_max - u_min) / 2,

a zonotope (B_alpha of (3), body frame: B(psi) = B_psi(psi) B_alpha only rotates it). No LP is
solved here; everything follows in closed form from the zonotope's half-space form:

* Facets. A zonotope of dimension r = rank(G) in R^3 is the set of x with
  |n^T (x - c)| <= h_n = sum_i |n^T g_i| for every facet normal n, and f^T (x - c) = 0 for f
  orthogonal to its span. Its facet normals are the cross products g_i x g_j of non-parallel
  generator pairs (r = 3: each facet is spanned by generators), p x g_i in the plane of normal p
  (r = 2: the edges of a 2-D zonotope are generators), the direction of the segment (r = 1). Four
  thrusters give at most 6 normals, 12 facets.
* Gauge (utilisation). Since 0 is in A, a_n = n^T c - h_n <= 0 <= b_n = n^T c + h_n, and the
  smallest s >= 0 with tau in s A is gamma(tau) = max_n (n^T tau / b_n if n^T tau > 0, n^T tau /
  a_n if < 0), infinite off the span. tau is attainable iff gamma(tau) <= 1; gamma is the share of
  the remaining authority a demand uses (1.2: 20 % more than the thrusters can give).
* Per axis: the largest force (moment) along +e_k with the other two components zero is
  1 / gamma(e_k), along -e_k it is -1 / gamma(-e_k) (the ray from 0 leaves A through a facet).
* The (X, Y) slice at N = 0: {xi in cube : c_N + G_N xi = 0} has its vertices on the cube's edges
  (one equality: at most one xi_i strictly inside (-1, 1)), so the slice is the convex hull of the
  images of those edge points (4 x 8 candidates) and of the cube's corners on the plane.

The report (`CapabilityReport`) is a flat key-value set: the controller node publishes it as one
DiagnosticStatus (why: see `CapabilityReport`). Checked in test/test_control_capability.py
against linear programs over u (scipy.optimize.linprog) and a vertex enumeration of the zonotope
(scipy.spatial.ConvexHull). No middleware.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
import math
from typing import Sequence

import numpy as np
from rov_control.backstepping import BacksteppingController
from rov_control.reference import Reference
from rov_model.model import MarineCurrent, rotation, ThrustLimits

ROUNDOFF = 1e-12
"""Relative size below which a projection n^T tau is roundoff of a zero (n^T e_k of a facet
parallel to e_k); a numerical floor, not a tuning value."""

AXES = ('X', 'Y', 'N')
"""The body wrench components (surge force, sway force, yaw moment) in the report's keys."""
UNITS = ('N', 'N', 'Nm')

LEVEL_OK, LEVEL_WARN, LEVEL_ERROR = 0, 1, 2
"""DiagnosticStatus levels of a report: full capability; reduced (some axis below the healthy
vehicle's) or the mission's peak demand unattainable (the mission goes on, saturated there);
the current compensation unattainable (the vehicle cannot hold its pose) or rank(B W_hat) < 3."""


def validate_health(w_hat: Sequence[float]) -> np.ndarray:
    """diag(W_hat) as an array; ValueError unless 4 finite values in [0, 1]."""
    try:
        w = np.array([float(x) for x in w_hat])
    except (TypeError, ValueError):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {w_hat!r}') from None
    if w.shape != (4,) or not np.all((w >= 0.0) & (w <= 1.0)):
        raise ValueError(f'w_hat must be 4 numbers in [0, 1], got {w.tolist()}')
    return w


class AttainableSet:
    """
    A(W_hat) = {B_alpha W_hat u : u_min <= u <= u_max}, body frame (X, Y, N); module docstring.

    rank_tolerance: singular values below rank_tolerance times ||B_alpha diag(u_max - u_min) /
    2||_2 (the healthy set's size) count as zero, for `rank` and for the set's dimension.
    """

    def __init__(
        self,
        b_alpha: np.ndarray,
        w_hat: Sequence[float],
        limits: ThrustLimits,
        rank_tolerance: float,
    ) -> None:
        b = np.asarray(b_alpha, dtype=float)
        if b.shape != (3, 4) or not np.all(np.isfinite(b)):
            raise ValueError(f'B_alpha must be a finite 3x4 matrix, got {b!r}')
        if not (math.isfinite(rank_tolerance) and 0.0 < rank_tolerance < 1.0):
            raise ValueError(f'rank_tolerance must be in (0, 1), got {rank_tolerance}')
        self.w_hat = validate_health(w_hat)
        self.limits = limits
        lo, hi = np.array(limits.lower), np.array(limits.upper)
        bw = b * self.w_hat
        self.center = bw @ ((hi + lo) / 2.0)
        self.generators = bw * ((hi - lo) / 2.0)  # column i: g_i
        self.scale = float(np.linalg.norm(b * ((hi - lo) / 2.0), 2))
        self._zero = rank_tolerance * self.scale
        self.rank = int(
            np.sum(np.linalg.svd(bw, compute_uv=False) > rank_tolerance * np.linalg.norm(b, 2))
        )
        """rank(B_alpha W_hat) (= rank(B(psi) W_hat) for every psi)."""
        u, s, _ = np.linalg.svd(self.generators)
        self.dimension = int(np.sum(s > self._zero))
        normals, flats = _facet_normals(self.generators, self.dimension, u, self._zero)
        self.normals = normals
        h = np.abs(normals @ self.generators).sum(axis=1)
        nc = normals @ self.center
        self.lower_offsets = nc - h  # a_n <= 0
        self.upper_offsets = nc + h  # b_n >= 0
        self.flats = flats

    def gauge(self, tau: Sequence[float] | np.ndarray) -> np.ndarray | float:
        """
        Return gamma(tau) (module docstring) of one wrench (3,) or of each row of (n, 3).

        tau is attainable iff gamma(tau) <= 1; inf: no multiple of A holds tau.
        """
        x = np.asarray(tau, dtype=float)
        single = x.ndim == 1
        x = np.atleast_2d(x)
        if x.shape[1] != 3 or not np.all(np.isfinite(x)):
            raise ValueError(f'a body wrench is 3 finite numbers (X, Y, N), got {tau!r}')
        v = x @ self.normals.T  # (n, m)
        zero = ROUNDOFF * np.linalg.norm(x, axis=1, keepdims=True)
        up = v > zero
        down = v < -zero
        with np.errstate(divide='ignore', invalid='ignore'):
            ratio = np.where(up, v / self.upper_offsets, 0.0)
            ratio = np.where(down, v / self.lower_offsets, ratio)
        ratio = np.where(up & (self.upper_offsets <= 0.0), math.inf, ratio)
        ratio = np.where(down & (self.lower_offsets >= 0.0), math.inf, ratio)
        g = ratio.max(axis=1) if ratio.shape[1] else np.zeros(len(x))
        if len(self.flats):
            off = np.abs(x @ self.flats.T).max(axis=1) > self._zero
            g = np.where(off, math.inf, g)
        return float(g[0]) if single else g

    def contains(self, tau: Sequence[float] | np.ndarray, tolerance: float) -> bool:
        """Return True if the body wrench tau is attainable: gamma(tau) <= 1 + tolerance."""
        return bool(self.gauge(tau) <= 1.0 + tolerance)

    def axis_limits(self) -> np.ndarray:
        """
        Return the axis limits, (3, 2) N, N, N m: 1 / gamma(+-e_k).

        Per axis X, Y, N the [most negative, most positive] value with the other two at zero.
        """
        e = np.eye(3)
        g_pos = np.asarray(self.gauge(e))
        g_neg = np.asarray(self.gauge(-e))
        with np.errstate(divide='ignore'):
            return np.column_stack([-1.0 / g_neg, 1.0 / g_pos])

    def slice_xy(self, moment: float = 0.0) -> np.ndarray:
        """
        Return the (X, Y) slice of A at N = moment as a polygon (k, 2), counterclockwise.

        k = 1 or 2 for a point or a segment (e.g. two thrusters lost), 0 if the plane misses A.
        Exact vertices: module docstring.
        """
        g_n = self.generators[2]
        g_xy = self.generators[:2]
        rhs = moment - self.center[2]
        pts = []
        for free in range(4):
            if abs(g_n[free]) <= self._zero:
                continue
            others = [j for j in range(4) if j != free]
            for signs in itertools.product((-1.0, 1.0), repeat=3):
                xi = np.zeros(4)
                xi[others] = signs
                xi[free] = (rhs - g_n @ xi) / g_n[free]
                if abs(xi[free]) <= 1.0 + ROUNDOFF:
                    pts.append(g_xy @ xi)
        for corner in itertools.product((-1.0, 1.0), repeat=4):
            xi = np.array(corner)
            if abs(g_n @ xi - rhs) <= self._zero:
                pts.append(g_xy @ xi)
        if not pts:
            return np.zeros((0, 2))
        return _convex_hull(np.array(pts) + self.center[:2], self.scale)


def _facet_normals(
    g: np.ndarray, dimension: int, u: np.ndarray, zero: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return (unit facet normals (m, 3), unit normals of the complement of span(G))."""
    cols = [g[:, i] for i in range(4) if np.linalg.norm(g[:, i]) > zero]
    normals: list[np.ndarray] = []
    if dimension == 3:
        for a, b in itertools.combinations(cols, 2):
            n = np.cross(a, b)
            size = np.linalg.norm(n)
            if size > zero * max(np.linalg.norm(a), np.linalg.norm(b)):
                normals.append(n / size)
    elif dimension == 2:
        p = u[:, 2]
        for a in cols:
            n = np.cross(p, a)
            normals.append(n / np.linalg.norm(n))
    elif dimension == 1:
        normals.append(u[:, 0])
    return np.array(normals).reshape(-1, 3), u[:, dimension:].T.copy()


def _convex_hull(points: np.ndarray, scale: float) -> np.ndarray:
    """
    Return the counterclockwise convex hull of 2-D points (Andrew's monotone chain).

    Repeated and collinear points are dropped (a cross product below ROUNDOFF scale^2 is 0).
    """
    pts = sorted(map(tuple, points.tolist()))
    eps = ROUNDOFF * scale * scale

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    def chain(seq: list) -> list:
        out: list[tuple] = []
        for p in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= eps:
                out.pop()
            if not out or max(abs(p[0] - out[-1][0]), abs(p[1] - out[-1][1])) > eps / scale:
                out.append(p)
        return out

    lower, upper = chain(pts), chain(pts[::-1])
    hull = lower[:-1] + upper[:-1] if len(lower) + len(upper) > 4 else lower
    return np.array(hull, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class DemandCheck:
    """A known body wrench (N, N, N m), its utilisation gamma and whether it is attainable."""

    wrench: tuple[float, float, float]
    utilisation: float
    inside: bool


@dataclass(frozen=True)
class CapabilityReport:
    """
    What the vehicle can still do with W_hat: the capability report of issue 26 section 3.

    limits: per axis X, Y, N the [most negative, most positive] attainable value at zero on the
    other two (N, N, N m); ratios: the same over the healthy vehicle's (W = I); rank:
    rank(B W_hat); compensation: the current compensation (the wrench that holds the vehicle's
    pose against the nominal current, body frame) and peak_demand: the mission's peak demand (the
    reference's zero-error wrench with the largest utilisation), each None if not known.

    Published as one diagnostic_msgs/DiagnosticStatus (`to_key_values`) rather than a
    Float64MultiArray with a layout: a mission layer (a behaviour tree, a script in any language,
    `ros2 topic echo`) reads the key-value pairs by name without this project's layout tables,
    the level says at once whether the mission can go on (LEVEL_OK, LEVEL_WARN, LEVEL_ERROR), the
    message says why in words, and the same type goes to /diagnostics and its aggregator.
    `from_key_values` reads it back.
    """

    w_hat: tuple[float, ...]
    rank: int
    limits: tuple[tuple[float, float], ...]
    ratios: tuple[tuple[float, float], ...]
    compensation: DemandCheck | None
    peak_demand: DemandCheck | None

    @property
    def level(self) -> int:
        """LEVEL_OK, LEVEL_WARN or LEVEL_ERROR (class docstring)."""
        if self.rank < 3 or (self.compensation is not None and not self.compensation.inside):
            return LEVEL_ERROR
        if any(r < 1.0 - 1e-9 for pair in self.ratios for r in pair) or (
            self.peak_demand is not None and not self.peak_demand.inside
        ):
            return LEVEL_WARN
        return LEVEL_OK

    @property
    def message(self) -> str:
        """One line for DiagnosticStatus.message: the verdict and the least remaining ratio."""
        worst = min(
            (r, f'{axis}{"-+"[j]}')
            for axis, pair in zip(AXES, self.ratios)
            for j, r in enumerate(pair)
        )
        parts = [f'rank {self.rank}', f'least axis {worst[1]} at {100.0 * worst[0]:.0f} %']
        for name, c in (('compensation', self.compensation), ('peak demand', self.peak_demand)):
            if c is not None:
                where = 'inside' if c.inside else 'OUTSIDE'
                parts.append(f'{name} {where} ({100.0 * c.utilisation:.0f} % used)')
        verdict = ('full capability', 'reduced capability', 'insufficient capability')[self.level]
        return f'{verdict}: ' + ', '.join(parts)

    def to_key_values(self) -> dict[str, str]:
        """Return the report as DiagnosticStatus key-value strings (numbers in repr precision)."""
        kv = {'w_hat': ','.join(repr(w) for w in self.w_hat), 'rank': str(self.rank)}
        for axis, unit, (lo, hi), (rlo, rhi) in zip(AXES, UNITS, self.limits, self.ratios):
            kv[f'{axis}_max_{unit}'] = repr(hi)
            kv[f'{axis}_min_{unit}'] = repr(lo)
            kv[f'{axis}_max_ratio'] = repr(rhi)
            kv[f'{axis}_min_ratio'] = repr(rlo)
        for name, c in (('compensation', self.compensation), ('peak_demand', self.peak_demand)):
            kv[f'{name}_inside'] = 'unknown' if c is None else str(c.inside).lower()
            kv[f'{name}_utilisation'] = 'nan' if c is None else repr(c.utilisation)
            kv[f'{name}_wrench'] = '' if c is None else ','.join(repr(v) for v in c.wrench)
        return kv

    @classmethod
    def from_key_values(cls, kv: dict[str, str]) -> 'CapabilityReport':
        """Read `to_key_values` back (ValueError on a missing or malformed key)."""
        try:
            limits = tuple(
                (float(kv[f'{a}_min_{u}']), float(kv[f'{a}_max_{u}'])) for a, u in zip(AXES, UNITS)
            )
            ratios = tuple(
                (float(kv[f'{a}_min_ratio']), float(kv[f'{a}_max_ratio'])) for a in AXES
            )
            checks: list[DemandCheck | None] = []
            for name in ('compensation', 'peak_demand'):
                if kv[f'{name}_inside'] == 'unknown':
                    checks.append(None)
                    continue
                w = tuple(float(v) for v in kv[f'{name}_wrench'].split(','))
                checks.append(
                    DemandCheck(
                        (w[0], w[1], w[2]),
                        float(kv[f'{name}_utilisation']),
                        kv[f'{name}_inside'] == 'true',
                    )
                )
            return cls(
                tuple(float(v) for v in kv['w_hat'].split(',')),
                int(kv['rank']),
                limits,
                ratios,
                checks[0],
                checks[1],
            )
        except (KeyError, ValueError, IndexError) as exc:
            raise ValueError(f'not a capability report: {exc!r}') from None


class CapabilityModel:
    """
    Builds `CapabilityReport`s for one vehicle: B_alpha, the thrust limits, the tolerances.

    membership_tolerance: a demand counts as inside when gamma <= 1 + membership_tolerance;
    rank_tolerance: see `AttainableSet`.
    """

    def __init__(
        self,
        b_alpha: np.ndarray,
        limits: ThrustLimits,
        membership_tolerance: float,
        rank_tolerance: float,
    ) -> None:
        if not (math.isfinite(membership_tolerance) and 0.0 <= membership_tolerance < 1.0):
            raise ValueError(f'membership_tolerance must be in [0, 1), got {membership_tolerance}')
        self.b_alpha = np.asarray(b_alpha, dtype=float)
        self.limits = limits
        self.membership_tolerance = float(membership_tolerance)
        self.rank_tolerance = float(rank_tolerance)
        self.healthy = self.attainable((1.0, 1.0, 1.0, 1.0))
        self._healthy_limits = self.healthy.axis_limits()

    def attainable(self, w_hat: Sequence[float]) -> AttainableSet:
        """A(W_hat) of this vehicle."""
        return AttainableSet(self.b_alpha, w_hat, self.limits, self.rank_tolerance)

    def check(self, a: AttainableSet, wrench: np.ndarray) -> DemandCheck:
        """Return whether the body wrench is attainable in A, with its utilisation."""
        gamma = float(a.gauge(wrench))
        x, y, n = (float(v) for v in wrench)
        return DemandCheck((x, y, n), gamma, gamma <= 1.0 + self.membership_tolerance)

    def report(
        self,
        w_hat: Sequence[float],
        compensation: np.ndarray | None = None,
        demands: np.ndarray | None = None,
    ) -> CapabilityReport:
        """
        Return the report for W_hat.

        compensation: body wrench (3,) to check; demands: (n, 3) body wrenches of the mission
        (its peak, the one of largest utilisation, is checked); None: not known.
        """
        a = self.attainable(w_hat)
        lim = a.axis_limits()
        ratios = np.divide(
            lim, self._healthy_limits, out=np.zeros((3, 2)), where=self._healthy_limits != 0.0
        )
        comp = None if compensation is None else self.check(a, np.asarray(compensation))
        peak = None
        if demands is not None and len(demands):
            d = np.asarray(demands, dtype=float).reshape(-1, 3)
            peak = self.check(a, d[int(np.argmax(np.asarray(a.gauge(d))))])
        return CapabilityReport(
            tuple(float(w) for w in a.w_hat),
            a.rank,
            tuple((float(lo), float(hi)) for lo, hi in lim),
            tuple((float(lo), float(hi)) for lo, hi in ratios),
            comp,
            peak,
        )


def body_wrench(tau_world: Sequence[float], psi: float) -> np.ndarray:
    """Return B_psi(psi)^T tau: a world wrench (T_x, T_y, M_z) of (3) in the body frame."""
    return rotation(psi).T @ np.asarray(tau_world, dtype=float)


def compensation_wrench(
    law: BacksteppingController, x1: Sequence[float] | np.ndarray, current: MarineCurrent
) -> np.ndarray:
    """
    Return the current compensation at pose x1 in the body frame: -M f(x1, 0, V_c_hat) of (2).

    The backstepping law's (Baldini et al. 2018a) output at rest on a reference at rest at x1
    (z1 = z2 = 0): the feed-forward that holds the pose against the nominal current and the
    tether, what the vehicle needs to keep station.
    """
    p = [float(v) for v in x1]
    tau = law.wrench_components(p, (0.0, 0.0, 0.0), p, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), current)
    if tau is None:
        raise ValueError(f'no finite compensation wrench at x1 = {p}')
    return body_wrench(tau, p[2])


def reference_demands(
    law: BacksteppingController,
    reference: Reference,
    current: MarineCurrent,
    times: Sequence[float],
) -> np.ndarray:
    """
    Return the mission's demand along the reference, (n, 3) body wrenches at the given times.

    The law's output with zero tracking error, M (x_d'' - f(x_d, x_d', V_c_hat)) of (2) (z1 = z2
    = 0), in the body frame at the reference heading psi_d.
    """
    out = []
    for t in times:
        s = reference.sample(float(t))
        pos, vel, acc = s.pos.tolist(), s.vel.tolist(), s.acc.tolist()
        tau = law.wrench_components(pos, vel, pos, vel, acc, current)
        if tau is not None:
            out.append(body_wrench(tau, pos[2]))
    return np.array(out).reshape(-1, 3)
