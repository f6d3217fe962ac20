#!/usr/bin/env python3
"""
The sequential test's false-alarm budget: its largest statistic on closed-loop no-fault runs.

Runs the campaign's no-fault categories (fault_free, current, disturbance and their model_error_*
twins) through rov_eval.closed_loop with `sequential.test: cusum` and an alarm threshold out of
reach, so that the runs are those of (10) alone, and prints, per run, the largest max_i C_i where
its alarm would count (not in a settle or an injection: rov_fdd.sequential_test, supervisor.py
"Sequential test"), then the largest per category. fdd.yaml sequential.threshold_ns states the
measurement it was set from. On another vehicle (--vehicle, its campaign distribution and its FDD
calibration, as campaign --vehicle) the same budget checks a calibration's threshold
(scripts/calibrate.py sets it from the calibration missions, rov_eval.calibration).

    .venv/bin/python scripts/sequential_calibration.py --seed 7 --per-category 3
    .venv/bin/python scripts/sequential_calibration.py --vehicle bluerov2_heavy --odom-rate 25
"""

import argparse
import sys

from rov_eval.closed_loop import overlaid_fdd_params, run
from rov_eval.distribution import campaign_file, draw_scenarios, Params

NO_FAULT = ('fault_free', 'model_error_fault_free', 'current', 'model_error_current')
WITH_FORCES = ('disturbance', 'model_error_disturbance')


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--seed', type=int, default=7, help='campaign seed (default 7)')
    ap.add_argument('--per-category', type=int, default=3, help='runs per category (default 3)')
    ap.add_argument('--vehicle', help='vehicle profile, as campaign --vehicle (default paper)')
    ap.add_argument('--fdd-params', help='FDD file over fdd.yaml and the profile calibration')
    ap.add_argument('--odom-rate', type=float, help='odometry rate, Hz (default fdd.rate_hz)')
    ap.add_argument(
        '--plant-error',
        type=float,
        help='plant error bound of the runs without model_error (default: none)',
    )
    a = ap.parse_args(argv)
    vehicle = None if a.vehicle in (None, 'paper') else a.vehicle
    p = overlaid_fdd_params(a.fdd_params, vehicle)
    threshold = p['sequential.threshold_ns']
    p['sequential.test'] = 'cusum'
    p['sequential.threshold_ns'] = 1e12  # never alarms: the runs are (10)'s
    largest: dict[str, float] = {}
    params = Params.load(campaign_file(None, vehicle))
    cats = list(NO_FAULT + WITH_FORCES)
    for spec in draw_scenarios(params, a.per_category * len(cats), a.seed, list(cats)):
        s = run(
            spec['scenario'],
            spec['seed'],
            fdd_params=p,
            plant_error=spec.get('plant_error', a.plant_error),
            vehicle=vehicle,
            odom_rate=a.odom_rate,
        )
        peak = s['sequential']['max_statistic_ns']
        largest[spec['category']] = max(largest.get(spec['category'], 0.0), peak)
        print(f'{spec["id"]}: max statistic {peak:.4g} N s, {len(s["afd_phases"])} phase(s)')
    for c in cats:
        print(f'{c}: largest {largest.get(c, 0.0):.4g} N s')
    budget = max(largest.get(c, 0.0) for c in ('fault_free', 'model_error_fault_free'))
    print(
        f'fault-free runs (with and without model error): largest {budget:.4g} N s; threshold '
        f'{threshold:g} N s'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
