#!/usr/bin/env python3
"""
The sequential test's false-alarm budget: its largest statistic on closed-loop no-fault runs.

Runs the campaign's no-fault categories (fault_free, current, disturbance and their model_error_*
twins) through rov_eval.closed_loop with `sequential.test: cusum` and an alarm threshold out of
reach, so that the runs are those of (10) alone, and prints, per run, the largest max_i C_i where
its alarm would count (not in a settle or an injection: rov_fdd.sequential_test, supervisor.py
"Sequential test"), then the largest per category. fdd.yaml sequential.threshold_ns states the
measurement it was set from.

    .venv/bin/python scripts/sequential_calibration.py --seed 7 --per-category 3
"""

import argparse
import sys

from rov_eval.closed_loop import overlaid_fdd_params, run
from rov_eval.distribution import draw_scenarios, Params

NO_FAULT = ('fault_free', 'model_error_fault_free', 'current', 'model_error_current')
WITH_FORCES = ('disturbance', 'model_error_disturbance')


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--seed', type=int, default=7, help='campaign seed (default 7)')
    ap.add_argument('--per-category', type=int, default=3, help='runs per category (default 3)')
    a = ap.parse_args(argv)
    p = overlaid_fdd_params()
    p['sequential.test'] = 'cusum'
    p['sequential.threshold_ns'] = 1e12  # never alarms: the runs are (10)'s
    largest: dict[str, float] = {}
    cats = NO_FAULT + WITH_FORCES
    for spec in draw_scenarios(Params.load(), a.per_category * len(cats), a.seed, list(cats)):
        s = run(spec['scenario'], spec['seed'], fdd_params=p, plant_error=spec.get('plant_error'))
        peak = s['sequential']['max_statistic_ns']
        largest[spec['category']] = max(largest.get(spec['category'], 0.0), peak)
        print(f'{spec["id"]}: max statistic {peak:.1f} N s, {len(s["afd_phases"])} phase(s)')
    for c in cats:
        print(f'{c}: largest {largest.get(c, 0.0):.1f} N s')
    budget = max(largest.get(c, 0.0) for c in ('fault_free', 'model_error_fault_free'))
    print(f'fault-free runs (with and without model error): largest {budget:.1f} N s; threshold '
          f'{overlaid_fdd_params()["sequential.threshold_ns"]:g} N s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
