"""
Calibration of the vehicle-dependent FDD numbers from closed-loop runs (issue 24).

    calibrate --vehicle bluerov2_heavy --seed 0 --out fdd_bluerov2_heavy.yaml

On one vehicle profile, with the plant's parameters drawn within +-plant_error of the profile's
(rov_sim.plant_error; the controller and the observer keep the profile's), it runs a
fault-free, a disturbance-only and a known-fault mission (config/calibration.yaml), exact and with
plant error, and derives, each by the rule of its function:

- observer rho (6)-(7) from the thrust bound (`thrust_bound_rho`), checked against the largest
  measured ||xi_eq||; gamma = gamma_ratio rho (`observer_gamma`);
- c1, c2 of (10) from the fault-free residuals over ||tau_c|| (`threshold_line`), with the
  detection margin of the disturbance and the fault runs;
- the AFD amplitude a of (11) from the thrust headroom at the mission's peak demand
  (`afd_amplitude`);
- c3 of (15) from the noise floor of r over forced AFD phases without a fault (`rayleigh_c3`,
  closed_loop --noise-floor's argument), with the isolation margin of the known fault;
- the identification's thruster lag = the profile's thrusters.time_constant; min_response_n and
  supervisor.rearm_rise_n follow a and c1 as fdd.yaml derives them for the paper;
- the sequential test's (CUSUM, rov_fdd.sequential_test) nuisance ridge from the thrust
  (`sequential_ridge_fraction`, the paper's 300 N of 3500 N), its floor from the fault-free
  projections and its threshold from the false-alarm budget of the fault-free runs, exact and with
  plant error (`sequential_floor`, `sequential_threshold`; the recorded runs replayed through the
  test, `sequential_replay`), with the disturbance runs' peaks and the known fault's delay as
  margins.

The result is a ROS 2 parameter file (`/**: ros__parameters:` with the fdd keys, each commented
with its unit, the measured value and the margin) that run_graph --params overlays.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any

import numpy as np
from ros_param_file import params_for_node

CONFIG_DIR = Path(__file__).with_name('config')
DEFAULT_CALIBRATION_FILE = CONFIG_DIR / 'calibration.yaml'
MISSION_DIR = CONFIG_DIR / 'calibration'
ROLES = ('fault_free', 'disturbance', 'fault')
DISABLED_C1 = 1.0e12
"""N; c1 while measuring: (10) never holds, the runs have no AFD phase unless forced."""


C2_FLOOR = 1.0e-3
"""N/N; c2 when the lowest line is flat: the detector needs c2 > 0 (0.1 % of ||tau_c||)."""


class CalibrationError(ValueError):
    """Bad calibration input (a one-line message)."""


# ------------------------------------------------------------------ rules (pure functions)
def round_up(value: float, digits: int = 2) -> float:
    """Return value rounded up to `digits` significant digits (a bound stays a bound)."""
    if not (math.isfinite(value) and value > 0.0):
        raise CalibrationError(f'cannot round up {value!r}: expected a finite number > 0')
    scale = 10.0 ** (math.floor(math.log10(value)) - digits + 1)
    return float(round(math.ceil(value / scale - 1e-9) * scale, 12))


def thrust_bound_rho(inv_mass: np.ndarray, b_alpha: np.ndarray, thrust_max: float) -> float:
    """
    Return the bound of ||M^-1 (tau - tau_c)||_2 of section 3 from the thrust alone.

    tau - tau_c = B(psi) (W u - W_hat u_c) with every |u_i| <= thrust_max, so each of the 4
    entries is at most 2 thrust_max and ||.||_2 <= 4 thrust_max; ||M^-1 B(psi)||_2 =
    ||M^-1 B_alpha||_2 (the rotation commutes with M^-1 = diag(1/p1, 1/p1, 1/p6)). fdd.yaml's
    derivation for the paper: 4.24e-4 * 4 * 3500 N = 5.94.
    """
    gain = float(np.linalg.norm(np.diag(inv_mass) @ np.asarray(b_alpha, float), 2))
    return gain * 4.0 * float(thrust_max)


def observer_gamma(rho: float, ratio: float) -> list[float]:
    """Return gamma_1, gamma_3, gamma_5 of (7): ratio * rho each, rounded up (2 digits)."""
    return [round_up(ratio * rho)] * 3


def _upper_front(n: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points not dominated by one with a larger residual at no larger demand, by demand."""
    order = np.lexsort((-e, n))
    n, e = n[order], e[order]
    keep = e > np.concatenate(([-np.inf], np.maximum.accumulate(e)[:-1]))
    return n[keep], e[keep]


