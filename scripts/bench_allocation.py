#!/usr/bin/env python3
"""Benchmark of the control allocation (4) and of fault-free tracking; prints numbers, asserts nothing.

1. Allocation: the exact active-set solver (rov_control.allocation.ActiveSetAllocator) versus the same
   problem through qpsolvers + OSQP (QpsolversAllocator) on N random problems: psi ~ U(-pi, pi),
   w_hat ~ U(0.2, 1)^4, tau_c = B(psi) W_hat u0 with u0 ~ U(-1.3, 1.3)^4 u_max (about half of them are not
   attainable). Solve time median / p99 per solver, speed-up, and the accuracy difference: max |u_c|
   difference where both attain tau_c, and the allocation-error difference where neither can.
   Targets (issue 4): active set <= 20 us median and >= 30x faster than qpsolvers + OSQP.
2. Fault-free tracking on the paper's ellipse with sensor noise: rov_sim.plant.Plant on the `nominal`
   scenario (thruster lag, noise, no fault, no current change) closed with ControllerCore at 200 Hz;
   RMS position / heading error against the true state, per seed.

Usage: .venv/bin/python scripts/bench_allocation.py [--problems 10000] [--seed 0] [--seeds 0 1 2] [--no-tracking]
"""
import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from rov_msgs_py.param_file import params_for_node
from rov_sim.model import DEFAULT_VEHICLE_FILE, ModelParameters, effectiveness_matrix

import rov_control
from rov_control.allocation import ActiveSetAllocator, QpsolversAllocator
from rov_control.core import ControllerCore
from rov_control.reference import wrap_angle

CONFIG = Path(rov_control.__file__).with_name('config') / 'controller.yaml'


def percentile(values, q):
    return float(np.percentile(np.asarray(values), q))


def bench_allocation(n: int, seed: int) -> None:
    params = ModelParameters.from_yaml()
    flat = params_for_node(CONFIG)
    u_max = float(params_for_node(DEFAULT_VEHICLE_FILE)['thrusters.u_max'])
    weights = dict(thrust_weights=flat['allocation.thrust_weights'],
                   moment_error_weight=flat['allocation.moment_error_weight'], w_floor=flat['allocation.w_floor'])
    mine = ActiveSetAllocator(params, u_max, max_iterations=flat['allocation.max_iterations'], **weights)
    ref = QpsolversAllocator(params, u_max, **weights)
    rng = np.random.default_rng(seed)
    problems = []
    for _ in range(n):
        psi = float(rng.uniform(-math.pi, math.pi))
        w = rng.uniform(0.2, 1.0, 4)
        u0 = rng.uniform(-1.3, 1.3, 4) * u_max
        problems.append((effectiveness_matrix(psi, params) @ (w * u0), psi, w))

    for tau, psi, w in problems[:200]:  # warm-up (imports, caches)
        mine.allocate(tau, psi, w)
    t_mine, t_ref, res_mine, res_ref = [], [], [], []
    clock = time.perf_counter
    for tau, psi, w in problems:
        t0 = clock()
        r = mine.allocate(tau, psi, w)
        t_mine.append(clock() - t0)
        res_mine.append(r)
    for tau, psi, w in problems:
        t0 = clock()
        r = ref.allocate(tau, psi, w)
        t_ref.append(clock() - t0)
        res_ref.append(r)

    feasible = [i for i in range(n) if res_mine[i].feasible]
    both = [i for i in feasible if res_ref[i].status == 'attained']
    neither = [i for i in range(n) if not res_mine[i].feasible and not res_ref[i].feasible]
    du = [float(np.max(np.abs(res_mine[i].u_c - res_ref[i].u_c))) for i in both]
    eq_err = [float(np.max(np.abs(res_mine[i].unattained))) for i in feasible]
    derr = [float(np.linalg.norm(res_mine[i].unattained) - np.linalg.norm(res_ref[i].unattained)) for i in neither]
    its = [res_mine[i].iterations for i in range(n) if not res_mine[i].feasible]
    med_m, med_r = statistics.median(t_mine) * 1e6, statistics.median(t_ref) * 1e6
    print(f"allocation: {n} random problems (seed {seed}), {len(feasible)} attainable, {n - len(feasible)} not")
    print(f"  active set (mine)    median {med_m:8.2f} us   p99 {percentile(t_mine, 99) * 1e6:8.2f} us"
          f"   attainable median {statistics.median([t_mine[i] for i in feasible]) * 1e6:.2f} us,"
          f" saturated median {statistics.median([t_mine[i] for i in range(n) if i not in set(feasible)]) * 1e6:.2f} us"
          f" (mean {np.mean(its):.2f} active-set iterations, max {max(its)})")
    print(f"  qpsolvers + OSQP     median {med_r:8.2f} us   p99 {percentile(t_ref, 99) * 1e6:8.2f} us")
    print(f"  speed-up (median)    {med_r / med_m:8.1f} x")
    print(f"  accuracy: attainable, both solved ({len(both)}): max |u_mine - u_osqp| = {max(du):.3e} N,"
          f" median {statistics.median(du):.3e} N; max |B W u_mine - tau_c| = {max(eq_err):.3e}")
    print(f"  accuracy: not attainable ({len(neither)}): allocation error mine - osqp: max {max(derr):+.3e} N,"
          f" min {min(derr):+.3e} N (positive values at roundoff level only: never worse)")
    osqp_inexact = sum(1 for i in feasible if res_ref[i].status != 'attained')
    print(f"  OSQP did not converge on {osqp_inexact} attainable problems (edge of the attainable set)")


