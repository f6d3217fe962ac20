"""
Plant + controller + FDD chain in pure Python (no middleware), one scenario, deterministic.

The same per-step data flow as the lockstep graph (docs/ARCHITECTURE.md):
  1. the plant's measurement at t_k (sim -> /rov/odom);
  2. the controller applies the supervisor's newest command answering a step <= k-L (hold/release,
     AFD window, and the W_hat published with it), L = controller.yaml `supervisor_lag_steps` as
     the controller node does (L = 1: the previous step), then computes u_k and tau_c_k (->
     /rov/wrench/cmd, /rov/thrusters/cmd);
  3. the detector pairs (t_k, x_k, tau_c_k) -> residual_k (-> /rov/fdd/residual);
  4. the isolator records sample k (velocities, psi, u_k, tau_c_k, xi_eq_k) for the phase the
     supervisor announced, and at the first t_k >= t0 + Delta t returns the isolation result;
  5. the supervisor runs on residual_k (deferring in the deciding phase until the isolation
     result) and answers with command_k (-> /rov/fdd/command), plus a new W_hat after a fault;
  6. the plant integrates u_k over [t_k, t_k+1).

Prints the AFD phases (t_detect, t_start, t_end, decision, r, isolated thruster, W_hat) and the
tracking RMS. `--json` writes the same as summary.json's keys (plus per-phase details).

    .venv/bin/python scripts/closed_loop.py --scenario paper --seed 0

`run()` also takes a scenario document (a dict in rov_scenario.scenario's schema) or a validated
`Scenario`, which is how the campaign (rov_eval.campaign) hands it its generated scenarios.
"""

import argparse
import json
import math
from pathlib import Path
import sys
import time

import numpy as np
from ros_param_file import ParamFileError, params_for_node
from rov_bringup.graph import vehicle_profile
import rov_control
from rov_control.controller_io import ends_mission, Sample
from rov_control.controller_settings import vehicle_controller_file
from rov_control.controller_step import controller_step, ControllerStep
from rov_control.core import ControllerCore, ControlOutput
from rov_eval.detection_bound import BoundInputs, detection_bounds
from rov_fdd.config import (
    build_detector,
    build_isolator,
    build_sequential_step,
    build_supervisor,
    DEFAULT_FDD_FILE,
    filter_spec,
    load_fdd_params,
    vehicle_fdd_file,
)
from rov_fdd.detector import DetectorOutput
from rov_fdd.isolation import IsolationResult
from rov_fdd.lowpass import design_residual_filter
from rov_model.model import DEFAULT_VEHICLE_FILE, ModelParameters, ThrusterParameters
from rov_scenario.scenario import load_scenario, Scenario, scenario_from_dict, ScenarioError
from rov_sim.link_schedule import odometry_decimation
from rov_sim.plant import Plant
from rov_sim.plant_error import perturbed_plant, resolve_plant_error
from rov_sim.sensor_link import LinkedPlant

CONTROLLER_FILE = Path(rov_control.__file__).with_name('config') / 'controller.yaml'


class DirectPlant:
    """
    Give the Plant LinkedPlant's loop interface for a perfect link (no timing fault).

    Every sample is delivered at once and every command applied on the next step, as LinkedPlant
    does then, without its per-sample random draws and queues (10 % of a run's CPU time). With
    odometry on every n-th physics step (run_graph --odom-rate, rov_sim.link_schedule), the
    command computed on a sample is held over the n steps to the next, as the simulator node
    holds it.
    """

    def __init__(self, plant: Plant, odom_every: int = 1) -> None:
        self.plant, self.odom_every = plant, odom_every
        self.measure, self.truth = plant.measure, plant.truth
        self._u: object = None

    def step(self, u) -> None:
        """Take the command computed on the newest sample (applied by `deliveries`)."""
        self._u = u

    def deliveries(self, n_steps: int):
        """Run n_steps plant steps; yield the step index of every n-th (a sample delivered)."""
        for k in range(n_steps):
            if k % self.odom_every == 0:
                yield k
            self.plant.step(self._u)