def threshold_line(residual, demand, margin: float, demand_ref: float) -> tuple[float, float]:
    """
    Return (c1, c2) of (10): c1 + c2 ||tau_c|| >= margin ||Xi xi_eq|| on every sample given.

    Of all such lines with c1, c2 >= 0, the one lowest at the demand demand_ref (the fault-free
    mission's median ||tau_c||): its slope is that of the upper hull of the points (||tau_c||,
    margin ||Xi xi_eq||) at demand_ref (0 when the hull falls there).
    """
    e = margin * np.asarray(residual, dtype=float).ravel()
    n = np.asarray(demand, dtype=float).ravel()
    if e.size == 0 or e.shape != n.shape or not (np.all(np.isfinite(e)) and np.all(n >= 0.0)):
        raise CalibrationError('threshold_line: need as many finite residuals as demands >= 0')
    fn, fe = _upper_front(n, e)
    slopes = {0.0}
    hull: list[tuple[float, float]] = []
    for p in zip(fn.tolist(), fe.tolist()):  # upper hull, left to right (monotone chain)
        while len(hull) >= 2:
            (x1, y1), (x2, y2) = hull[-2], hull[-1]
            if (x2 - x1) * (p[1] - y1) - (y2 - y1) * (p[0] - x1) >= 0.0:
                hull.pop()
            else:
                break
        hull.append(p)
    for (x1, y1), (x2, y2) in zip(hull, hull[1:]):
        if x2 > x1 and y2 > y1:
            slopes.add((y2 - y1) / (x2 - x1))
    best = None
    for c2 in sorted(slopes):
        c1 = max(0.0, float(np.max(e - c2 * n)))
        cost = c1 + c2 * demand_ref
        if best is None or cost < best[0] - 1e-12:
            best = (cost, c1, c2)
    assert best is not None
    return best[1], best[2]


def threshold_ratio(residual, demand, c1: float, c2: float) -> np.ndarray:
    """Return ||Xi xi_eq|| / (c1 + c2 ||tau_c||) per sample: > 1 where (10) holds."""
    return np.asarray(residual, float) / (c1 + c2 * np.asarray(demand, float))


def afd_amplitude(u_max: float, peak_demand: float, fraction: float) -> float:
    """
    Return a of (11): fraction * (u_max - peak |u_i|), rounded down to 2 significant digits.

    u_aux adds +-a to every healthy thruster; with a within the headroom at the mission's peak
    demand, u_c + u_aux stays inside the saturation wherever the hold is.
    """
    headroom = float(u_max) - float(peak_demand)
    if not (headroom > 0.0 and 0.0 < fraction <= 1.0):
        raise CalibrationError(
            f'no thrust headroom for the AFD: peak demand {peak_demand:.3g} N of u_max '
            f'{u_max:.3g} N (fraction {fraction})'
        )
    a = fraction * headroom
    scale = 10.0 ** (math.floor(math.log10(a)) - 1)
    return float(round(math.floor(a / scale + 1e-9) * scale, 12))


def rayleigh_c3(r, false_alarm: float) -> tuple[list[float], float]:
    """c3 of (15) from the noise floor r (closed_loop.rayleigh_c3), rounded up to 2 digits."""
    from rov_eval.closed_loop import rayleigh_c3 as fit

    scale, c3 = fit(r, false_alarm)
    return scale, round_up(c3)


def sequential_replay(test, replay: dict[str, np.ndarray], xi_scale) -> tuple[np.ndarray, ...]:
    """
    Feed a recorded run (Trace.replay, (10) off: no phase) through a sequential test.

    Return per sample t, the statistic max_i C_i and max_i z_i (N). The test's inputs are the
    closed loop's (Xi xi_eq, the measured heading, u, W_hat = I): without an alarm fed back and
    without a phase the replay is the closed loop's test itself.
    """
    test.reset()
    t, xi_eq = replay['t'], np.asarray(replay['xi_eq'], float) * np.asarray(xi_scale, float)
    stat, z = np.zeros(t.shape[0]), np.zeros(t.shape[0])
    for k in range(t.shape[0]):
        psi = float(replay['psi'][k])
        test.step(float(t[k]), xi_eq[k].tolist(), psi, replay['u'][k], [1.0] * 4)
        stat[k], z[k] = test.statistic, max(test.z)
    return t, stat, z


def sequential_floor(z, quantile: float) -> float:
    """floor_n: the `quantile` of max_i z_i on fault-free samples (N), rounded up (2 digits)."""
    return round_up(max(float(np.quantile(np.asarray(z, float), quantile)), 1e-9))


def sequential_threshold(peak: float, floor_n: float, margin: float, min_alarm_s: float) -> float:
    """threshold_ns: margin x the largest fault-free statistic, at least floor_n min_alarm_s."""
    return round_up(max(margin * float(peak), floor_n * min_alarm_s))


