#!/usr/bin/env python3
"""
Benchmark: plant steps per second of the pure model (rov_sim.plant.Plant), one core.

Runs the `paper` scenario (current change, two faults: the schedule code is exercised) with a
varying thrust command, and the `step_sinusoid` scenario (inputs re-sampled every step), and
prints steps/s for step() alone and for step() + measure() + truth(). Target (issue 3):
>= 50,000 plant steps/s. Usage: .venv/bin/python scripts/bench_plant.py [--steps N] [--repeat R]
"""

import argparse
import math
import time

from rov_model.model import ModelParameters, ThrusterParameters
from rov_scenario.scenario import load_scenario
from rov_sim.plant import Plant


def commands(n: int) -> list[list[float]]:
    return [
        [1500.0 * math.sin(0.01 * k), 900.0, -700.0 * math.cos(0.02 * k), 1200.0] for k in range(n)
    ]


def bench(scenario: str, n: int, repeat: int, with_outputs: bool) -> float:
    params, thrusters = ModelParameters.from_yaml(), ThrusterParameters.from_yaml()
    us = commands(n)
    best = math.inf
    for r in range(repeat):
        plant = Plant(params, thrusters, load_scenario(scenario), seed=r)
        t0 = time.perf_counter()
        if with_outputs:
            for u in us:
                plant.step(u)
                plant.measure()
                plant.truth()
        else:
            for u in us:
                plant.step(u)
        best = min(best, time.perf_counter() - t0)
    return n / best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        '--steps',
        type=int,
        default=30000,
        help='plant steps per run (30000 = the 150 s paper run)',
    )
    ap.add_argument('--repeat', type=int, default=5, help='runs per case; the best is reported')
    args = ap.parse_args()
    for scenario in ('paper', 'step_sinusoid'):
        for outputs in (False, True):
            rate = bench(scenario, args.steps, args.repeat, outputs)
            what = 'step+measure+truth' if outputs else 'step'
            print(
                f'{scenario:14s} {what:19s} {rate:10.0f} steps/s  ({args.steps / rate * 1e3:.1f} '
                'ms per '
                f'{args.steps} steps; target >= 50000 steps/s for step)'
            )


if __name__ == '__main__':
    main()