def run_detection_bounds(rows: list, sc: Scenario, p: dict, vehicle: ModelParameters) -> list:
    """Return the detection-delay bound of each fault of the run (rov_eval.detection_bound)."""
    a = np.asarray(rows, dtype=float).reshape(-1, 15)
    inputs = BoundInputs(a[:, 0], a[:, 1], a[:, 2:6], a[:, 6:10], a[:, 10:14], a[:, 14])
    return detection_bounds(
        inputs,
        vehicle,
        design_residual_filter(filter_spec(p))[0],
        [(f.thruster, f.t) for f in sc.faults],
        float(p['detection.warmup_s']),
        float(p['supervisor.persistence_s']),
    )


def overlaid_fdd_params(path: str | Path | None = None, vehicle: str | Path | None = None) -> dict:
    """
    Return config/fdd.yaml's parameters with those of `path` over them (run_graph --params).

    Between the two, a bundled vehicle profile's calibration (rov_fdd.config.VEHICLE_FDD_FILES),
    as run_graph --vehicle NAME applies it. A calibration file (scripts/calibrate.py) names only
    the vehicle-dependent keys; a full copy of fdd.yaml replaces every value.
    """
    p = dict(load_fdd_params(DEFAULT_FDD_FILE))
    for overlay in (vehicle_fdd_file(vehicle), path):
        if overlay is not None and Path(overlay).resolve() != DEFAULT_FDD_FILE.resolve():
            p.update(load_fdd_params(overlay))
    return p


def as_scenario(scenario: str | Path | dict | Scenario) -> Scenario:
    """
    Return a Scenario from a name, a YAML path, a scenario document or a Scenario.

    Return a bundled name or YAML path (load_scenario), a scenario document (validated) or a
    Scenario.
    """
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        return scenario_from_dict(scenario, f'<{scenario.get("name", "dict")}>')
    return load_scenario(scenario)


TRACE_KEYS = tuple('t x1 ref norm threshold xi_eq u w w_hat phase detector_input'.split())
"""The per-step arrays of run(record=True)'s 'trace'."""