# ------------------------------------------------------------------ settings
@dataclass
class Settings:
    """config/calibration.yaml."""

    seeds: int
    plant_error: float
    threshold_margin: float
    rho_margin: float
    gamma_ratio: float
    afd_headroom_fraction: float
    min_response_fraction: float
    false_alarm: float
    sequential_seeds: int
    sequential_ridge_fraction: float
    sequential_floor_quantile: float
    sequential_margin: float
    sequential_min_alarm_s: float
    missions: dict[str, dict[str, Any]] = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path = DEFAULT_CALIBRATION_FILE) -> 'Settings':
        p = params_for_node(path)
        missions: dict[str, dict[str, Any]] = {}
        for key, value in p.items():
            if key.startswith('missions.'):
                _, profile, name = key.split('.', 2)
                missions.setdefault(profile, {})[name] = value
        names = [f for f in cls.__dataclass_fields__ if f != 'missions']
        missing = [n for n in names if n not in p] + (
            [] if 'default' in missions else ['missions.default']
        )
        if missing:
            raise CalibrationError(f'{path}: missing {", ".join(missing)}')
        values: dict[str, Any] = {}
        for n in names:
            v = p[n]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise CalibrationError(f'{path}: {n} must be a number, got {v!r}')
            values[n] = int(v) if n in ('seeds', 'sequential_seeds') else float(v)
        for n in ('seeds', 'sequential_seeds'):
            if values[n] < 1:
                raise CalibrationError(f'{path}: {n} must be >= 1, got {values[n]}')
        if not 0.0 < values['sequential_floor_quantile'] < 1.0:
            raise CalibrationError(f'{path}: sequential_floor_quantile must be in (0, 1)')
        return cls(**values, missions=missions)

    def missions_for(self, vehicle: str) -> dict[str, Any]:
        """Return a profile's missions (its own, else `default`), scenario paths resolved."""
        m = dict(self.missions.get(vehicle, self.missions['default']))
        for role in ROLES:
            if role not in m:
                raise CalibrationError(f'calibration missions for {vehicle}: no {role} mission')
            name = str(m[role])
            m[role] = str(MISSION_DIR / name) if name.endswith('.yaml') else name
        return m


# ------------------------------------------------------------------ measured runs
@dataclass
class Trace:
    """What the rules read of a recorded run (t > warmup): ||Xi xi_eq||, ||tau_c||, u, xi_eq."""

    t: np.ndarray
    residual: np.ndarray
    demand: np.ndarray
    u: np.ndarray
    xi_eq: np.ndarray
    phase: np.ndarray
    summary: dict
    replay: dict[str, np.ndarray] = field(default_factory=dict)
    """The whole run from t = 0 (t, xi_eq, psi measured, u) for the sequential test's replay."""

    @classmethod
    def of(cls, summary: dict, warmup_s: float) -> 'Trace':
        tr = summary.pop('trace')
        t = np.asarray(tr['t'], float)
        keep = t >= warmup_s
        tau_c = np.array([row[3] for row in tr['detector_input']], float)
        u, xi_eq = np.asarray(tr['u'], float), np.asarray(tr['xi_eq'], float)
        psi = np.array([row[1][2] for row in tr['detector_input']], float)
        return cls(
            t[keep],
            np.asarray(tr['norm'], float)[keep],
            np.linalg.norm(tau_c, axis=1)[keep],
            u[keep],
            xi_eq[keep],
            np.asarray(tr['phase'])[keep],
            summary,
            {'t': t, 'xi_eq': xi_eq, 'psi': psi, 'u': u},
        )


def event_window(scenario) -> tuple[float, float]:
    """[start, end) s of a scenario's disturbance or first fault (the samples it may raise)."""
    starts = [c.t_start for c in scenario.current_changes] + [f.t for f in scenario.faults]
    starts += [d.t_start for d in scenario.disturbances]
    if not starts:
        return math.inf, math.inf
    return min(starts), scenario.duration_s


def _format(value: Any) -> str:
    from rov_bringup.graph import ros_argument

    return ros_argument('x', value).split(':=', 1)[1]


def vehicle_numbers(vehicle: str) -> dict[str, Any]:
    """Return the profile's file, model, thrusters and the largest thrust of a thruster (N)."""
    from rov_bringup.graph import vehicle_profile
    from rov_model.model import ModelParameters, ThrusterParameters

    try:
        path = vehicle_profile(vehicle)
    except ValueError as exc:
        raise CalibrationError(str(exc)) from None
    model = ModelParameters.from_yaml(path)
    thrusters = ThrusterParameters.from_yaml(path)
    raw = params_for_node(path)
    limits = [
        abs(float(v))
        for k in ('thrust_limits.u_min', 'thrust_limits.u_max')
        for v in raw.get(k, [])
    ]
    return {
        'path': path,
        'model': model,
        'thrusters': thrusters,
        'thrust_max': max([thrusters.u_max] + limits),
    }


