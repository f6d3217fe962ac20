"""The campaign's report: campaign.md (tables), campaign.json (everything) and PNG plots."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from rov_eval.scoring import DECISIONS, DELAY_TARGET_S, TRUTH


def fmt_pct(x) -> str:
    return 'invalid' if x is None else f'{100.0 * x:.1f} %'


def fmt_stat(s: dict, fmt: str = '{:.3f}') -> str:
    if not s['n']:
        return '-'
    return f'{fmt.format(s["median"])} / {fmt.format(s["p95"])}'


def fmt_rate(x) -> str:
    return 'invalid' if x is None else f'{x:.2f}'


def markdown(meta: dict, summary: dict, scores: list[dict]) -> str:
    lines = [
        f'# Diagnosis campaign: {meta["runs"]} runs, seed {meta["seed"]}, {meta["runner"]}, '
        f'{meta["duration_s"]:g} s each',
        '',
    ]
    if meta.get('requested_runs', meta['runs']) != meta['runs']:
        lines += [
            f'Interrupted campaign (`--cached-only`): the first {meta["runs"]} of '
            f'{meta["requested_runs"]} scenarios, up to the first whose run is not in the cache; '
            f'{meta.get("missing", 0)} runs not done.',
            '',
        ]
    lines += _category_table(summary)
    lines += _overall_notes(meta, summary['overall'])
    lines += _confusion_table(summary['overall']['confusion'])
    lines += _runs_not_correct(meta, scores)
    return '\n'.join(lines)


def _category_table(summary: dict) -> list[str]:
    """Return the per-category table (and the overall row)."""
    lines: list[str] = []
    lines += [
        '| category | runs | correct | isolated faults | abs(w_hat - w) med / p95 '
        '| detection delay s med / p95 | abrupt w <= 0.8: detection delay s med / p95 '
        '| diagnosis delay s med / p95 | false alarms / h | RMSE excess m med / p95 | invalid |',
        '|---|---|---|---|---|---|---|---|---|---|---|',
    ]
    rows = list(summary['categories'].items()) + [('**overall**', summary['overall'])]
    for name, m in rows:
        iso = (
            '-'
            if not m['faults']
            else f'{m["isolated"]}/{m["faults"]} ({fmt_pct(m["isolation_rate"])})'
        )
        lines.append(
            f'| {name} | {m["runs"]} | {m["correct"]} ({fmt_pct(m["correct_rate"])}) | {iso} | '
            f'{fmt_stat(m["abs_w_error"])} | {fmt_stat(m["detection_delay_s"], "{:.2f}")} | '
            f'{fmt_stat(m["detection_delay_abrupt_s"], "{:.2f}")} | '
            f'{fmt_stat(m["diagnosis_delay_s"], "{:.2f}")} | '
            f'{fmt_rate(m["false_alarms_per_hour"])} | '
            f'{fmt_stat(m["rmse_excess_m"])} | {m["invalid"]} |'
        )
    return lines


def _overall_notes(meta: dict, o: dict) -> list[str]:
    """Return the paragraphs under the table: abrupt faults, late detections, speed."""
    lines: list[str] = []
    rate = meta.get('runs_per_min_per_core')
    lines += [
        '',
        f'Abrupt faults with w <= 0.8: detection delay median / p95 '
        f'{fmt_stat(o["detection_delay_abrupt_s"], "{:.2f}")} s '
        f'({o["detection_delay_abrupt_s"]["n"]} faults). Single-fault runs (single, failure): '
        f'abs(w_hat - w) median / p95 {fmt_stat(o["abs_w_error_single"])}. '
        f'Fault decisions without a fault: {o["false_fault_decisions"]}. Phases that named a '
        f'known faulty thruster again (refinements): {o.get("refinements", 0)}.',
    ]
    late = o.get('late_abrupt')
    if late and late['faults']:
        lines += [
            '',
            f'Of those {late["faults"]} faults, {late["late"]} were detected more than '
            f'{DELAY_TARGET_S:g} s after their onset (a p95 of {DELAY_TARGET_S:g} s allows '
            f'{int(0.05 * late["faults"])}).',
        ]
        if late['late_by_bound'] is not None:
            lines[-1] += (
                f' For {late["late_by_bound"]} of them the residual that the fault itself makes '
                f'stays under (10) until later than {DELAY_TARGET_S:g} s, filtered by (9) as the '
                'detector filters it (rov_eval.detection_bound: no detector on this residual '
                'and threshold sees them sooner); the others were late for what the supervisor, '
                'the noise or a disturbance added. Detection-delay bound of these faults, median '
                f'/ p95: {fmt_stat(o["detection_bound_abrupt_s"], "{:.2f}")} s.'
            )
    if rate is not None:
        lines += [
            '',
            f'{meta["executed"]} runs in {meta["wall_s"]:.0f} s wall on {meta["workers"]} '
            f'worker(s): {rate:.1f} runs/min/core.',
        ]
    return lines


def _confusion_table(conf: dict) -> list[str]:
    """Return the decisions-against-truth section."""
    lines: list[str] = []
    lines += [
        '',
        '## Decisions against truth (all runs)',
        '',
        '| truth \\ decision | ' + ' | '.join(DECISIONS) + ' |',
        '|---' * (len(DECISIONS) + 1) + '|',
    ]
    for t in TRUTH:
        lines.append(f'| {t} | ' + ' | '.join(str(conf[t][d]) for d in DECISIONS) + ' |')
    lines += [
        '',
        'Rows: each AFD phase (truth "fault" when a fault was pending at the end of its '
        'injection), each '
        'fault no phase covered, each run without fault and without phase ("no fault / not '
        'detected"). '
        'Definitions: rov_eval.scoring.',
        '',
    ]
    return lines


def _runs_not_correct(meta: dict, scores: list[dict]) -> list[str]:
    """Return the runs that were not correct, and the closing line."""
    lines: list[str] = []
    wrong = [s for s in scores if s['correct'] is not True]
    lines += [f'## Runs not correct ({len(wrong)})', '']
    if wrong:
        lines += ['| run | seed | verdict | why |', '|---|---|---|---|']
        for s in wrong:
            verdict = 'invalid' if s['correct'] is None else 'wrong'
            reason = s['reason'].replace('|', '\\|')
            lines.append(f'| {s["id"]} | {s["seed"]} | {verdict} | {reason} |')
    else:
        lines.append('none')
    lines += [
        '',
        f'{meta["executed"]} runs executed, {meta["cached"]} from the cache, {meta["wall_s"]:.0f} '
        's wall '
        f'(each scenario runs with its fault-free twin).',
        '',
    ]
    return lines


def _clean(x):
    """JSON without NaN/inf (null instead)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    return x