class _ClosedLoop:
    """One run's wiring: the plant, the controller node's step, the FDD chain and the records."""

    def __init__(
        self,
        scenario: str | Path | dict | Scenario,
        seed: int,
        fdd_params: dict | None,
        vehicle: str | Path | None,
        plant_error: float | dict | None,
        odom_rate: float | None = None,
    ) -> None:
        vehicle_path = DEFAULT_VEHICLE_FILE if vehicle is None else vehicle_profile(str(vehicle))
        self.vehicle = vehicle
        self.model = ModelParameters.from_yaml(vehicle_path)  # the controller's and observer's
        self.thrusters = ThrusterParameters.from_yaml(vehicle_path)
        self.sc = as_scenario(scenario)
        # fdd.yaml, with a bundled profile's calibration over it (rov_fdd.config.VEHICLE_FDD_FILES)
        self.p = overlaid_fdd_params(vehicle=vehicle) if fdd_params is None else dict(fdd_params)
        self.dt = 1.0 / float(self.p['fdd.rate_hz'])
        self.n_steps = int(round(self.sc.duration_s / self.dt))
        # odometry on every n-th physics step, as the simulator node (ValueError in one line)
        self.odom_every = 1 if odom_rate is None else odometry_decimation(1.0 / self.dt, odom_rate)
        self.factors = resolve_plant_error(plant_error, seed)
        self.plant = self._plant(seed)

    def _plant(self, seed: int) -> DirectPlant | LinkedPlant:
        """Return the plant (perturbed by the plant error), behind its sensor/command link."""
        model, thrusters, sc = self.model, self.thrusters, self.sc
        if self.factors is None:
            plant = Plant(model, thrusters, sc, seed, dt=self.dt)
        else:
            plant_model, plant_thrusters, gain = perturbed_plant(model, thrusters, self.factors)
            plant = Plant(plant_model, plant_thrusters, sc, seed, dt=self.dt, gain=gain)
        if not (sc.timing.odometry.perfect and sc.timing.controller.perfect):
            return LinkedPlant.for_scenario(plant, sc, seed, self.odom_every)  # timing faults
        return DirectPlant(plant, self.odom_every)

    def set_up_controller(self, supervisor_lag: int | None) -> None:
        """Build the controller core and the controller node's step (lockstep, never waiting)."""
        controller_params = params_for_node(CONTROLLER_FILE)
        profile = vehicle_controller_file(self.vehicle)
        if profile is not None:  # as run_graph --vehicle NAME passes it to the controller node
            controller_params.update(params_for_node(profile))
        self.core = ControllerCore.from_param_dict(
            controller_params,
            self.model,
            self.thrusters.u_max,
            reference_dict=self.sc.reference,
            current_estimate=self.sc.nominal_current,
            limits=self.thrusters.limits,
        )
        lag = (
            int(controller_params.get('supervisor_lag_steps', 1))
            if supervisor_lag is None
            else int(supervisor_lag)
        )
        # the FDD chain answers each step at once; no isolator record (the isolator reads the
        # loop's samples); wall time = sim time
        self.controller: ControllerStep = controller_step(
            {**controller_params, 'mode': 'lockstep'},
            self.core,
            0.0,
            supervisor_lag_steps=lag,
            wait_for_supervisor=False,
            afd_record_samples=0,
        )

    def set_up_fdd(self, forced_afd: tuple[float, ...], record: bool, progress: bool) -> None:
        """Build the detector, isolator and supervisor; send the startup command; clear records."""
        self.detector = build_detector(self.p, self.model)
        self.isolator = build_isolator(self.p, self.model)
        self.supervisor = build_supervisor(self.p)
        bounds = self.thrusters.bounds
        # the sequential test beside (10), as the supervisor node sets it (rov_fdd.sequential_step)
        self.supervisor.sequential = build_sequential_step(
            self.p, self.model, (bounds.lower, bounds.upper)
        )
        self.forced = sorted(forced_afd)
        if self.forced:
            self.supervisor.detection_enabled = False
        startup = self.supervisor.startup_command().with_w_hat(self.supervisor.w_hat)
        self.controller.on_command(startup, 0.0)
        self.record, self.progress = record, progress
        self.results: dict[float, IsolationResult] = {}
        self.trace: dict[str, list] = {k: [] for k in TRACE_KEYS}
        self.err2: list[float] = []
        self.max_err = 0.0
        self.bound_rows: list[tuple] = []  # t, psi, thrust (4), W (4), W_hat (4), threshold
        self.next_report = 10.0
        self.fdd_time = 0.0

    def step(self) -> None:
        """One odometry sample k: steps 1-6 of the module docstring."""
        m = self.plant.measure()
        t = m.t
        # odometry carries the heading in (-pi, pi] (a quaternion); the controller step makes it
        # continuous for f(.), the detector unwraps it itself
        px, py, psi = m.x1.tolist()
        psi = math.atan2(math.sin(psi), math.cos(psi))
        x1 = np.array([px, py, psi])
        x2 = m.x2
        # 2. the controller step applies the newest command answering a step <= t_{k-L}, then
        #    computes u_k (rov_control.controller_step, as the controller node)
        (answer,) = self.controller.on_odometry(Sample(t, x1, x2, t, t)).answers
        out = answer.out
        self._safe_state(t, answer.safe_state)
        c0 = time.perf_counter()
        res = self._fdd(t, x1, x2, psi, out)
        self.fdd_time += time.perf_counter() - c0
        self._record(t, x1, x2, out, res)
        # 6. plant (a thruster gain error of the plant scales the force each thruster delivers)
        self.plant.step(out.u)

    def _safe_state(self, t: float, decisions: tuple) -> None:
        """Hand the controller's safe-state decisions to the supervisor, as its node does."""
        for decision in decisions:
            reason = ends_mission(decision)
            if reason:  # as the supervisor node takes it from SAFE_STATE
                self.supervisor.end_mission(t, reason)
            if self.progress:
                print(
                    f'  [error] safe state at t = {t:.3f} s: {decision.action}, {decision.reason}',
                    file=sys.stderr,
                )

    def _fdd(
        self, t: float, x1: np.ndarray, x2: np.ndarray, psi: float, out: ControlOutput
    ) -> DetectorOutput:
        """Run steps 3-5 (detector, isolator, supervisor); send its commands to the controller."""
        supervisor = self.supervisor
        res = self.detector.step(t, x1, x2, out.tau_c)
        iso = self.isolator.step(t, x2, psi, out.u, out.tau_c, res.xi_eq)
        if iso is not None:
            self.results[iso.t0] = iso
        if self.forced and supervisor.phase.value == 'nominal' and self.forced[0] <= t:
            supervisor.request_afd(self.forced.pop(0))
        # the residual message with its sample's heading, velocity (the steady settle) and thrust
        # (the sequential test), as the detector node publishes it; not made when unused (paper)
        sample = (
            res.message().with_sample(psi, x2.tolist(), out.u.tolist())
            if supervisor.uses_samples
            else None
        )
        cmds = supervisor.step(t, res.norm, res.threshold, res.valid, sample=sample)
        if supervisor.waiting_for_isolation and supervisor.current_t0 in self.results:
            r = self.results.pop(supervisor.current_t0)
            cmds += supervisor.on_isolation(
                r.t0, r.decision, r.r, r.isolated_thruster, r.w_hat, r.valid, r.reason
            )
        for c in cmds:
            if c.afd_active:  # the isolator hears the command at once
                self.isolator.announce(c.t0, c.duration, supervisor.w_hat)
        supervisor.take_w_hat_update()  # published with the commands, as the supervisor node
        w_hat = tuple(supervisor.w_hat.tolist())
        for c in cmds:
            self.controller.on_command(c.with_w_hat(w_hat), t)
        return res

    def _record(
        self, t: float, x1: np.ndarray, x2: np.ndarray, out: ControlOutput, res: DetectorOutput
    ) -> None:
        """Record the step's tracking error, detection-bound row and (record) trace."""
        truth = self.plant.truth()
        (tx, ty, tpsi), (rx, ry, _) = truth.x1.tolist(), out.reference.pos.tolist()
        w_hat = self.core.w_hat
        row = (t, tpsi, *truth.thrust.tolist(), *truth.w.tolist(), *w_hat.tolist(), res.threshold)
        self.bound_rows.append(row)
        e = math.hypot(tx - rx, ty - ry)
        self.err2.append(e * e)
        self.max_err = max(self.max_err, e)
        phase = self.supervisor.phase.value
        if self.record:
            for name, val in (
                ('t', t),
                ('x1', truth.x1),
                ('ref', out.reference.pos),
                ('norm', res.norm),
                ('threshold', res.threshold),
                ('xi_eq', res.xi_eq),
                ('u', out.u),
                ('w', truth.w),
                ('w_hat', w_hat),
                ('phase', phase),
                ('detector_input', (t, x1, x2.copy(), np.array(out.tau_c, float))),
            ):
                self.trace[name].append(val)
        if self.progress and t >= self.next_report:
            print(f'  t = {t:6.1f} s  phase {phase}', file=sys.stderr)
            self.next_report += 10.0

    def summary(self, wall0: float) -> dict:
        """Return summary.json's keys (+ 'phases_detail', and 'trace' when record)."""
        supervisor = self.supervisor
        for ev in supervisor.drain_events():
            if self.progress:
                print(f'  [{ev.level}] {ev.message}', file=sys.stderr)
        summary = {
            'scenario': self.sc.name,
            'sim_time_s': self.n_steps * self.dt,
            'wall_time_s': time.perf_counter() - wall0,
            'afd_phases': [ph.as_dict() for ph in supervisor.phases],
            'w_hat_final': supervisor.w_hat.tolist(),
            'w_true_final': self.plant.truth().w.tolist(),
            'tracking_rmse_m': math.sqrt(sum(self.err2) / len(self.err2)),
            'max_tracking_error_m': self.max_err,
            'fdd_us_per_sample': self.fdd_time / max(len(self.err2), 1) * 1e6,
            'phases_detail': [
                {'t_resume': ph.t_resume, 'reason': ph.reason} for ph in supervisor.phases
            ],
            'detection_bounds': run_detection_bounds(self.bound_rows, self.sc, self.p, self.model),
        }
        safe_state = self.core.safe_state.summary() if self.core.safe_state is not None else None
        if safe_state is not None:
            summary['safe_state'] = safe_state  # only when entered: summary.json keys as before
        if supervisor.sequential is not None:  # only with sequential.test cusum: keys as before
            summary['sequential'] = {'max_statistic_ns': supervisor.sequential.peak}
        if self.factors is not None:  # only with plant error: summary.json keys as before
            summary['plant_error'] = self.factors
        if self.record:
            inputs = self.trace.pop('detector_input')
            summary['trace'] = {k: np.array(v) for k, v in self.trace.items()}
            summary['trace']['detector_input'] = inputs
        return summary