class _Calibration:
    """One calibration on a profile: its missions, the runs, and each rule's step as a method."""

    def __init__(
        self,
        vehicle: str,
        seed: int,
        settings: Settings,
        base_params: dict[str, Any],
        plant_error: float | None,
        progress: Callable[[str], None] | None,
        odom_rate: float | None = None,
    ) -> None:
        from rov_scenario.scenario import load_scenario

        self.say = progress or (lambda _msg: None)
        self.vehicle, self.seed, self.settings = vehicle, seed, settings
        self.odom_rate = odom_rate  # Hz; None: every physics step (fdd.rate_hz)
        self.veh = vehicle_numbers(vehicle)
        self.model, self.thrusters = self.veh['model'], self.veh['thrusters']
        self.bound = settings.plant_error if plant_error is None else float(plant_error)
        self.plants = (None, self.bound) if self.bound > 0.0 else (None,)
        self.missions = settings.missions_for(vehicle)
        self.scenarios = {role: load_scenario(self.missions[role]) for role in ROLES}
        self.seeds = range(seed, seed + settings.seeds)
        self.warmup = float(base_params['detection.warmup_s'])
        self.rows: list[tuple] = []
        self.values: dict[str, Any] = {}
        self.p = dict(base_params)  # the parameters of the next runs
        # the site's nominal current: the missions' (what the control law is told)
        cur = self.scenarios['fault_free'].nominal_current
        self.values['fdd.current_estimate'] = [float(cur.vx), float(cur.vy)]
        self.p['fdd.current_estimate'] = self.values['fdd.current_estimate']

    def runs(
        self,
        role: str,
        plant: float | None,
        forced: tuple = (),
        record: bool = True,
        seeds: range | None = None,
    ) -> Iterator[tuple[int, Any]]:
        """Run a mission on each seed with the current parameters; yield (seed, Trace/summary)."""
        from rov_eval.closed_loop import run

        for s in self.seeds if seeds is None else seeds:
            out = run(
                self.scenarios[role],
                s,
                self.p,
                record=record,
                forced_afd=forced,
                vehicle=self.vehicle,
                plant_error=plant,
                odom_rate=self.odom_rate,
            )
            yield s, (Trace.of(out, self.warmup) if record else out)

    def observer_bound(self) -> None:
        """Set rho from the thrust bound and gamma = gamma_ratio rho (section 3, (7)); (10) off."""
        from rov_model.model import inertia_matrix, thruster_geometry

        inv_mass = 1.0 / inertia_matrix(self.model).diagonal()
        geometry = thruster_geometry(self.model)
        self.rho_bound = thrust_bound_rho(inv_mass, geometry, self.veh['thrust_max'])
        self.rho = round_up(self.rho_bound)
        self.gamma = observer_gamma(self.rho, self.settings.gamma_ratio)
        self.p.update(
            {'observer.rho': self.rho, 'observer.gamma': self.gamma, 'detection.c1': DISABLED_C1}
        )

    def record(self) -> None:
        """Record the fault-free, disturbance and known-fault runs, exact and with plant error."""
        self.recorded: dict[tuple, Trace] = {}
        for role in ROLES:
            for plant in self.plants:
                self.say(f'{role} runs, plant error {plant or 0:g}')
                for s, tr in self.runs(role, plant):
                    self.recorded[(role, plant, s)] = tr

    def observer(self) -> None:
        """Raise rho to rho_margin x the largest measured ||xi_eq|| if below it; the rows."""
        settings = self.settings
        xi_max = max(
            float(np.max(np.linalg.norm(tr.xi_eq, axis=1))) for tr in self.recorded.values()
        )
        if self.rho < settings.rho_margin * xi_max:
            self.rho = round_up(settings.rho_margin * xi_max)
            self.gamma = observer_gamma(self.rho, settings.gamma_ratio)
        rho, gamma = self.rho, self.gamma
        self.values['observer.rho'], self.values['observer.gamma'] = rho, gamma
        self.rows.append(
            (
                'observer.rho',
                rho,
                'm/s^2 (rad/s^2)',
                f'max ||xi_eq|| {xi_max:.3g}',
                f'x{rho / xi_max:.1f}',
                f'thrust bound ||M^-1 B_alpha|| 4 u_max = {self.rho_bound:.4g}',
            )
        )
        self.rows.append(
            (
                'observer.gamma',
                gamma,
                'm/s^2 (rad/s^2)',
                '-',
                '-',
                f'{settings.gamma_ratio:.3g} rho (paper profile 1.0 / 6.0)',
            )
        )

    def _quiet_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ||Xi xi_eq|| and ||tau_c|| of every recorded run before its event."""
        quiet_e, quiet_n = [], []
        for (role, _plant, _s), tr in self.recorded.items():
            start, _ = event_window(self.scenarios[role])
            before = tr.t < start
            quiet_e.append(tr.residual[before])
            quiet_n.append(tr.demand[before])
        return np.concatenate(quiet_e), np.concatenate(quiet_n)

    def _detection_margins(self, c1: float, c2: float) -> str:
        """Return the smallest threshold ratio in the event window of each event run."""
        detect = {}
        for role in ('disturbance', 'fault'):
            start, end = event_window(self.scenarios[role])
            for plant in self.plants:
                ratios = []
                for s in self.seeds:
                    tr = self.recorded[(role, plant, s)]
                    inside = (tr.t >= start) & (tr.t < end)
                    ratio = threshold_ratio(tr.residual[inside], tr.demand[inside], c1, c2)
                    ratios.append(float(np.max(ratio)))
                detect[(role, plant)] = min(ratios)
        return ', '.join(
            f'{role} {"plant error" if plant else "exact"} x{v:.2f}'
            for (role, plant), v in detect.items()
        )

    def detection(self) -> None:
        """Set c1, c2 of (10) from the fault-free residuals; the rows with the margins."""
        e_ff, n_ff = self._quiet_samples()
        margin = self.settings.threshold_margin
        demand_ref = float(np.median(n_ff))
        c1, c2 = threshold_line(e_ff, n_ff, margin, demand_ref)
        c1, c2 = round_up(max(c1, 1e-9)), (round_up(c2) if c2 > 0.0 else C2_FLOOR)
        self.c1 = c1
        self.values['detection.c1'], self.values['detection.c2'] = c1, c2
        ff_ratio = float(np.max(threshold_ratio(e_ff, n_ff, c1, c2)))
        det_text = self._detection_margins(c1, c2)
        self.rows.append(
            (
                'detection.c1',
                c1,
                'N',
                f'max fault-free ||Xi xi_eq|| {e_ff.max():.3g} N',
                f'threshold >= x{1 / ff_ratio:.2f} residual; detection {det_text}',
                f'lowest line over {margin:g} x residual at ||tau_c|| = {demand_ref:.3g} N',
            )
        )
        self.rows.append(
            (
                'detection.c2',
                c2,
                'N/N',
                f'||tau_c|| median {demand_ref:.3g}, max {n_ff.max():.3g} N',
                '(with c1)',
                'slope of that line',
            )
        )

    def _sequential_runs(self) -> tuple[list, list]:
        """Return the fault-free traces (every plant; more seeds with plant error), the others."""
        free = [tr for (role, _p, _s), tr in self.recorded.items() if role == 'fault_free']
        if self.bound > 0.0:
            n = self.settings.sequential_seeds
            extra = range(self.seeds.stop, self.seeds.stop + n)
            self.say(f'sequential test: {n} more fault-free runs, plant error {self.bound:g}')
            free += [tr for _s, tr in self.runs('fault_free', self.bound, seeds=extra)]
        events = [(k, tr) for k, tr in self.recorded.items() if k[0] != 'fault_free']
        return free, events

    def sequential(self) -> None:
        """Set the CUSUM's ridge, floor and threshold (rov_fdd.sequential_test) by their rules."""
        from rov_fdd.config import build_detector, build_sequential_test

        settings, values = self.settings, self.values
        spread = round_up(settings.sequential_ridge_fraction * self.veh['thrust_max'])
        p = {**self.p, 'sequential.test': 'cusum', 'sequential.nuisance_spread_n': spread}
        p['sequential.threshold_ns'] = DISABLED_C1  # never alarms: the runs are (10)'s, off
        bounds = self.thrusters.bounds
        test = build_sequential_test(p, self.model, (bounds.lower, bounds.upper))
        assert test is not None  # sequential.test cusum
        xi = build_detector(p, self.model).xi_scale
        free, events = self._sequential_runs()
        counts = [sequential_replay(test, tr.replay, xi) for tr in free]
        z = np.concatenate([zk[tk >= tk[0] + self.warmup] for tk, _s, zk in counts])
        floor = sequential_floor(z, settings.sequential_floor_quantile)
        test.floor_n = floor
        peaks = []
        for tr in free:
            tk, stat, _z = sequential_replay(test, tr.replay, xi)
            peaks.append(float(np.max(stat[tk >= tk[0] + self.warmup])))
        threshold = sequential_threshold(
            max(peaks), floor, settings.sequential_margin, settings.sequential_min_alarm_s
        )
        values['sequential.nuisance_spread_n'] = spread
        values['sequential.floor_n'] = floor
        values['sequential.threshold_ns'] = threshold
        test.threshold_ns = threshold
        self.seq_z, self.seq_peaks, self.seq_runs = z, peaks, len(free)
        self.seq_events = self._sequential_events(test, xi, events)

    def _sequential_events(self, test, xi, events: list) -> str:
        """Return the statistic over the threshold on the event runs: peak ratio, fault delay."""
        out: dict[tuple, list[float]] = {}
        fault_t = self.scenarios['fault'].faults[0].t
        for (role, plant, _s), tr in events:
            tk, stat, _z = sequential_replay(test, tr.replay, xi)
            start, _end = event_window(self.scenarios[role])
            after = tk >= start
            if role == 'fault':
                over = tk[after & (stat > test.threshold_ns)]
                out.setdefault((role, plant), []).append(
                    float(over[0] - fault_t) if over.size else math.inf
                )
            else:
                peak = float(np.max(stat[after])) if after.any() else 0.0
                out.setdefault((role, plant), []).append(peak / test.threshold_ns)
        parts = []
        for (role, plant), v in out.items():
            kind = 'plant error' if plant else 'exact'
            if role == 'fault':
                parts.append(f'fault {kind} delay {", ".join(f"{d:.1f}" for d in v)} s')
            else:
                parts.append(f'{role} {kind} peak x{min(v):.2f}-x{max(v):.2f}')
        return '; '.join(parts)

    def sequential_rows(self) -> None:
        """Append the rows of the sequential test's three keys."""
        settings, values = self.settings, self.values
        floor, threshold = values['sequential.floor_n'], values['sequential.threshold_ns']
        z, peak = self.seq_z, max(self.seq_peaks)
        self.rows.append(
            (
                'sequential.nuisance_spread_n',
                values['sequential.nuisance_spread_n'],
                'N (N m)',
                f'largest thrust of a thruster {self.veh["thrust_max"]:.3g} N',
                '-',
                f'{settings.sequential_ridge_fraction:.4g} x the largest thrust '
                '(fdd.yaml: 300 N of 3500 N)',
            )
        )
        self.rows.append(
            (
                'sequential.floor_n',
                floor,
                'N',
                f'{self.seq_runs} fault-free runs: max_i z_i median {np.median(z):.3g}, '
                f'max {np.max(z):.3g} N',
                f'{np.mean(z <= floor) * 100:.1f} % of samples under it',
                f'quantile {settings.sequential_floor_quantile:g} of max_i z_i, fault-free',
            )
        )
        self.rows.append(
            (
                'sequential.threshold_ns',
                threshold,
                'N s',
                f'largest fault-free statistic {peak:.3g} N s (per run max '
                f'{", ".join(f"{v:.3g}" for v in sorted(self.seq_peaks)[-3:])})',
                f'x{threshold / max(peak, 1e-9):.2f} fault-free; {self.seq_events}',
                f'{settings.sequential_margin:g} x largest fault-free statistic, at least '
                f'floor_n x {settings.sequential_min_alarm_s:g} s',
            )
        )

    def afd(self) -> None:
        """Set a of (11) from the headroom at the peak demand (exact plant), and the keys of a."""
        recorded, values, thrusters = self.recorded, self.values, self.thrusters
        self.peak = max(
            float(np.max(np.abs(recorded[('fault_free', None, s)].u))) for s in self.seeds
        )
        a = afd_amplitude(thrusters.u_max, self.peak, self.settings.afd_headroom_fraction)
        values['afd.amplitude_n'] = a
        values['identification.min_response_n'] = round_up(self.settings.min_response_fraction * a)
        values['supervisor.rearm_rise_n'] = self.c1
        values['identification.thruster_time_constant_s'] = float(thrusters.time_constant)
        self.p.update(values)

    def noise_floor(self) -> None:
        """Set c3 from r of forced AFD phases on the fault-free and disturbance missions."""
        r_rows, u_afd = [], 0.0
        for role, key in (
            ('fault_free', 'forced_afd_fault_free'),
            ('disturbance', 'forced_afd_disturbance'),
        ):
            for plant in self.plants:
                self.say(f'noise floor: {role}, plant error {plant or 0:g}')
                for _s, tr in self.runs(role, plant, tuple(self.missions[key])):
                    r_rows += [
                        ph['r'] for ph in tr.summary['afd_phases'] if np.all(np.isfinite(ph['r']))
                    ]
                    busy = tr.phase != 'nominal'
                    if busy.any():
                        u_afd = max(u_afd, float(np.max(np.abs(tr.u[busy]))))
        self.scale, self.c3 = rayleigh_c3(r_rows, self.settings.false_alarm)
        self.r_rows, self.u_afd, self.r_max = r_rows, u_afd, float(np.max(r_rows))
        self.values['isolation.c3'] = self.c3
        self.p['isolation.c3'] = self.c3

    def known_fault(self) -> None:
        """Isolate the known fault with forced AFD phases: r / c3 and the W_hat error."""
        fault = self.scenarios['fault'].faults[0]
        self.iso, self.w_err = [], []
        for plant in self.plants:
            self.say(f'known fault: forced AFD, plant error {plant or 0:g}')
            for _s, tr in self.runs('fault', plant, tuple(self.missions['forced_afd_fault'])):
                after = [ph for ph in tr.summary['afd_phases'] if ph['t_start'] >= fault.t]
                if after:
                    ph = after[0]
                    self.iso.append(max(ph['r']) / self.c3)
                    self.w_err.append(
                        abs(ph['w_hat'][fault.thruster - 1] - fault.w)
                        if ph['isolated_thruster'] == fault.thruster
                        else math.inf
                    )

    def isolation_rows(self) -> None:
        """Append the rows of the AFD, isolation, identification and site keys."""
        settings, thrusters, values, c3 = self.settings, self.thrusters, self.values, self.c3
        self.rows.append(
            (
                'afd.amplitude_n',
                values['afd.amplitude_n'],
                'N',
                f'peak |u_i| {self.peak:.3g} N of u_max '
                f'{thrusters.u_max:.3g} N; |u_c + u_aux| <= {self.u_afd:.3g} N in AFD',
                f'headroom left x{thrusters.u_max / max(self.u_afd, 1e-9):.2f}',
                f'{settings.afd_headroom_fraction:g} x headroom',
            )
        )
        self.rows.append(
            (
                'isolation.c3',
                c3,
                'm/s (rad/s)',
                f'{len(self.r_rows)} windows: max r {self.r_max:.3g}, '
                f'Rayleigh s_max {max(self.scale):.3g}',
                f'x{c3 / self.r_max:.2f} noise max; '
                f'known fault r/c3 min x{min(self.iso, default=0):.2f}',
                f'P_FA {settings.false_alarm:g} per phase',
            )
        )
        self.rows.append(
            (
                'identification.thruster_time_constant_s',
                thrusters.time_constant,
                's',
                'profile thrusters.time_constant',
                '-',
                f"the profile (the plant's drawn within +-{self.bound * 100:g} %)",
            )
        )
        self.rows.append(
            (
                'identification.min_response_n',
                values['identification.min_response_n'],
                'N',
                '-',
                '-',
                f'{settings.min_response_fraction:g} a (fdd.yaml: 20 N of 500 N)',
            )
        )
        self.rows.append(
            ('supervisor.rearm_rise_n', self.c1, 'N', '-', '-', 'c1 (fdd.yaml: c1 of Table 1)')
        )
        self.rows.append(
            (
                'fdd.current_estimate',
                values['fdd.current_estimate'],
                'm/s',
                'missions nominal current',
                '-',
                'the site (calibration missions)',
            )
        )

    def checks(self) -> list[tuple]:
        """Run the calibrated FDD on the three missions, (10) armed: each run's AFD phases."""
        checks = []
        for role in ROLES:
            for plant in self.plants:
                self.say(f'check: {role}, plant error {plant or 0:g}')
                for s, out in self.runs(role, plant, record=False):
                    phases = [
                        (
                            ph['decision'],
                            ph['isolated_thruster'],
                            [round(w, 3) for w in ph['w_hat']],
                        )
                        for ph in out['afd_phases']
                    ]
                    checks.append((role, plant, s, phases))
        return checks


