#!/usr/bin/env python3
"""
Benchmark of the control allocation (4) and of fault-free tracking.

Prints numbers, asserts nothing.

1. Allocation: the whole prioritized problem of rov_control.allocation (stage 1: least weighted
   allocation error inside the bounds, stage 2: least thrust effort among the stage-1 optima)
   solved by
     own         ActiveSetAllocator (hand-written: closed form when attainable, primal active set
                 otherwise)
     daqp        DaqpAllocator below (pip daqp, a dual active-set solver, called directly through
                 warm-started daqp.Model workspaces; exact, see its docstring)
     daqp/qpsol  the same QPs passed through qpsolvers.solve_qp(solver='daqp') (a new problem per
                 call)
     osqp/qpsol  QpsolversAllocator (qpsolvers + OSQP, the reference)
   on two sets of problems, attainable (tau_c = B(psi) W_hat u0, |u0_i| <= b_i) and saturated (u0
   up to 2.5 b_i, kept where the demand is not attainable): psi ~ U(-pi, pi); W_hat ~ U(0.2, 1)^4
   and the bounds held for blocks of 100 problems as in the closed loop (W_hat changes only after
   an AFD); every second block has the reduced bounds of an AFD window, b_i = max(u_max - a
   |n_aux,i|, 0), a ~ U(0, 1500) N. The solvers are called interleaved on each problem (the machine
   is shared: outliers of milliseconds are preemption) and the set is passed --repeat times; the
   table gives the median over the passes of each pass's median and p99 solve time, and the largest
   |u_c| difference to the own solver (OSQP: on the problems where it converged).
2. Fault-free tracking on the paper's ellipse with sensor noise: rov_sim.plant.Plant on the
   `nominal` scenario (thruster lag, noise, no fault, no current change) closed with ControllerCore
   at 200 Hz; RMS position / heading error against the true state, per seed.

Usage: .venv/bin/python scripts/bench_allocation.py [--problems 2000] [--repeat 5] [--seed 0]
[--seeds 0 1 2]
       [--no-tracking]
"""

import argparse
import itertools
import math
from pathlib import Path
import statistics
import sys
import time

import numpy as np
from ros_param_file import params_for_node
import rov_control
from rov_control.allocation import AllocationResult, ControlAllocator
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.allocation_qpsolvers import QpsolversAllocator
from rov_control.core import ControllerCore
from rov_model.heading import wrap_angle
from rov_model.model import (
    effectiveness_matrix,
    generalized_force_trig,
    ModelParameters,
    null_space_direction,
    ThrusterGeometry,
)

CONFIG = Path(rov_control.__file__).with_name('config') / 'controller.yaml'


