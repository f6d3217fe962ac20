#!/usr/bin/env python3
"""
How much of |w_hat - w| under plant/model error the scale of the null-space injection explains.

Reads a campaign's cache (campaign --plant-error B), redraws each run's plant factors from its seed
(rov_sim.plant_error) and, over the isolated single abrupt faults, correlates w_hat - w with
(1 - k)(1 - w) for scales k built from the factors (docs/CAMPAIGN.md, issue 24, seed 41): the
injection in null(B W_hat) sees a loss only up to the plant's scale against the model.

    .venv/bin/python scripts/w_hat_model_error.py CAMPAIGN_OUT_FOLDER
"""

import argparse
import glob
import json
from pathlib import Path

import numpy as np
from rov_sim.plant_error import draw_plant_error

FACTORS = ('gain', 'p1', 'p6', 'p2', 'p7', 'time_constant', 'alpha')


def rows(folder: Path) -> np.ndarray:
    """Return (w_hat - w, 1 - w, factors...) of each isolated single abrupt fault of the cache."""
    out = []
    for f in glob.glob(str(folder / 'cache' / '*.json')):
        d = json.loads(Path(f).read_text())
        run, res = d['run'], d['result']
        faults = run['scenario'].get('faults', [])
        if not run.get('plant_error') or len(faults) != 1 or 'error' in res:
            continue
        fault = faults[0]
        i = fault['thruster'] - 1
        if fault.get('kind', 'abrupt') != 'abrupt' or not any(
            p.get('decision') == 'fault' and p.get('isolated_thruster') == i + 1
            for p in res['afd_phases']
        ):
            continue
        pe = run['plant_error']
        fac = pe if isinstance(pe, dict) else draw_plant_error(pe, run['seed'])
        values = [fac['gain'][0], *(fac[n] for n in FACTORS[1:])]
        out.append((res['w_hat_final'][i] - fault['w'], 1.0 - fault['w'], *values))
    return np.array(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('folder', type=Path, help="a campaign's output folder (its cache/)")
    a = rows(ap.parse_args().folder)
    if len(a) < 3:
        print('fewer than 3 isolated single faults with plant error')
        return 1
    e, one_w = a[:, 0], a[:, 1]
    f = dict(zip(FACTORS, a[:, 2:].T))
    print(f'n {len(a)}, |w_hat - w| median {np.median(abs(e)):.4f}, p95 '
          f'{np.percentile(abs(e), 95):.4f}, share over 0.05 {np.mean(abs(e) > 0.05):.3f}')
    scales = {
        'gain': f['gain'],
        'gain / p1': f['gain'] / f['p1'],
        'gain / sqrt(p1 p6)': f['gain'] / np.sqrt(f['p1'] * f['p6']),
    }
    for name, k in scales.items():
        pred = (1.0 - k) * one_w
        print(f'k = {name:20s} r {np.corrcoef(e, pred)[0, 1]:.3f}, slope '
              f'{np.polyfit(pred, e, 1)[0]:.2f}')
    x = np.column_stack([one_w * (v - 1.0) for v in f.values()])
    coef, *_ = np.linalg.lstsq(x, e, rcond=None)
    res = e - x @ coef
    print(f'least squares on ({", ".join(FACTORS)}) - 1, times (1 - w): R^2 '
          f'{1.0 - res.var() / e.var():.3f}, residual p95 {np.percentile(abs(res), 95):.4f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
