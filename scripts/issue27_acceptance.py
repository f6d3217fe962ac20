#!/usr/bin/env python3
"""
Issue 27's acceptance numbers from a campaign.json (campaign --out FOLDER writes it).

Correct share overall and per category, fault decisions on runs without a fault, detection delay
of abrupt losses w <= 0.8 and of 0.8 < w <= 0.9, diagnosis delay, |w_hat - w| of single abrupt
faults and of all, and every run that is not correct with its reason.

    .venv/bin/python scripts/issue27_acceptance.py FOLDER/campaign.json
"""

import argparse
import json
import os
from pathlib import Path
import sys

import numpy as np


def pct(x: list, q: float, digits: int = 2) -> str:
    return f'{np.percentile(x, q):.{digits}f}' if len(x) else '-'


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('campaign', type=Path, help='a campaign.json')
    d = json.loads(ap.parse_args().campaign.read_text())
    runs = [r for r in d['runs'] if r.get('correct') is not None]
    correct = sum(r['correct'] for r in runs)
    print(f'scored {len(runs)} of {len(d["runs"])}, correct {correct} '
          f'({100 * correct / max(len(runs), 1):.1f} %)')
    cats: dict[str, list] = {}
    for r in runs:
        cats.setdefault(r['category'], []).append(r['correct'])
    print('per category: ' + ', '.join(f'{c} {sum(v)}/{len(v)}' for c, v in cats.items()))
    nofault = [r for r in runs if not r['faults']]
    print(f'fault decisions on no-fault runs: {sum(r["false_fault_decisions"] for r in nofault)} '
          f'in {sum(r["false_fault_decisions"] > 0 for r in nofault)} of {len(nofault)} runs; '
          f'on all runs {sum(r["false_fault_decisions"] for r in runs)}')
    abrupt = [(f, r) for r in runs for f in r['faults'] if f.get('kind') == 'abrupt']
    for name, sel in (
        ('abrupt w <= 0.8', [f for f, _ in abrupt if f['w'] <= 0.8]),
        ('abrupt 0.8 < w <= 0.9', [f for f, _ in abrupt if 0.8 < f['w'] <= 0.9]),
    ):
        delays = [f['detection_delay_s'] for f in sel if f['detection_delay_s'] is not None]
        print(f'{name}: n {len(sel)}, isolated {sum(f["isolated"] for f in sel)}, detection '
              f'delay (n {len(delays)}) median {pct(delays, 50)} p95 {pct(delays, 95)}')
    faults = [f for r in runs for f in r['faults']]
    diag = [f['diagnosis_delay_s'] for f in faults if f.get('diagnosis_delay_s') is not None]
    print(f'diagnosis delay (n {len(diag)}): median {pct(diag, 50)} p95 {pct(diag, 95)}')
    single = ('single', 'model_error_single', 'failure')
    for name, sel in (
        ('single abrupt', [f for f, r in abrupt if r['category'] in single]),
        ('model_error_single', [f for f, r in abrupt if r['category'] == 'model_error_single']),
        ('all faults', faults),
    ):
        err = [f['abs_w_error'] for f in sel if f.get('abs_w_error') is not None]
        print(f'|w_hat - w| {name}: n {len(err)}, median {pct(err, 50, 4)}, p95 {pct(err, 95, 4)}')
    wrong = [r for r in runs if not r['correct']]
    print(f'not correct: {len(wrong)}')
    for r in wrong:
        print(f'  {r["id"]}: {r["reason"]}')
    return 0


if __name__ == '__main__':
    try:
        raise SystemExit(main())
    except BrokenPipeError:  # a reader that stopped early (| head): no traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        raise SystemExit(0) from None