class DaqpAllocator(ControlAllocator):
    """
    The prioritized problem as DAQP QPs in warm-started daqp.Model workspaces.

    The prioritized problem as DAQP QPs in warm-started daqp.Model workspaces, in the scaled
    delivered thrust x = W_hat u / u_max (box |x_i| <= c_i = w_i b_i / u_max, B_alpha constant as
    in the active set): stage 2 as min sum omega_i x_i^2 s.t. B_alpha x = t (t: tau_c in the body
    frame / u_max); if DAQP reports it infeasible, stage 1 over the body wrench a = B_alpha x, min
    ||W_v (a - t)||^2 over the attainable set (a diagonal-Hessian QP: a is attainable iff the
    intervals of s with |(B_alpha^+ a)_i + s n_i| <= c_i of every pair of thrusters overlap), then
    stage 2 again with t = a*.
    """

    def __init__(
        self,
        geometry,
        thrust_weights=(1.0, 1.0, 1.0, 1.0),
        moment_error_weight=1.0,
        w_floor=1e-6,
        primal_tol=1e-9,
    ):
        super().__init__(geometry, None, thrust_weights, moment_error_weight, w_floor)
        import daqp

        self._daqp = daqp
        self.primal_tol = primal_tol
        ba = self.b_alpha
        n = self.geometry.null_space
        self._ba = np.ascontiguousarray(ba)
        self._geo = self.geometry.geometry_constants
        pinv = np.linalg.pinv(ba)
        self._pairs = list(itertools.combinations(range(4), 2))
        self._inv_n = 1.0 / np.abs(n)
        self._zono = np.ascontiguousarray(
            np.array([pinv[j] / n[j] - pinv[i] / n[i] for i, j in self._pairs])
        )
        self._wv2 = np.array([1.0, 1.0, self.moment_error_weight**2])
        self._key = None
        m = self.u_max
        self._full = (m, m, m, m)

    def reset(self):
        self._key = None

    def _setup(self, w, b):
        daqp = self._daqp
        caps = np.array(w) * np.array(b) / self.u_max
        h2 = np.diag(self.thrust_weights**2 / np.maximum(np.array(w), self.w_floor) ** 2)
        d = np.array([caps[i] * self._inv_n[i] + caps[j] * self._inv_n[j] for i, j in self._pairs])
        self._caps_t = tuple(caps.tolist())
        self._h2, self._d = h2, d
        self._bu = np.concatenate([caps, np.zeros(3)])
        self._bl = np.concatenate([-caps, np.zeros(3)])
        settings = {'primal_tol': self.primal_tol}
        if self._key is None:
            self._eq = daqp.Model()
            self._eq.setup(
                h2,
                np.zeros(4),
                self._ba,
                self._bu.copy(),
                self._bl.copy(),
                np.array([0, 0, 0, 0, 5, 5, 5], dtype=np.intc),
            )
            self._eq.settings = settings
            self._s1 = daqp.Model()
            self._s1.setup(np.diag(self._wv2), np.zeros(3), self._zono, d, -d)
            self._s1.settings = settings
        else:
            self._eq.update(H=h2)
            self._s1.update(bupper=d, blower=-d)

    def _stage2(self, t0, t1, t2):
        bu, bl = self._bu, self._bl
        bu[4], bu[5], bu[6] = t0, t1, t2
        bl[4], bl[5], bl[6] = t0, t1, t2
        self._eq.update(bupper=bu, blower=bl)
        x, _, flag, info = self._eq.solve()
        return x.tolist(), flag, info['iterations']

    def _stage1(self, t0, t1, t2):
        wv2 = self._wv2
        self._s1.update(f=np.array((-wv2[0] * t0, -wv2[1] * t1, -wv2[2] * t2)))
        a, _, flag, info = self._s1.solve()
        return a.tolist(), flag, info['iterations']

    def allocate(self, tau_c, psi, w_hat, bounds=None):
        tx, ty, mz = (float(x) for x in tau_c)
        w = tuple(float(x) for x in w_hat)
        b = self._full if bounds is None else self._bounds(bounds)
        if (w, b) != self._key:
            self._setup(w, b)
            self._key = (w, b)
        c, s = math.cos(psi), math.sin(psi)
        k = 1.0 / self.u_max
        t0, t1, t2 = (c * tx + s * ty) * k, (c * ty - s * tx) * k, mz * k
        x, flag, iterations = self._stage2(t0, t1, t2)
        feasible, status = True, 'attained'
        if flag != 1:
            (a0, a1, a2), flag1, it1 = self._stage1(t0, t1, t2)
            x, flag2, it2 = self._stage2(a0, a1, a2)
            iterations += it1 + it2
            feasible = max(abs(a0 - t0), abs(a1 - t1), abs(a2 - t2)) <= 1e-9
            status = ('attained' if feasible else 'saturated') + (
                '' if flag1 == flag2 == 1 else '_inexact'
            )
        m = self.u_max
        u = [
            0.0 if wi == 0.0 else min(max(xi, -ci), ci) / wi * m
            for xi, ci, wi in zip(x, self._caps_t, w)
        ]
        ax, ay, az = generalized_force_trig(c, s, *(wi * ui for wi, ui in zip(w, u)), self._geo)
        return AllocationResult(
            np.array(u),
            np.array((ax, ay, az)),
            np.array((tx - ax, ty - ay, mz - az)),
            feasible,
            iterations,
            status,
        )