def calibrate(
    vehicle: str,
    seed: int,
    settings: Settings,
    base_params: dict[str, Any],
    plant_error: float | None = None,
    progress: Callable[[str], None] | None = None,
    odom_rate: float | None = None,
) -> dict[str, Any]:
    """
    Run the calibration on a profile; return {'values': {fdd key: value}, 'rows': table rows, ...}.

    Each row: (key, value, unit, measured, margin, rule). plant_error None: the settings'.
    odom_rate: the odometry rate of the runs, Hz (run_graph --odom-rate; None: fdd.rate_hz).
    """
    cal = _Calibration(vehicle, seed, settings, base_params, plant_error, progress, odom_rate)
    cal.observer_bound()
    cal.record()  # (10) disabled
    cal.observer()
    cal.detection()
    cal.sequential()
    cal.sequential_rows()
    cal.afd()
    cal.noise_floor()
    cal.known_fault()
    cal.isolation_rows()
    checks = cal.checks()
    return {
        'vehicle': vehicle,
        'vehicle_file': cal.veh['path'],
        'seed': seed,
        'seeds': list(cal.seeds),
        'plant_error': cal.bound,
        'odom_rate': odom_rate,
        'missions': cal.missions,
        'values': cal.values,
        'rows': cal.rows,
        'identification_error': cal.w_err,
        'checks': checks,
    }


