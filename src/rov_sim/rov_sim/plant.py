"""
The simulated ROV of Sections 2 and 5.1 of the paper.

Model (1)-(3) with thruster lag, saturation, health W(t), marine current, additive disturbances
d(t) and sensor noise.

Per sample k (t_k = k dt), `Plant.step(u_cmd)`:
  - saturates the 4 commanded forces, |u_i| <= u_max (or the profile's thrust_limits:
    u_min_i <= u_i <= u_max_i), and holds them over [t_k, t_k + dt);
  - delivered thrust f_i follows the first-order lag T f_i' = u_i - f_i (paper 5.1: "first order
    stable systems"), integrated exactly (exponential) at every RK4 stage time;
  - tau = B(psi) W f + d (3), with W, d and the true current sampled at t_k and held (they switch
    on at the exact sample, like the command); W is the scenario's W(t) times the run-time
    thruster efficiency of `Plant.set_efficiency` (1 until it is set);
  - x1' = x2, x2' = f(x1, x2, V_c) + M^-1 tau (2), f of (1) from `rov_model.model`, by classic RK4
    (`substeps` RK4 steps per sample; B(psi) and f are re-evaluated at each stage's psi).
`Plant.measure()` adds the seeded white noise of `rov_sim.noise`; `Plant.truth()` is the exact
state.

Pure Python floats in the inner loop: numpy's per-call overhead on 3-vectors would be several
times the arithmetic (target >= 50,000 steps/s, see scripts/bench_plant.py).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from rov_model.model import (
    drift_terms,
    drift_trig,
    generalized_force_trig,
    MarineCurrent,
    ModelParameters,
    ThrusterParameters,
)
from rov_scenario.fault_injection import EfficiencyRamp
from rov_scenario.scenario import Scenario, TIME_EPS
from rov_sim.noise import NoiseParameters, SensorNoise

__all__ = ['Plant', 'Measurement', 'Truth', 'NoiseParameters']


@dataclass(frozen=True)
class Measurement:
    """
    Measured state at time t.

    x1 = [x, y, psi] (psi continuous, not wrapped), x2 = world-frame rates.
    """

    t: float
    x1: np.ndarray
    x2: np.ndarray

    def __init__(self, t: float, x1: np.ndarray, x2: np.ndarray) -> None:
        # frozen per-step result: filling the instance dict at once is cheaper than the generated
        # __init__'s object.__setattr__ per field; same signature, instances stay frozen
        self.__dict__.update(t=t, x1=x1, x2=x2)


@dataclass(frozen=True)
class Truth:
    """
    Exact state and exogenous inputs in effect on [t, t + dt).

    W diagonal, d (N, N, N m), true current, and the thrust being delivered at t (N, before W).
    """

    t: float
    x1: np.ndarray
    x2: np.ndarray
    w: np.ndarray
    d: np.ndarray
    current: MarineCurrent
    thrust: np.ndarray

    def __init__(
        self,
        t: float,
        x1: np.ndarray,
        x2: np.ndarray,
        w: np.ndarray,
        d: np.ndarray,
        current: MarineCurrent,
        thrust: np.ndarray,
    ) -> None:
        # frozen per-step result: filling the instance dict at once is cheaper than the generated
        # __init__'s object.__setattr__ per field; same signature, instances stay frozen
        self.__dict__.update(t=t, x1=x1, x2=x2, w=w, d=d, current=current, thrust=thrust)


class Plant:
    """The ROV plant; see the module docstring. One instance per simulated run."""

    def __init__(
        self,
        params: ModelParameters,
        thrusters: ThrusterParameters,
        scenario: Scenario,
        seed: int,
        dt: float = 1.0 / 200.0,
        noise: NoiseParameters | None = None,
        substeps: int = 1,
        gain: Sequence[float] | None = None,
    ) -> None:
        """
        Build the plant of one run.

        gain: the force each thruster delivers per force commanded (a plant/model error,
        rov_sim.plant_error), applied to the command before the saturation and the lag; None: 1.
        """
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'Plant dt must be a finite sample period > 0 s, got {dt!r}')
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f'Plant substeps must be an integer >= 1, got {substeps!r}')
        self.params = params
        self.thrusters = thrusters
        bounds = thrusters.bounds  # |u_i| <= u_max, or the profile's asymmetric thrust_limits
        self._limits = (bounds.lower, bounds.upper)
        self.scenario = scenario
        self.dt = float(dt)
        self.substeps = substeps
        self._gain = None if gain is None else [float(g) for g in gain]
        if self._gain is not None and (
            len(self._gain) != 4 or not all(math.isfinite(g) and g > 0.0 for g in self._gain)
        ):
            raise ValueError(f'Plant gain must be 4 finite factors > 0, got {gain!r}')
        self.noise = noise if noise is not None else NoiseParameters.from_yaml()
        self._sensor = SensorNoise(self.noise.sigmas * scenario.noise_scale, seed)
        self._k = 0
        self._x = list(scenario.initial_x1) + list(scenario.initial_x2)
        self._f = [0.0, 0.0, 0.0, 0.0]
        self._u = [0.0, 0.0, 0.0, 0.0]
        h = self.dt / substeps
        self._h, self._hh, self._h6 = h, 0.5 * h, h / 6.0
        tc = thrusters.time_constant
        self._lag_half = math.exp(-0.5 * h / tc) if tc > 0.0 else 0.0
        self._lag_full = math.exp(-h / tc) if tc > 0.0 else 0.0
        self._breakpoints = scenario.breakpoints()
        self._varying = scenario.varying_intervals()
        self.efficiency = EfficiencyRamp()
        """The run-time thruster efficiency (set_efficiency), 1 until set."""
        self._refresh_at = 0.0
        self._refresh_inputs()

    # ------------------------------------------------------------------ time and inputs
    @property
    def k(self) -> int:
        """Sample index: the state is at t = k dt."""
        return self._k

    @property
    def t(self) -> float:
        """Return the simulation time of the current state, s (k dt, not an accumulated sum)."""
        return self._k * self.dt

    @property
    def done(self) -> bool:
        """Return True once t has reached the scenario's duration_s."""
        return self.t >= self.scenario.duration_s - TIME_EPS

    @property
    def command(self) -> np.ndarray:
        """Return the saturated command held over the last step, N."""
        return np.array(self._u)

    def _refresh_inputs(self) -> None:
        """Sample W, d and the true current at t_k; find when they may next change."""
        t = self.t
        sc = self.scenario
        self._w = sc.health_at(t)
        eff = self.efficiency
        if eff.active:  # never set: the scenario's W untouched (not even multiplied by 1)
            e1, e2, e3, e4 = eff.at(t)
            w1, w2, w3, w4 = self._w
            self._w = (w1 * e1, w2 * e2, w3 * e3, w4 * e4)
        self._d = sc.disturbance_at(t)
        self._w_array = np.array(self._w)
        self._d_array = np.array(self._d)
        self._current = sc.current_at(t)
        self._drift_terms = drift_terms(self._current.vx, self._current.vy, self.params)
        self._accel = self._stage_acceleration()
        if eff.varying(t) or any(a - TIME_EPS <= t < b - TIME_EPS for a, b in self._varying):
            self._refresh_at = t
            return
        later = [b for b in self._breakpoints if b - TIME_EPS > t]
        later += [b for b in eff.breakpoints() if b - TIME_EPS > t]
        self._refresh_at = min(later) - TIME_EPS if later else math.inf

    def set_efficiency(
        self, w: Sequence[float], ramp_s: float = 0.0, from_current: bool = False
    ) -> float:
        """
        Set the run-time thruster efficiency e: W(t) = scenario W(t) * e(t), per thruster.

        From the next sample t_(k+1) on (`from_current`: from the current one, before its truth is
        published): abrupt with ramp_s 0, else linear over ramp_s from the e in force then to w
        (rov_scenario.fault_injection.EfficiencyRamp). Return the time from which it acts, s.
        ValueError (the plant unchanged) unless w is 4 numbers in [0, 1] and ramp_s >= 0.
        """
        t = self.t if from_current else (self._k + 1) * self.dt
        self.efficiency.set(t, w, ramp_s)
        if from_current:
            self._refresh_inputs()
        else:
            self._refresh_at = min(self._refresh_at, t - TIME_EPS)
        return t

    # ------------------------------------------------------------------ dynamics
    def _stage_acceleration(self):
        """
        Return x2' of (2) at one RK4 stage for the inputs sampled at t_k.

        x2' of (2) at one RK4 stage, (x1, x2, delivered thrust W f) -> (x_dd, y_dd, psi_dd), for
        the inputs (d, current) sampled at t_k; made when they are sampled.
        """
        p = self.params
        inv_m, inv_j = 1.0 / p.p1, 1.0 / p.p6
        dx, dy, dm = self._d
        terms = self._drift_terms
        geometry = p.geometry_constants
        cos, sin = math.cos, math.sin

        def accel(
            x: float,
            y: float,
            psi: float,
            xd: float,
            yd: float,
            psid: float,
            g: tuple[float, float, float, float],
        ) -> tuple[float, float, float]:
            g1, g2, g3, g4 = g
            c, s = cos(psi), sin(psi)
            ax, ay, apsi = drift_trig(x, y, psi, xd, yd, psid, c, s, terms)
            tx, ty, mz = generalized_force_trig(c, s, g1, g2, g3, g4, geometry)
            return ax + (tx + dx) * inv_m, ay + (ty + dy) * inv_m, apsi + (mz + dm) * inv_j

        return accel

    def step(self, u_cmd: Sequence[float]) -> None:
        """
        Advance one sample dt with the 4 commanded thruster forces (N) held.

        Raises ValueError on a command that is not 4 finite numbers (the state is then
        unchanged).
        """
        try:
            if type(u_cmd) is np.ndarray and u_cmd.ndim == 1:
                u_cmd = u_cmd.tolist()
            u1, u2, u3, u4 = u_cmd
            u1, u2, u3, u4 = float(u1), float(u2), float(u3), float(u4)
        except (TypeError, ValueError):
            raise ValueError(f'thruster command must be 4 numbers (N), got {u_cmd!r}') from None
        if not (
            math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3) and math.isfinite(u4)
        ):
            raise ValueError(f'thruster command must be finite, got {[u1, u2, u3, u4]}')
        if self._gain is not None:
            g1, g2, g3, g4 = self._gain
            u1, u2, u3, u4 = u1 * g1, u2 * g2, u3 * g3, u4 * g4
        (a1, a2, a3, a4), (b1, b2, b3, b4) = self._limits
        u1 = b1 if u1 > b1 else (a1 if u1 < a1 else u1)
        u2 = b2 if u2 > b2 else (a2 if u2 < a2 else u2)
        u3 = b3 if u3 > b3 else (a3 if u3 < a3 else u3)
        u4 = b4 if u4 > b4 else (a4 if u4 < a4 else u4)
        self._u = [u1, u2, u3, u4]

        w1, w2, w3, w4 = self._w
        accel = self._accel
        eh, ef = self._lag_half, self._lag_full
        h, hh, h6 = self._h, self._hh, self._h6
        x, y, psi, xd, yd, psid = self._x
        f1, f2, f3, f4 = self._f
        for _ in range(self.substeps):
            # Delivered thrust W f at the stage times 0, h/2, h: f(s) = u + (f0 - u) e^{-s/T}.
            e1, e2, e3, e4 = f1 - u1, f2 - u2, f3 - u3, f4 - u4
            g0 = (w1 * f1, w2 * f2, w3 * f3, w4 * f4)
            gh = (
                w1 * (u1 + e1 * eh),
                w2 * (u2 + e2 * eh),
                w3 * (u3 + e3 * eh),
                w4 * (u4 + e4 * eh),
            )
            f1, f2, f3, f4 = u1 + e1 * ef, u2 + e2 * ef, u3 + e3 * ef, u4 + e4 * ef
            g1 = (w1 * f1, w2 * f2, w3 * f3, w4 * f4)
            a1x, a1y, a1p = accel(x, y, psi, xd, yd, psid, g0)
            v2x, v2y, v2p = xd + hh * a1x, yd + hh * a1y, psid + hh * a1p
            a2x, a2y, a2p = accel(x + hh * xd, y + hh * yd, psi + hh * psid, v2x, v2y, v2p, gh)
            v3x, v3y, v3p = xd + hh * a2x, yd + hh * a2y, psid + hh * a2p
            a3x, a3y, a3p = accel(x + hh * v2x, y + hh * v2y, psi + hh * v2p, v3x, v3y, v3p, gh)
            v4x, v4y, v4p = xd + h * a3x, yd + h * a3y, psid + h * a3p
            a4x, a4y, a4p = accel(x + h * v3x, y + h * v3y, psi + h * v3p, v4x, v4y, v4p, g1)
            x += h6 * (xd + 2.0 * v2x + 2.0 * v3x + v4x)
            y += h6 * (yd + 2.0 * v2y + 2.0 * v3y + v4y)
            psi += h6 * (psid + 2.0 * v2p + 2.0 * v3p + v4p)
            xd += h6 * (a1x + 2.0 * a2x + 2.0 * a3x + a4x)
            yd += h6 * (a1y + 2.0 * a2y + 2.0 * a3y + a4y)
            psid += h6 * (a1p + 2.0 * a2p + 2.0 * a3p + a4p)

        self._x = [x, y, psi, xd, yd, psid]
        self._f = [f1, f2, f3, f4]
        self._k += 1
        if self._k * self.dt >= self._refresh_at:
            self._refresh_inputs()

    # ------------------------------------------------------------------ outputs
    def measure(self) -> Measurement:
        """
        Return the noisy measured state at t.

        Seeded: the same seed and sample give the same noise.
        """
        n = self._sensor.sample(self._k)
        x = self._x
        return Measurement(
            self.t,
            np.array([x[0] + n[0], x[1] + n[1], x[2] + n[2]]),
            np.array([x[3] + n[3], x[4] + n[4], x[5] + n[5]]),
        )

    def truth(self) -> Truth:
        """Return the exact state at t and the inputs in effect over [t, t + dt)."""
        x = self._x
        return Truth(
            self.t,
            np.array(x[:3]),
            np.array(x[3:]),
            self._w_array.copy(),
            self._d_array.copy(),
            self._current,
            np.array(self._f),
        )
