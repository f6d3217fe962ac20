"""
Two campaigns side by side: one table per category, and the runs whose verdict differs.

For comparing two detectors or configurations on the same scenarios (issue 27: (10) alone
against (10) + the sequential test). Reads two campaign.json files written by `campaign`;
the scenarios must be the same (same seed, runs and distribution), else the comparison is
refused, because per-category numbers of different scenarios do not compare.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys

from rov_eval.report import fmt_pct, fmt_rate, fmt_stat

_ROWS = (
    ('correct', lambda m: f'{m["correct"]}/{m["runs"]} ({fmt_pct(m["correct_rate"])})'),
    (
        'isolated faults',
        lambda m: '-' if not m['faults'] else f'{m["isolated"]}/{m["faults"]}',
    ),
    ('abs(w_hat - w) med / p95', lambda m: fmt_stat(m['abs_w_error'])),
    ('detection delay s med / p95', lambda m: fmt_stat(m['detection_delay_s'], '{:.2f}')),
    (
        'abrupt w <= 0.8: detection delay s med / p95',
        lambda m: fmt_stat(m['detection_delay_abrupt_s'], '{:.2f}'),
    ),
    ('diagnosis delay s med / p95', lambda m: fmt_stat(m['diagnosis_delay_s'], '{:.2f}')),
    ('fault decisions without a fault', lambda m: str(m['false_fault_decisions'])),
    ('false alarms / h', lambda m: fmt_rate(m['false_alarms_per_hour'])),
    ('invalid', lambda m: str(m['invalid'])),
)
"""The rows of each category's table: a label and how a summary entry prints."""


class CampaignMismatch(ValueError):
    """The two campaigns did not run the same scenarios."""


def load(path: Path) -> dict:
    """Return campaign.json's contents; a clear error for a file that is not one."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f'{path}: not a readable campaign.json ({exc})') from None
    if not isinstance(data, dict) or not {'meta', 'summary', 'runs'} <= set(data):
        raise ValueError(f'{path}: not a campaign.json (needs meta, summary and runs)')
    return data


def check_same_scenarios(a: dict, b: dict) -> None:
    """Raise CampaignMismatch unless both ran the same run ids with the same seeds."""
    ids_a = [(r['id'], r['seed']) for r in a['runs']]
    ids_b = [(r['id'], r['seed']) for r in b['runs']]
    if ids_a != ids_b:
        only = sorted(set(ids_a) ^ set(ids_b))[:3]
        raise CampaignMismatch(
            f'the campaigns ran other scenarios ({len(ids_a)} and {len(ids_b)} runs; '
            f'for example {only}): compare campaigns of one seed, size and distribution'
        )


def markdown(a: dict, b: dict, labels: tuple[str, str]) -> str:
    """Return the side-by-side report of campaigns a and b."""
    check_same_scenarios(a, b)
    lines = [
        f'# Two campaigns side by side: {labels[0]} | {labels[1]}',
        '',
        f'{a["meta"]["runs"]} scenarios, seed {a["meta"]["seed"]}, vehicle '
        f'{a["meta"].get("vehicle")}, plant error {a["meta"].get("plant_error")}, odometry '
        f'{a["meta"].get("odom_rate") or "every physics step"}. FDD parameters: '
        f'{labels[0]} = {a["meta"].get("fdd_params")}, {labels[1]} = '
        f'{b["meta"].get("fdd_params")}.',
        '',
    ]
    cats = list(a['summary']['categories']) + ['overall']
    for cat in cats:
        ma = a['summary']['overall'] if cat == 'overall' else a['summary']['categories'][cat]
        mb = b['summary']['overall'] if cat == 'overall' else b['summary']['categories'][cat]
        lines += [f'## {cat}', '', f'| | {labels[0]} | {labels[1]} |', '|---|---|---|']
        lines += [f'| {label} | {cell(ma)} | {cell(mb)} |' for label, cell in _ROWS]
        lines.append('')
    lines += _verdicts_that_differ(a, b, labels)
    return '\n'.join(lines)


def _verdicts_that_differ(a: dict, b: dict, labels: tuple[str, str]) -> list[str]:
    """Return the table of runs correct in one campaign and not in the other."""
    differ = [(ra, rb) for ra, rb in zip(a['runs'], b['runs']) if ra['correct'] != rb['correct']]
    lines = [f'## Runs whose verdict differs ({len(differ)})', '']
    if not differ:
        return lines + ['none', '']
    lines += [f'| run | {labels[0]} | {labels[1]} |', '|---|---|---|']
    for ra, rb in differ:
        lines.append(f'| {ra["id"]} | {_verdict(ra)} | {_verdict(rb)} |')
    return lines + ['']


def _verdict(run: dict) -> str:
    word = {True: 'correct', False: 'wrong', None: 'invalid'}[run['correct']]
    reason = run.get('reason', '').replace('|', '\\|')
    return f'{word}: {reason}' if reason else word


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='campaign_compare', description=__doc__.split('\n\n')[0])
    ap.add_argument('first', type=Path, help="the first campaign's campaign.json")
    ap.add_argument('second', type=Path, help="the second campaign's campaign.json")
    ap.add_argument('--labels', default='A,B', help='two comma-separated column labels')
    ap.add_argument('--out', type=Path, help='write the markdown here (default: stdout)')
    args = ap.parse_args(argv)
    labels = tuple(args.labels.split(','))
    if len(labels) != 2:
        print('campaign_compare: --labels takes two comma-separated names', file=sys.stderr)
        return 2
    try:
        text = markdown(load(args.first), load(args.second), (labels[0], labels[1]))
    except ValueError as exc:
        print(f'campaign_compare: {exc}', file=sys.stderr)
        return 2
    if args.out is None:
        try:
            print(text, flush=True)
        except BrokenPipeError:  # a reader that stopped early (| head): no traceback
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    else:
        args.out.write_text(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