def run(
    scenario: str | Path | dict | Scenario,
    seed: int = 0,
    fdd_params: dict | None = None,
    record: bool = False,
    forced_afd: tuple[float, ...] = (),
    progress: bool = False,
    supervisor_lag: int | None = None,
    vehicle: str | Path | None = None,
    plant_error: float | dict | None = None,
    odom_rate: float | None = None,
) -> dict:
    """
    Run one scenario; returns summary.json's keys (+ 'phases_detail', and 'trace' when record).

    forced_afd: times at which an AFD phase is started regardless of (10) (noise-floor measurements
    for c3 on fault-free and disturbance-only runs); detection is then disabled.
    vehicle: a profile name or file as run_graph --vehicle (None: the paper's vehicle.yaml).
    plant_error: None (plant = model), a bound (e.g. 0.15: factors drawn from the seed) or the
    factors themselves (rov_sim.plant_error); only the plant gets the perturbed parameters,
    and the summary then has 'plant_error' (the factors).
    odom_rate: odometry rate in Hz (run_graph --odom-rate; None: every physics step, fdd.rate_hz);
    the plant integrates at fdd.rate_hz and the command computed on a sample is held to the next.
    """
    wall0 = time.perf_counter()
    loop = _ClosedLoop(scenario, seed, fdd_params, vehicle, plant_error, odom_rate)
    loop.set_up_controller(supervisor_lag)
    loop.set_up_fdd(forced_afd, record, progress)
    for _k in loop.plant.deliveries(loop.n_steps):  # once per odometry sample delivered
        loop.step()
    return loop.summary(wall0)


