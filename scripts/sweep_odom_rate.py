#!/usr/bin/env python3
"""
Sweep of the odometry rate: one scenario through the whole graph at each --odom-rate.

Runs scripts/run_graph.py --odom-rate HZ (lockstep unless --mode) on --scenario for each rate of
--rates (default 10, 25, 50, 100, 200 Hz), one after another, and prints a Markdown table per
rate and AFD phase: detection time, decision, isolated thruster, r and W_hat after the phase,
scored against the scenario's faults by rov_eval.scoring.score_run (the campaign's rules and
its scoring.w_tolerance / failure_w_hat_max of campaign.yaml), then per rate whether the run is
correct and max |w_hat - w| at its end. Each run's summary.json stays in --out/<rate>hz.

    .venv/bin/python scripts/sweep_odom_rate.py [--scenario paper] [--rates 10,25,50,100,200]
        [--mode lockstep] [--out DIR] [--vehicle V]

Exit status 0 when every run finished (whatever its decisions), 1 when one failed.
"""

import argparse
import json
from pathlib import Path
import subprocess
import sys
import tempfile

from rov_eval.distribution import Params
from rov_eval.scoring import score_run
from rov_scenario.scenario import load_scenario, ScenarioError
import yaml

ROOT = Path(__file__).resolve().parent.parent
RUN_GRAPH = ROOT / 'scripts' / 'run_graph.py'


def category(doc: dict) -> str:
    """Return the campaign category score_run judges this scenario by (fault or no fault)."""
    faults = len(doc.get('faults') or [])
    return {0: 'current', 1: 'single'}.get(faults, 'two_faults')


def run_rate(rate: float, a: argparse.Namespace, out: Path) -> dict:
    """Run the graph at one odometry rate; its summary.json, or {'error': the last lines}."""
    cmd = [
        sys.executable,
        str(RUN_GRAPH),
        '--scenario',
        a.scenario,
        '--odom-rate',
        f'{rate:g}',
        '--mode',
        a.mode,
        '--out',
        str(out),
        '--no-figures',
        '--no-mcap',
        '--quiet',
    ]
    if a.vehicle:
        cmd += ['--vehicle', a.vehicle]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    summary = out / 'summary.json'
    if proc.returncode != 0 or not summary.is_file():
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        return {'error': f'exit {proc.returncode}: ' + ' | '.join(tail)}
    return json.loads(summary.read_text())


def table(rows: list[tuple[float, dict, dict]]) -> str:
    """Return the Markdown tables of the sweep (phases, then one line per rate)."""
    lines = [
        '| odom rate | AFD | detect (s) | decision | thruster | truth | scored | r (max) | '
        'w_hat after |',
        '|---|---|---|---|---|---|---|---|---|',
    ]
    totals = [
        '| odom rate | correct | max abs(w_hat - w) at the end | tracking RMSE (m) | wall (s) |',
        '|---|---|---|---|---|',
    ]
    for rate, result, score in rows:
        if 'error' in result:
            lines.append(f'| {rate:g} Hz | - | - | run failed: {result["error"]} | | | | | |')
            totals.append(f'| {rate:g} Hz | run failed | | | |')
            continue
        entries = score.get('entries', [])
        for i, ph in enumerate(result.get('afd_phases', [])):
            truth, scored = entries[i] if i < len(entries) else ('-', '-')
            r = ph.get('r')
            r_max = f'{max(r):.2e}' if r else '-'
            w = ', '.join(f'{v:.3f}' for v in ph['w_hat'])
            lines.append(
                f'| {rate:g} Hz | {i + 1} | {ph["t_detect"]:.2f} | {ph["decision"]} | '
                f'{ph["isolated_thruster"] or "-"} | {truth} | {scored} | {r_max} | [{w}] |'
            )
        for truth, scored in entries[len(result.get('afd_phases', [])):]:
            lines.append(f'| {rate:g} Hz | - | - | - | - | {truth} | {scored} | - | - |')
        w_err = max(abs(h - t) for h, t in zip(result['w_hat_final'], result['w_true_final']))
        totals.append(
            f'| {rate:g} Hz | {"yes" if score["correct"] else "no: " + score["reason"]} | '
            f'{w_err:.3f} | {result["tracking_rmse_m"]:.3f} | {result["wall_time_s"]:.1f} |'
        )
    return '\n'.join(lines) + '\n\n' + '\n'.join(totals)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--scenario', default='paper', help='bundled name or YAML path (paper)')
    ap.add_argument(
        '--rates', default='10,25,50,100,200', help='odometry rates, Hz, comma-separated'
    )
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--vehicle', default=None, help="run_graph's --vehicle")
    ap.add_argument('--out', type=Path, default=None, help='folder of the runs (default: temp)')
    a = ap.parse_args(argv)
    try:
        rates = [float(r) for r in a.rates.split(',') if r.strip()]
        scenario = load_scenario(a.scenario)
        doc = yaml.safe_load(Path(scenario.source).read_text())
        params = Params.load()
        w_tol = params.number('scoring.w_tolerance')
        f_max = params.number('scoring.failure_w_hat_max')
    except (ValueError, ScenarioError) as exc:
        print(f'sweep_odom_rate: {exc}', file=sys.stderr)
        return 2
    if not rates or any(not r > 0.0 for r in rates):
        print(f'sweep_odom_rate: --rates {a.rates!r}: expected rates > 0 Hz', file=sys.stderr)
        return 2
    base = a.out or Path(tempfile.mkdtemp(prefix='sweep_odom_rate_'))
    spec = {'id': 0, 'category': category(doc), 'seed': 0, 'scenario': doc}
    rows = []
    for rate in rates:
        result = run_rate(rate, a, base / f'{rate:g}hz')
        score = {} if 'error' in result else score_run(spec, result, None, w_tol, f_max)
        rows.append((rate, result, score))
        print(f'sweep_odom_rate: {rate:g} Hz done', file=sys.stderr, flush=True)
    print(f'scenario {scenario.name}, {a.mode}, runs in {base}\n')
    print(table(rows))
    return 1 if any('error' in r for _, r, _ in rows) else 0


if __name__ == '__main__':
    sys.exit(main())