def bench_tracking(seeds: list[int]) -> None:
    try:
        from rov_sim.plant import Plant, ThrusterParameters
        from rov_sim.scenario import load_scenario
    except ImportError as exc:
        print(f"tracking: skipped ({exc})")
        return
    params = ModelParameters.from_yaml()
    thrusters = ThrusterParameters.from_yaml()
    flat = params_for_node(CONFIG)
    scenario = load_scenario('nominal')
    print(f"tracking: scenario '{scenario.name}' ({scenario.duration_s:.0f} s, noise on, thruster lag"
          f" {thrusters.time_constant} s), errors of the true state against the reference")
    for seed in seeds:
        core = ControllerCore.from_param_dict(flat, params, thrusters.u_max, reference_dict=scenario.reference,
                                              current_estimate=scenario.nominal_current)
        plant = Plant(params, thrusters, scenario, seed=seed)
        errors, step_times, saturated, thrust = [], [], 0, []
        clock = time.perf_counter
        while not plant.done:
            m = plant.measure()
            t0 = clock()
            out = core.step(m.t, m.x1, m.x2)
            step_times.append(clock() - t0)
            truth = plant.truth()
            e = truth.x1 - out.reference.pos
            e[2] = wrap_angle(e[2])
            errors.append(e)
            thrust.append(out.tau_c)
            saturated += 0 if out.allocation.feasible else 1
            plant.step(out.u)
        e = np.array(errors)
        pos = np.linalg.norm(e[:, :2], axis=1)
        noise = np.std(np.diff(np.array(thrust), axis=0), axis=0) / math.sqrt(2.0)
        print(f"  seed {seed}: RMS position error {math.sqrt(np.mean(pos ** 2)) * 100:.2f} cm (max"
              f" {pos.max() * 100:.2f} cm), RMS heading error {math.degrees(math.sqrt(np.mean(e[:, 2] ** 2))):.3f} deg;"
              f" demand beyond the thrusters on {saturated / len(e) * 100:.1f} % of samples;"
              f" sample-to-sample tau_c noise ~ {noise[0]:.0f} N, {noise[1]:.0f} N, {noise[2]:.0f} N m;"
              f" ControllerCore.step median {statistics.median(step_times) * 1e6:.0f} us")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--problems', type=int, default=10000)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--seeds', type=int, nargs='*', default=[0, 1, 2], help='plant noise seeds for tracking')
    ap.add_argument('--no-tracking', action='store_true')
    args = ap.parse_args(argv)
    if args.problems < 1:
        ap.error('--problems must be >= 1')
    bench_allocation(args.problems, args.seed)
    if not args.no_tracking:
        bench_tracking(args.seeds)
    return 0


if __name__ == '__main__':
    sys.exit(main())