class QpsolversDaqpAllocator(DaqpAllocator):
    """
    DaqpAllocator's two QPs handed to DAQP through qpsolvers.

    A new problem per call, no warm start.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        import qpsolvers

        self._solve_qp = qpsolvers.solve_qp

    def _stage2(self, t0, t1, t2):
        caps = np.array(self._caps_t)
        x = self._solve_qp(
            self._h2,
            np.zeros(4),
            A=self._ba,
            b=np.array((t0, t1, t2)),
            lb=-caps,
            ub=caps,
            solver='daqp',
            primal_tol=self.primal_tol,
        )
        return (None, -1, 0) if x is None else (x.tolist(), 1, 0)

    def _stage1(self, t0, t1, t2):
        wv2 = self._wv2
        x = self._solve_qp(
            np.diag(wv2),
            -wv2 * np.array((t0, t1, t2)),
            G=np.vstack([self._zono, -self._zono]),
            h=np.concatenate([self._d, self._d]),
            solver='daqp',
            primal_tol=self.primal_tol,
        )
        return (None, -1, 0) if x is None else (x.tolist(), 1, 0)


def problem_set(rng, geometry, n, attainable, own):
    """
    Make N problems (tau_c, psi, w_hat, bounds) in blocks of 100.

    The problems of a block share W_hat and bounds (see the module docstring).
    """
    problems = []
    while len(problems) < n:
        w = tuple(rng.uniform(0.2, 1.0, 4).tolist())
        bounds = None
        if len(problems) // 100 % 2:
            n_aux = null_space_direction(np.asarray(w))
            bounds = tuple(
                np.maximum(geometry.u_max - rng.uniform(0.0, 1500.0) * np.abs(n_aux), 0.0).tolist()
            )
        b = np.full(4, geometry.u_max) if bounds is None else np.asarray(bounds)
        block = []
        while len(block) < 100:
            psi = float(rng.uniform(-math.pi, math.pi))
            u0 = rng.uniform(-1.0, 1.0, 4) * b * (1.0 if attainable else 2.5)
            tau = effectiveness_matrix(psi, geometry) @ (np.asarray(w) * u0)
            if attainable or not own.allocate(tau, psi, w, bounds).feasible:
                block.append((tau, psi, w, bounds))
        problems.extend(block)
    return problems[:n]


def bench_allocation(n: int, repeat: int, seed: int) -> None:
    geometry = ThrusterGeometry.from_yaml()
    flat = params_for_node(CONFIG)
    weights = {
        'thrust_weights': flat['allocation.thrust_weights'],
        'moment_error_weight': flat['allocation.moment_error_weight'],
        'w_floor': flat['allocation.w_floor'],
    }
    solvers = {
        'own': ActiveSetAllocator(
            geometry, max_iterations=flat['allocation.max_iterations'], **weights
        )
    }
    try:
        solvers['daqp'] = DaqpAllocator(geometry, **weights)
        solvers['daqp/qpsol'] = QpsolversDaqpAllocator(geometry, **weights)
    except ImportError:
        print(
            'allocation: daqp not installed (pip install daqp==0.11.0): own solver and OSQP only'
        )
    solvers['osqp/qpsol'] = QpsolversAllocator(geometry, **weights)
    rng = np.random.default_rng(seed)
    clock = time.perf_counter
    print(
        f'allocation: the prioritized problem, {n} problems per set (seed {seed}), {repeat} '
        'interleaved passes;'
        ' times in us (median over passes), du = max |u_c - u_c,own| in N'
    )
    print(f'  {"set":10s} {"solver":11s} {"median":>8s} {"p99":>8s} {"du":>10s}  notes')
    for attainable in (True, False):
        problems = problem_set(
            rng, geometry, n, attainable, ActiveSetAllocator(geometry, **weights)
        )
        for alloc in solvers.values():  # warm-up (imports, caches)
            for tau, psi, w, bounds in problems[:20]:
                alloc.allocate(tau, psi, w, bounds)
        medians = {k: [] for k in solvers}
        p99s = {k: [] for k in solvers}
        results = {k: [] for k in solvers}
        order = list(solvers)
        for rep in range(repeat):
            times = {k: [] for k in solvers}
            for i, (tau, psi, w, bounds) in enumerate(problems):
                k = i % len(order)
                for name in order[k:] + order[:k]:
                    alloc = solvers[name]
                    t0 = clock()
                    r = alloc.allocate(tau, psi, w, bounds)
                    times[name].append(clock() - t0)
                    if rep == 0:
                        results[name].append(r)
            for name in solvers:
                medians[name].append(statistics.median(times[name]) * 1e6)
                p99s[name].append(float(np.percentile(times[name], 99)) * 1e6)
        own = results['own']
        label = 'attainable' if attainable else 'saturated'
        for name in solvers:
            res = results[name]
            ok = [i for i in range(n) if not res[i].status.endswith('inexact')]
            du = max(float(np.max(np.abs(res[i].u_c - own[i].u_c))) for i in ok)
            same = sum(res[i].feasible == own[i].feasible for i in range(n))
            notes = f'feasible as own on {same}/{n}'
            if len(ok) < n:
                notes += f', did not converge on {n - len(ok)}'
            if not attainable:
                derr = max(
                    float(np.linalg.norm(res[i].unattained) - np.linalg.norm(own[i].unattained))
                    for i in ok
                )
                notes += f", max (|unattained| - own's) {derr:+.1e} N"
            print(
                f'  {label:10s} {name:11s} {statistics.median(medians[name]):8.2f} '
                f'{statistics.median(p99s[name]):8.2f}'
                f' {du:10.2e}  {notes}'
            )


def bench_tracking(seeds: list[int]) -> None:
    try:
        from rov_model.model import ThrusterParameters
        from rov_scenario.scenario import load_scenario
        from rov_sim.plant import Plant
    except ImportError as exc:
        print(f'tracking: skipped ({exc})')
        return
    params = ModelParameters.from_yaml()
    thrusters = ThrusterParameters.from_yaml()
    flat = params_for_node(CONFIG)
    scenario = load_scenario('nominal')
    print(
        f"tracking: scenario '{scenario.name}' ({scenario.duration_s:.0f} s, noise on, thruster "
        'lag'
        f' {thrusters.time_constant} s), errors of the true state against the reference'
    )
    for seed in seeds:
        core = ControllerCore.from_param_dict(
            flat,
            params,
            thrusters.u_max,
            reference_dict=scenario.reference,
            current_estimate=scenario.nominal_current,
        )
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
        print(
            f'  seed {seed}: RMS position error {math.sqrt(np.mean(pos**2)) * 100:.2f} cm (max'
            f' {pos.max() * 100:.2f} cm), RMS heading error '
            f'{math.degrees(math.sqrt(np.mean(e[:, 2] ** 2))):.3f} deg;'
            f' demand beyond the thrusters on {saturated / len(e) * 100:.1f} % of samples;'
            f' sample-to-sample tau_c noise ~ {noise[0]:.0f} N, {noise[1]:.0f} N, {noise[2]:.0f} '
            'N m;'
            f' ControllerCore.step median {statistics.median(step_times) * 1e6:.0f} us'
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        '--problems', type=int, default=2000, help='problems per set (attainable, saturated)'
    )
    ap.add_argument('--repeat', type=int, default=5, help='interleaved passes over each set')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument(
        '--seeds', type=int, nargs='*', default=[0, 1, 2], help='plant noise seeds for tracking'
    )
    ap.add_argument('--no-tracking', action='store_true')
    args = ap.parse_args(argv)
    if args.problems < 1 or args.repeat < 1:
        ap.error('--problems and --repeat must be >= 1')
    bench_allocation(args.problems, args.repeat, args.seed)
    if not args.no_tracking:
        bench_tracking(args.seeds)
    return 0


if __name__ == '__main__':
    sys.exit(main())