def plots(out: Path, summary: dict, scores: list[dict]) -> list[Path]:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    cats = list(summary['categories'])
    return [
        _plot_correct(plt, out, summary, scores, cats),
        _plot_delays(plt, out, scores, cats),
        _plot_confusion(plt, out, summary),
    ]


def _plot_correct(plt, out: Path, summary: dict, scores: list[dict], cats: list) -> Path:
    """Draw campaign_correct.png: correct runs, isolated faults, identification errors."""
    per = summary['categories']
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    y = np.arange(len(cats))
    axes[0].barh(
        y,
        [100.0 * (per[c]['correct_rate'] or 0.0) for c in cats],
        color='tab:blue',
        label='correct runs',
    )
    iso = [
        100.0 * per[c]['isolation_rate'] if per[c]['isolation_rate'] is not None else np.nan
        for c in cats
    ]
    axes[0].plot(iso, y, 'o', color='tab:orange', label='isolated faults')
    axes[0].set_yticks(y, cats)
    axes[0].invert_yaxis()
    axes[0].set_xlim(0, 102)
    axes[0].set_xlabel('%')
    axes[0].set_title('correct runs and isolated faults per category')
    axes[0].legend(loc='upper center', bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)
    data = [
        [
            f['abs_w_error']
            for s in scores
            if s['category'] == c and s['correct'] is not None
            for f in s['faults']
        ]
        for c in cats
    ]
    keep = [i for i, d in enumerate(data) if d]
    if keep:
        axes[1].boxplot([data[i] for i in keep], whis=(5, 95))
        axes[1].set_xticks(
            range(1, len(keep) + 1), [cats[i] for i in keep], rotation=30, ha='right', fontsize=8
        )
    axes[1].set_yscale('symlog', linthresh=0.01)
    axes[1].set_ylim(bottom=0.0)
    axes[1].set_ylabel('|w_hat - w| at the end (whiskers 5-95 %)')
    axes[1].set_title('identification error per fault')
    fig.tight_layout()
    path = out / 'campaign_correct.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _plot_delays(plt, out: Path, scores: list[dict], cats: list) -> Path:
    """Draw campaign_delays.png: detection and diagnosis delays per category."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, key, title in (
        (axes[0], 'detection_delay_s', 'detection delay'),
        (axes[1], 'diagnosis_delay_s', 'diagnosis delay (end of the isolating injection)'),
    ):
        data = [
            [
                f[key]
                for s in scores
                if s['category'] == c
                for f in s['faults']
                if f[key] is not None
            ]
            for c in cats
        ]
        keep = [i for i, d in enumerate(data) if d]
        if keep:
            ax.boxplot([data[i] for i in keep], whis=(5, 95))
            ax.set_xticks(
                range(1, len(keep) + 1),
                [cats[i] for i in keep],
                rotation=30,
                ha='right',
                fontsize=8,
            )
        ax.set_ylabel('s after the fault onset (whiskers 5-95 %)')
        ax.set_title(title)
    fig.tight_layout()
    path = out / 'campaign_delays.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _plot_confusion(plt, out: Path, summary: dict) -> Path:
    """Draw campaign_confusion.png: decisions against truth."""
    conf = summary['overall']['confusion']
    m = np.array([[conf[t][d] for d in DECISIONS] for t in TRUTH])
    fig, ax = plt.subplots(figsize=(7.5, 2.8))
    ax.imshow(m, cmap='Blues')
    for (i, j), v in np.ndenumerate(m):
        ax.text(
            j, i, str(v), ha='center', va='center', color='white' if v > m.max() / 2 else 'black'
        )
    ax.set_xticks(range(len(DECISIONS)), DECISIONS, fontsize=8)
    ax.set_yticks(range(len(TRUTH)), TRUTH)
    ax.set_xlabel('decision')
    ax.set_ylabel('truth')
    ax.set_title('decisions against truth (all runs)')
    fig.tight_layout()
    path = out / 'campaign_confusion.png'
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def write_report(out: Path, meta: dict, summary: dict, scores: list[dict]) -> dict[str, Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    md = out / 'campaign.md'
    md.write_text(markdown(meta, summary, scores))
    js = out / 'campaign.json'
    js.write_text(
        json.dumps(_clean({'meta': meta, 'summary': summary, 'runs': scores}), indent=1) + '\n'
    )
    return {'markdown': md, 'json': js, 'plots': plots(out, summary, scores)}
