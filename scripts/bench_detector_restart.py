#!/usr/bin/env python3
"""
How long the detector's residual takes to settle after a restart on a moving vehicle (issue 28).

A detector node that restarts (after an input gap longer than detection.max_gap_s, a stale
input, or a crash of its process) starts its observer (6)-(7) at the current sample and its LPF
(9) from rest, while the vehicle moves. Detection stays off for detection.warmup_s after it. This
script measures the transient that the warm-up must cover. It runs a scenario in the closed loop
(rov_eval.closed_loop, record=True) and keeps the detector's inputs. At every `--every` s from
3 s on, it starts a new detector (rov_fdd.config.build_detector, the node's) on the same inputs.
It prints the largest ||Xi xi_eq|| / threshold of (10) over all restarts, per half second since
the restart, next to the largest of the detector that ran from the start. Prints numbers; asserts
nothing.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from rov_eval import closed_loop
from rov_fdd.config import build_detector, load_fdd_params
from rov_model.model import DEFAULT_VEHICLE_FILE, ModelParameters


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--scenario', default='nominal', help='a fault-free scenario (name or YAML)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--every', type=float, default=2.5, help='s between restarts')
    ap.add_argument('--horizon', type=float, default=10.0, help='s after a restart measured')
    a = ap.parse_args(argv)
    run = closed_loop.run(a.scenario, a.seed, record=True)
    if run['afd_phases']:
        print(f'bench_detector_restart: {a.scenario} has AFD phases: use a fault-free scenario')
        return 2
    inputs = run['trace']['detector_input']
    t = np.array([row[0] for row in inputs])
    p = dict(load_fdd_params(closed_loop.DEFAULT_FDD_FILE))
    vehicle = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
    warmup = float(p['detection.warmup_s'])

    def ratios(start: int, stop: int) -> np.ndarray:
        detector = build_detector(p, vehicle)
        out = [detector.step(*row) for row in inputs[start:stop]]
        return np.array([o.norm / o.threshold if o.valid else math.nan for o in out])

    continuous = ratios(0, len(inputs))
    after_warmup = continuous[t >= t[0] + warmup]
    bins = np.arange(0.0, a.horizon, 0.5)
    worst = np.zeros(len(bins))
    restarts = 0
    for t_restart in np.arange(3.0, t[-1] - a.horizon, a.every):
        i0 = int(np.searchsorted(t, t_restart))
        i1 = int(np.searchsorted(t, t_restart + a.horizon))
        r, since = ratios(i0, i1), t[i0:i1] - t[i0]
        for j, b in enumerate(bins):
            sel = (since >= b) & (since < b + 0.5) & np.isfinite(r)
            if sel.any():
                worst[j] = max(worst[j], float(r[sel].max()))
        restarts += 1
    print(
        f'bench_detector_restart: {a.scenario}, seed {a.seed}, {restarts} restarts every '
        f'{a.every:g} s; detection.warmup_s = {warmup:g} s'
    )
    print(
        f'  the detector running from the start, after its warm-up: max ||Xi xi_eq|| / threshold '
        f'{np.nanmax(after_warmup):.3f}'
    )
    for b, w in zip(bins, worst):
        print(f'  {b:4.1f}-{b + 0.5:4.1f} s after a restart: max {w:.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