# ------------------------------------------------------------------ output
SECTIONS = (
    'fdd',
    'observer',
    'detection',
    'afd',
    'isolation',
    'identification',
    'supervisor',
    'sequential',
)


def _odometry_text(result: dict[str, Any]) -> str:
    """Return 'odometry N Hz; ' of a calibration at a given odometry rate ('' at fdd.rate_hz)."""
    rate = result.get('odom_rate')
    return '' if rate is None else f'odometry {rate:g} Hz; '


def param_file_text(result: dict[str, Any], source: str) -> str:
    """Return the ROS 2 parameter file of a calibration: /**: ros__parameters: the fdd keys."""
    notes = {row[0]: row for row in result['rows']}
    lines = [
        f'# FDD numbers of vehicle profile `{result["vehicle"]}` (run_graph --params this file:',
        '# it overlays config/fdd.yaml). ROS 2 parameter format. Each value: unit; the measured',
        '# value; the margin; the rule (rov_eval/calibration.py).',
        f'# Source: {source}',
        f'# Plant/model error of the calibration runs: +-{result["plant_error"] * 100:g} %; '
        + _odometry_text(result)
        + f'seeds {result["seeds"][0]}..{result["seeds"][-1]}; missions '
        + ', '.join(f'{r} {Path(str(result["missions"][r])).stem}' for r in ROLES)
        + '.',
        '/**:',
        '  ros__parameters:',
    ]
    for section in SECTIONS:
        keys = [k for k in result['values'] if k.split('.', 1)[0] == section]
        if not keys:
            continue
        lines.append(f'    {section}:')
        for key in keys:
            _, value, unit, measured, margin, rule = notes[key]
            lines.append(f'      # {unit}; {rule}; measured: {measured}; margin: {margin}')
            lines.append(f'      {key.split(".", 1)[1]}: {_format(result["values"][key])}')
    return '\n'.join(lines) + '\n'