def format_summary(s: dict) -> str:
    lines = [
        f'scenario {s["scenario"]}: {s["sim_time_s"]:.1f} s simulated in {s["wall_time_s"]:.1f} s '
        'wall '
        f'({s["sim_time_s"] / s["wall_time_s"]:.1f}x real time)'
    ]
    for i, ph in enumerate(s['afd_phases'], 1):
        r = ', '.join(f'{v:.3e}' for v in ph['r'])
        w = ', '.join(f'{v:.3f}' for v in ph['w_hat'])
        lines.append(
            f'  AFD {i}: t_detect {ph["t_detect"]:7.2f}  t_start {ph["t_start"]:7.2f}  t_end '
            f'{ph["t_end"]:7.2f}'
            f'  {str(ph["decision"]):11s} r = [{r}]  thruster {ph["isolated_thruster"]}  W_hat = '
            f'[{w}]'
        )
    if not s['afd_phases']:
        lines.append('  no AFD phase')
    lines.append(
        f'  W_hat final {np.round(s["w_hat_final"], 3).tolist()}  W true final {s["w_true_final"]}'
    )
    lines.append(
        f'  tracking RMS {s["tracking_rmse_m"]:.3f} m, max {s["max_tracking_error_m"]:.3f} m'
    )
    for d in s.get('safe_state', {}).get('decisions', []):
        lines.append(f'  safe state t = {d["t"]:.3f} s: {d["action"]} ({d["reason"]})')
    return '\n'.join(lines)


NOISE_FLOOR_RUNS = (
    ('nominal', (15.0, 40.0, 65.0, 90.0, 115.0)),
    ('disturbance_only', (32.0, 57.0, 82.0, 107.0)),
)
"""Forced AFD phases for the noise floor of r: fault-free (nominal) and disturbance-only (C1 in
[30, 60] s, so the phases at 32 s and 57 s inject while the current error acts), at different
points of the ellipse."""


def rayleigh_c3(r, false_alarm: float) -> tuple[list[float], float]:
    """
    Return the Rayleigh scales s_i of r (one row per window) and c3 for P_FA per phase.

    Without a fault, each component of the complex DFT is (to first order) zero-mean Gaussian
    noise, so r_i = 2|X_i|/N is Rayleigh with scale s_i = sqrt(E[r_i^2] / 2) and P(r_i > c) =
    exp(-c^2 / (2 s_i^2)). The decision (15) with R = I raises a false alarm when any of the 3
    components exceeds c3, so P_FA <= 3 exp(-c3^2 / (2 s_max^2)), i.e. c3 = s_max sqrt(2 ln(3 /
    P_FA)).
    """
    r = np.asarray(r, dtype=float).reshape(-1, 3)
    scale = np.sqrt(np.mean(r**2, axis=0) / 2.0)
    return scale.tolist(), float(np.max(scale) * math.sqrt(2.0 * math.log(3.0 / false_alarm)))