def format_table(result: dict[str, Any]) -> str:
    """Return the calibration table (key, value, unit, measured, margin) and the check runs."""
    out = [
        f'calibration of {result["vehicle"]} (plant error +-{result["plant_error"] * 100:g} %, '
        + _odometry_text(result)
        + f'seeds {result["seeds"][0]}..{result["seeds"][-1]})',
        f'{"parameter":42s} {"value":>14s}  unit            measured | margin | rule',
    ]
    for key, value, unit, measured, margin, rule in result['rows']:
        text = _format(value)
        out.append(f'{key:42s} {text:>14s}  {unit:15s} {measured} | {margin} | {rule}')
    if result['identification_error']:
        out.append(
            f'known fault, forced AFD: max |w_hat - w| {max(result["identification_error"]):.3f}'
        )
    out.append('check runs with these numbers, (10) armed:')
    for role, plant, s, phases in result['checks']:
        text = '; '.join(f'{d} thruster {i} W_hat {w}' for d, i, w in phases) or 'no AFD phase'
        out.append(f'  {role:11s} {"plant error" if plant else "exact":11s} seed {s}: {text}')
    return '\n'.join(out)


def main(argv=None) -> int:
    import argparse
    import datetime
    import sys

    from ros_param_file import ParamFileError
    from rov_fdd.config import DEFAULT_FDD_FILE, load_fdd_params
    from rov_scenario.scenario import ScenarioError

    ap = argparse.ArgumentParser(prog='calibrate', description=__doc__.split('\n')[1])
    ap.add_argument(
        '--vehicle',
        default='paper',
        help='vehicle profile: a bundled name (paper, bluerov2_heavy) or a YAML file',
    )
    ap.add_argument('--seed', type=int, default=0, help='first seed of the runs (default 0)')
    ap.add_argument(
        '--plant-error',
        type=float,
        help="plant/model error bound (default: calibration.yaml's plant_error)",
    )
    ap.add_argument(
        '--odom-rate',
        type=float,
        metavar='HZ',
        help='odometry rate of the calibration runs, Hz, as run_graph --odom-rate (default: '
        "every physics step, fdd.yaml's rate_hz); it must divide that rate",
    )
    ap.add_argument(
        '--settings',
        default=str(DEFAULT_CALIBRATION_FILE),
        help='calibration settings (default config/calibration.yaml)',
    )
    ap.add_argument(
        '--params',
        default=str(DEFAULT_FDD_FILE),
        help='the FDD parameters calibrated on (default config/fdd.yaml)',
    )
    ap.add_argument('--out', type=Path, help='write the parameter file here')
    ap.add_argument('--quiet', action='store_true', help='no progress on stderr')
    a = ap.parse_args(argv)
    try:
        if a.plant_error is not None and not 0.0 <= a.plant_error < 1.0:
            raise CalibrationError(f'--plant-error must be in [0, 1), got {a.plant_error}')
        settings = Settings.load(a.settings)
        result = calibrate(
            a.vehicle,
            a.seed,
            settings,
            load_fdd_params(a.params),
            a.plant_error,
            None if a.quiet else (lambda m: print(f'  {m}', file=sys.stderr, flush=True)),
            a.odom_rate,
        )
    except (CalibrationError, ScenarioError, ParamFileError, ValueError) as exc:
        print(f'calibrate: {exc}', file=sys.stderr)
        return 2
    print(format_table(result))
    if a.out:
        pe = '' if a.plant_error is None else f' --plant-error {a.plant_error:g}'
        pe += '' if a.odom_rate is None else f' --odom-rate {a.odom_rate:g}'
        source = (
            f'calibration run: scripts/calibrate.py --vehicle {a.vehicle} --seed {a.seed}'
            f'{pe}, {datetime.date.today().isoformat()}'
        )
        a.out.write_text(param_file_text(result, source))
        print(f'calibrate: wrote {a.out}', file=sys.stderr)
    return 0