def noise_floor(
    seeds,
    fdd_params: dict,
    false_alarm: float,
    runs=NOISE_FLOOR_RUNS,
    vehicle: str | Path | None = None,
    plant_error: float | dict | None = None,
    odom_rate: float | None = None,
) -> dict:
    """
    R of forced AFD phases without a fault (runs: (scenario, AFD times)) and the c3 it implies.

    The Rayleigh fit per component and c3 of `rayleigh_c3`.
    """
    rows = []
    for seed in seeds:
        for scenario, times in runs:
            s = run(
                scenario,
                seed,
                fdd_params,
                forced_afd=times,
                vehicle=vehicle,
                plant_error=plant_error,
                odom_rate=odom_rate,
            )
            for ph in s['afd_phases']:
                rows.append((s['scenario'], seed, ph['t_start'], ph['r']))
    r = np.array([row[3] for row in rows])
    scale, c3 = rayleigh_c3(r, false_alarm)
    return {
        'rows': rows,
        'rayleigh_scale': scale,
        'max': r.max(axis=0).tolist(),
        'c3': c3,
        'false_alarm': false_alarm,
        'windows': len(rows),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument(
        '--scenario', default='paper', help='bundled scenario name or YAML path (default paper)'
    )
    ap.add_argument('--seed', type=int, default=0, help='sensor noise seed (default 0)')
    ap.add_argument(
        '--params',
        default=str(DEFAULT_FDD_FILE),
        help='FDD parameter file over config/fdd.yaml (e.g. a calibration file; default none)',
    )
    ap.add_argument(
        '--vehicle',
        help='vehicle profile: a bundled name (paper, the default; bluerov2_heavy) or a YAML file',
    )
    ap.add_argument(
        '--plant-error',
        type=float,
        metavar='BOUND',
        help="plant/model error: the plant's parameters times factors in [1 - BOUND, 1 + BOUND] "
        "drawn from the seed (e.g. 0.15); the controller and the FDD keep the profile's",
    )
    ap.add_argument(
        '--odom-rate',
        type=float,
        metavar='HZ',
        help='odometry rate, Hz, as run_graph --odom-rate (default: every physics step, '
        "fdd.yaml's rate_hz); it must divide that rate",
    )
    ap.add_argument('--json', help='write the summary (summary.json keys) to this file')
    ap.add_argument(
        '--quiet', action='store_true', help='no progress and transition log on stderr'
    )
    ap.add_argument(
        '--noise-floor',
        type=int,
        metavar='SEEDS',
        help='instead: measure the noise floor of r over forced AFD phases without a fault on '
        'nominal and disturbance_only for seeds 0..SEEDS-1, and the c3 it implies',
    )
    ap.add_argument(
        '--false-alarm',
        type=float,
        default=1e-6,
        help='per-phase false-alarm probability for --noise-floor (default 1e-6)',
    )
    args = ap.parse_args(argv)
    try:
        return _main(args)
    except (ScenarioError, ParamFileError, ValueError) as exc:
        print(f'closed_loop: {exc}', file=sys.stderr)
        return 2


def _main(args: argparse.Namespace) -> int:
    if args.noise_floor:
        nf = noise_floor(
            range(args.noise_floor),
            overlaid_fdd_params(args.params, args.vehicle),
            args.false_alarm,
            vehicle=args.vehicle,
            plant_error=args.plant_error,
            odom_rate=args.odom_rate,
        )
        for scenario, seed, t0, r in nf['rows']:
            print(
                f'  {scenario:16s} seed {seed}  t0 {t0:7.2f}  r = '
                f'[{", ".join(f"{v:.2e}" for v in r)}]'
            )
        print(
            f'{nf["windows"]} windows; max r = {np.array(nf["max"]).round(7).tolist()}; Rayleigh '
            'scale s = '
            f'{np.array(nf["rayleigh_scale"]).round(7).tolist()}'
        )
        print(f'c3 for a per-phase false-alarm probability {nf["false_alarm"]:g}: {nf["c3"]:.3e}')
        return 0
    summary = run(
        args.scenario,
        args.seed,
        overlaid_fdd_params(args.params, args.vehicle),
        progress=not args.quiet,
        vehicle=args.vehicle,
        plant_error=args.plant_error,
        odom_rate=args.odom_rate,
    )
    print(format_summary(summary))
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
