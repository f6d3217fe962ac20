"""
Monte Carlo diagnosis campaign.

N seeded random scenarios through the closed loop, scored against truth.

    campaign --runs 200 --seed 1 --workers 2             # local worker processes
    campaign --runs 2000 --scheduler tcp://HOST:8786     # a Dask distributed cluster
    campaign --runs 20 --graph --workers 1               # through the multi-process node graph

The scenarios come from rov_eval.distribution (categories and every bound in
config/campaign.yaml), the scoring and the meaning of "correct" per category from
rov_eval.scoring. Each scenario runs with its fault-free twin (same mission, seed and reference,
no event) for the tracking RMSE excess.

Every run is cached in <cache>/<key>.json, key = SHA-256 of the run's definition (scenario
document, seed, runner) and of the code version (the source and parameter files of the packages the
run executes), so an interrupted campaign resumes and a second call with the same definitions runs
nothing; a code change reruns everything. The results: <out>/campaign.md, campaign.json and PNG
plots.

Runs execute in this process (--workers 1), in local worker processes (--workers N), or as tasks of
a dask.distributed Client (--scheduler ADDRESS; every worker needs these packages installed). The
process that calls writes the cache, so the workers need no shared file system.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import json
import math
import multiprocessing
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

from rov_eval.distribution import (
    campaign_file,
    CampaignError,
    CATEGORIES,
    draw_scenarios,
    fault_free_twin,
    Params,
)
from rov_eval.scoring import aggregate, score_run
import yaml

RESULT_KEYS = (
    'scenario',
    'sim_time_s',
    'wall_time_s',
    'afd_phases',
    'w_hat_final',
    'w_true_final',
    'tracking_rmse_m',
    'max_tracking_error_m',
    'phases_detail',
    'detection_bounds',
)
DEFAULT_GRAPH_SCRIPT = Path(__file__).resolve().parents[3] / 'scripts' / 'run_graph.py'
CODE_PACKAGES = (
    'rov_msgs_py',
    'rov_model',
    'ros_param_file',
    'rov_scenario',
    'rov_sim',
    'rov_control',
    'rov_fdd',
)


def code_version(runner: str, graph_script: Path | None = None) -> str:
    """
    Return the SHA-256 of the code and parameter files a run executes.

    SHA-256 over the .py and .yaml files of the packages a run executes (and the closed loop, or
    the graph script): the part of the cache key that a code or parameter change invalidates.
    """
    import importlib

    files = [Path(__file__).with_name(f) for f in ('closed_loop.py', 'detection_bound.py')]
    for name in CODE_PACKAGES:
        root = Path(importlib.import_module(name).__file__).parent
        files += sorted(
            p
            for p in root.rglob('*')
            if p.suffix in ('.py', '.yaml') and '__pycache__' not in p.parts
        )
    if runner == 'graph':
        files.append(Path(graph_script or DEFAULT_GRAPH_SCRIPT))
    h = hashlib.sha256()
    for f in files:
        h.update(f.name.encode() + b'\0' + f.read_bytes() + b'\0')
    return h.hexdigest()[:16]


def run_key(run: dict, code: str) -> str:
    """
    Return the cache key of a run.

    Its definition without the scenario's name (a label that changes no result, so that a
    fault_free scenario and its twin are one run) and the code version.
    """
    scenario = {k: v for k, v in run['scenario'].items() if k != 'name'}
    text = json.dumps(
        {'run': dict(run, scenario=scenario), 'code': code}, sort_keys=True, separators=(',', ':')
    )
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def execute(run: dict, graph_script: str | None = None) -> dict:
    """
    One run {'scenario': document, 'seed', 'runner'}: the summary (RESULT_KEYS), or {'error': ...}.

    Module-level and self-contained so that worker processes and Dask workers can call it.
    """
    try:
        if run['runner'] == 'graph':
            return _execute_graph(run, Path(graph_script or DEFAULT_GRAPH_SCRIPT))
        from rov_eval.closed_loop import run as closed_loop_run

        s = closed_loop_run(
            run['scenario'],
            run['seed'],
            run.get('fdd_params'),
            vehicle=run.get('vehicle'),
            plant_error=run.get('plant_error'),
            odom_rate=run.get('odom_rate'),
        )
        return {k: s[k] for k in RESULT_KEYS}
    except Exception as exc:  # a run that fails is reported (invalid), the campaign goes on
        return {'error': f'{type(exc).__name__}: {exc}'}


def _execute_graph(run: dict, script: Path) -> dict:
    from rov_msgs_py.domain_claims import next_domain_id
    from rov_msgs_py.domain_claims import release as release_domain

    if not script.is_file():
        return {'error': f'no graph script {script}'}
    if run.get('plant_error') is not None or run.get('fdd_params') is not None:
        return {'error': 'the graph runner takes no plant error or FDD parameters (closed loop)'}
    with tempfile.TemporaryDirectory(prefix='campaign-graph-') as tmp:
        scenario = Path(tmp) / 'scenario.yaml'
        scenario.write_text(yaml.safe_dump(run['scenario'], sort_keys=False))
        # a domain per run, claimed on this host (rov_msgs_py.domain_claims), keeps concurrent
        # graphs and tests apart
        domain = next_domain_id()
        cmd = [
            sys.executable,
            str(script),
            '--scenario',
            str(scenario),
            '--seed',
            str(run['seed']),
            '--out',
            str(Path(tmp) / 'out'),
            '--no-mcap',
            '--no-figures',
            '--quiet',
            '--domain',
            str(domain),
        ]
        if run.get('vehicle'):
            cmd += ['--vehicle', str(run['vehicle'])]
        if run.get('odom_rate') is not None:
            cmd += ['--odom-rate', f"{float(run['odom_rate']):g}"]
        timeout = 60.0 + 2.0 * float(run['scenario']['duration_s'])
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {'error': f'graph run did not finish within {timeout:.0f} s'}
        finally:
            release_domain(domain)
        summary_file = Path(tmp) / 'out' / 'summary.json'
        if proc.returncode != 0 or not summary_file.is_file():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
            return {'error': f'graph run exited with {proc.returncode}: ' + ' | '.join(tail)}
        s = json.loads(summary_file.read_text())
    return {k: s.get(k) for k in RESULT_KEYS}


class Cache:
    """
    One JSON file per run, named by its key.

    Written atomically, so an interrupt loses at most the runs in flight.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def get(self, key: str) -> dict | None:
        try:
            return json.loads((self.folder / f'{key}.json').read_text())['result']
        except (OSError, ValueError, KeyError):
            return None

    def put(self, key: str, run: dict, result: dict) -> None:
        tmp = self.folder / f'.{key}.{os.getpid()}.tmp'
        tmp.write_text(json.dumps({'run': run, 'result': result}))
        os.replace(tmp, self.folder / f'{key}.json')


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit='run', disable=not enabled, dynamic_ncols=True, file=sys.stderr)


def execute_all(
    todo: dict[str, dict], cache: Cache, workers: int, scheduler, graph_script, progress: bool
) -> None:
    """Execute the runs not in the cache and cache each as it completes."""
    bar = _progress(len(todo), progress)
    try:
        if scheduler is not None:
            _run_dask(todo, cache, scheduler, graph_script, bar)
        elif workers == 1:
            for key, run in todo.items():
                cache.put(key, run, execute(run, graph_script))
                bar.update()
        else:
            ctx = multiprocessing.get_context('spawn')
            with concurrent.futures.ProcessPoolExecutor(
                max_workers=workers, mp_context=ctx
            ) as pool:
                futures = {
                    pool.submit(execute, run, graph_script): key for key, run in todo.items()
                }
                try:
                    for fut in concurrent.futures.as_completed(futures):
                        key = futures[fut]
                        cache.put(key, todo[key], fut.result())
                        bar.update()
                except BaseException:
                    for fut in futures:
                        fut.cancel()
                    raise
    finally:
        bar.close()


def _run_dask(todo: dict[str, dict], cache: Cache, scheduler, graph_script, bar) -> None:
    from distributed import as_completed, Client

    client = scheduler if isinstance(scheduler, Client) else None
    own = client is None
    if own:
        try:
            client = Client(scheduler, timeout='10s')
        except (OSError, TimeoutError, ValueError) as exc:
            raise CampaignError(
                f'cannot connect to the Dask scheduler at {scheduler}: {exc}'
            ) from None
    try:
        futures = {
            client.submit(execute, run, graph_script, key=f'rov-run-{key}', pure=False): key
            for key, run in todo.items()
        }
        for fut in as_completed(futures):
            key = futures[fut]
            try:
                result = fut.result()
            except (
                Exception
            ) as exc:  # a worker lost or killed: that run is invalid, not the campaign
                result = {'error': f'dask task failed: {type(exc).__name__}: {exc}'}
            cache.put(key, todo[key], result)
            bar.update()
    finally:
        if own:
            client.close()


def run_campaign(
    specs: list[dict],
    params: Params,
    cache_dir: Path,
    workers: int = 1,
    scheduler=None,
    graph: bool = False,
    graph_script: str | None = None,
    progress: bool = False,
    cached_only: bool = False,
    options: dict | None = None,
) -> dict:
    """
    Run (or take from the cache) every scenario of `specs` and its fault-free twin, and score them.

    scheduler: None (local), a Dask scheduler address, or a distributed.Client.
    cached_only: run nothing; score the first scenarios, up to the first whose result is not in
    the cache (an interrupted campaign). Returns {'scores': [per-run score], 'specs': the
    scenarios scored, 'executed': runs executed now, 'cached': runs taken from the cache,
    'missing': runs not in the cache (cached_only), 'code_version'}.
    options: {'vehicle': profile, 'fdd_params': flat FDD parameters, 'plant_error': bound,
    'odom_rate': Hz} of every run (campaign --vehicle, --fdd-params, --plant-error, --odom-rate);
    keys left out, None or {} leave the runs (and their cache keys) as without them.
    """
    extra = {k: v for k, v in (options or {}).items() if v is not None}
    runner = 'graph' if graph else 'closed_loop'
    code = code_version(runner, Path(graph_script) if graph_script else None)
    cache = Cache(cache_dir)
    runs: dict[str, dict] = {}
    pairs = []
    for spec in specs:
        # a model-error scenario's plant (distribution.MODEL_ERROR): its run and its twin alike
        own_extra = dict(extra)
        if 'plant_error' in spec:
            own_extra['plant_error'] = spec['plant_error']
        own = {'scenario': spec['scenario'], 'seed': spec['seed'], 'runner': runner, **own_extra}
        twin = {
            'scenario': fault_free_twin(spec['scenario']),
            'seed': spec['seed'],
            'runner': runner,
            **own_extra,
        }
        keys = run_key(own, code), run_key(twin, code)
        runs[keys[0]], runs[keys[1]] = own, twin
        pairs.append(keys)
    todo = {k: r for k, r in runs.items() if cache.get(k) is None}
    if cached_only:
        # the longest prefix of scenarios whose runs are done: the categories keep their equal
        # shares (a fault_free scenario is also the twin of its noise seed, cached early)
        done = next((i for i, keys in enumerate(pairs) if keys[0] in todo), len(pairs))
        specs, pairs = specs[:done], pairs[:done]
        missing, todo = len(todo), {}
    else:
        missing = 0
        execute_all(todo, cache, workers, scheduler, graph_script, progress)
    w_tol = params.number('scoring.w_tolerance')
    f_max = params.number('scoring.failure_w_hat_max')
    scores = []
    for spec, (k_main, k_twin) in zip(specs, pairs):
        result = cache.get(k_main) or {'error': 'result missing from the cache'}
        scores.append(score_run(spec, result, cache.get(k_twin), w_tol, f_max))
    return {
        'scores': scores,
        'specs': specs,
        'executed': len(todo),
        'cached': len(runs) - len(todo) - missing,
        'missing': missing,
        'code_version': code,
    }


def summarize(scores: list[dict], categories: list[str]) -> dict:
    """Per-category and overall metrics (rov_eval.scoring.aggregate)."""
    per = {c: aggregate([s for s in scores if s['category'] == c]) for c in categories}
    return {'categories': per, 'overall': aggregate(scores)}


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog='campaign', description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=200, help='number of scenarios (default 200)')
    ap.add_argument('--seed', type=int, default=1, help='campaign seed (default 1)')
    ap.add_argument(
        '--workers',
        type=int,
        default=None,
        help='local worker processes (default: the CPUs this process may use)',
    )
    ap.add_argument(
        '--scheduler',
        help='Dask scheduler address, e.g. tcp://HOST:8786 (instead of local workers)',
    )
    ap.add_argument(
        '--graph',
        action='store_true',
        help='run each scenario through the multi-process node graph (scripts/run_graph.py)',
    )
    ap.add_argument(
        '--graph-script',
        default=str(DEFAULT_GRAPH_SCRIPT),
        help='run_graph.py to use with --graph',
    )
    ap.add_argument(
        '--params',
        type=Path,
        help="campaign parameter file (default: the --vehicle profile's, e.g. "
        'campaign_bluerov2_heavy.yaml, else config/campaign.yaml)',
    )
    ap.add_argument(
        '--vehicle',
        help='vehicle profile of every run: a bundled name (paper, the default; bluerov2_heavy) '
        'or a YAML file, as run_graph --vehicle',
    )
    ap.add_argument(
        '--fdd-params',
        help='FDD parameter file over config/fdd.yaml for every run (e.g. a calibration file)',
    )
    ap.add_argument(
        '--plant-error',
        type=float,
        metavar='BOUND',
        help="plant/model error: each run's plant parameters drawn within +-BOUND (e.g. 0.15)",
    )
    ap.add_argument(
        '--odom-rate',
        type=float,
        metavar='HZ',
        help='odometry rate of every run, Hz, as run_graph --odom-rate (default: every physics '
        'step, 200 Hz); it must divide the physics rate',
    )
    ap.add_argument(
        '--categories',
        help=f'comma-separated subset instead of the default mix ({", ".join(CATEGORIES)})',
    )
    ap.add_argument(
        '--duration', type=float, help="simulated seconds per run instead of the base scenario's"
    )
    ap.add_argument('--out', type=Path, default=Path('results') / 'campaign', help='output folder')
    ap.add_argument('--cache', type=Path, help='run cache folder (default: <out>/cache)')
    ap.add_argument('--no-progress', action='store_true', help='no progress bar')
    ap.add_argument(
        '--cached-only',
        action='store_true',
        help='run nothing: report the first scenarios up to the first not in the cache '
        '(an interrupted campaign)',
    )
    return _checked(ap, ap.parse_args(argv))


def _checked(ap: argparse.ArgumentParser, a: argparse.Namespace) -> argparse.Namespace:
    """Return parse_args' options once checked (ap.error: one line, exit 2)."""
    if a.runs < 1:
        ap.error(f'--runs must be >= 1, got {a.runs}')
    if a.seed < 0:
        ap.error(f'--seed must be >= 0, got {a.seed}')
    if a.scheduler is not None and a.workers is not None:
        ap.error('--workers and --scheduler exclude each other (the cluster has its own workers)')
    if a.workers is None:
        a.workers = (
            len(os.sched_getaffinity(0))
            if hasattr(os, 'sched_getaffinity')
            else (os.cpu_count() or 1)
        )
    if a.workers < 1:
        ap.error(f'--workers must be >= 1, got {a.workers}')
    if a.plant_error is not None and not 0.0 <= a.plant_error < 1.0:
        ap.error(f'--plant-error must be a fraction in [0, 1), got {a.plant_error}')
    if a.duration is not None and not (math.isfinite(a.duration) and a.duration > 0.0):
        ap.error(f'--duration must be a positive number of seconds, got {a.duration}')
    return a


def run_options(a: argparse.Namespace) -> dict:
    """Check --vehicle and --fdd-params (CampaignError in one line); the runs' options."""
    from ros_param_file import ParamFileError
    from rov_bringup.graph import vehicle_profile
    from rov_model.model import VEHICLE_PROFILES

    try:
        vehicle = None
        if a.vehicle and a.vehicle != 'paper':
            path = vehicle_profile(a.vehicle)  # checked; a bundled name stays a name
            vehicle = a.vehicle if a.vehicle in VEHICLE_PROFILES else str(path)
        fdd = None
        if a.fdd_params:
            from rov_eval.closed_loop import overlaid_fdd_params

            fdd = overlaid_fdd_params(a.fdd_params, vehicle)
    except (ParamFileError, ValueError) as exc:
        raise CampaignError(str(exc)) from None
    if a.odom_rate is not None:
        from rov_eval.closed_loop import overlaid_fdd_params
        from rov_sim.link_schedule import odometry_decimation

        # the closed loop's plant steps at fdd.rate_hz (rov_eval.closed_loop)
        rate_hz = float((fdd or overlaid_fdd_params(vehicle=vehicle))['fdd.rate_hz'])
        try:
            odometry_decimation(rate_hz, a.odom_rate)
        except ValueError as exc:
            raise CampaignError(f'--odom-rate: {exc}') from None
    return {
        'vehicle': vehicle,
        'fdd_params': fdd,
        'plant_error': a.plant_error,
        'odom_rate': a.odom_rate,
    }


def main(argv=None) -> int:
    a = parse_args(argv)
    from rov_eval.report import write_report

    try:
        a.params = campaign_file(a.params, a.vehicle)
        params = Params.load(a.params)
        categories = [c.strip() for c in a.categories.split(',')] if a.categories else None
        specs = draw_scenarios(params, a.runs, a.seed, categories, a.duration)
        options = run_options(a)
        wall0 = time.perf_counter()
        res = run_campaign(
            specs,
            params,
            a.cache or a.out / 'cache',
            a.workers,
            a.scheduler,
            a.graph,
            a.graph_script if a.graph else None,
            progress=not a.no_progress,
            cached_only=a.cached_only,
            options=options,
        )
    except CampaignError as exc:
        print(f'campaign: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            'campaign: interrupted; finished runs are cached, the same command resumes',
            file=sys.stderr,
        )
        return 130
    specs = res['specs']
    if not specs:
        print('campaign: no scenario of this campaign is in the cache', file=sys.stderr)
        return 2
    cats = list(dict.fromkeys(s['category'] for s in specs))
    summary = summarize(res['scores'], cats)
    wall = time.perf_counter() - wall0
    workers = None if a.scheduler else a.workers
    meta = {
        'runs': len(specs),
        'requested_runs': a.runs,
        'seed': a.seed,
        'runner': 'graph' if a.graph else 'closed_loop',
        'params': str(a.params),
        'vehicle': a.vehicle or 'paper',
        'fdd_params': a.fdd_params,
        'plant_error': a.plant_error,
        'odom_rate': a.odom_rate,
        'duration_s': specs[0]['scenario']['duration_s'],
        'executed': res['executed'],
        'cached': res['cached'],
        'missing': res['missing'],
        'code_version': res['code_version'],
        'wall_s': wall,
        'workers': workers,
        'scheduler': a.scheduler,
        'runs_per_min_per_core': res['executed'] / wall * 60.0 / workers
        if workers and res['executed']
        else None,
    }
    files = write_report(a.out, meta, summary, res['scores'])
    print(files['markdown'].read_text())
    print(
        f'campaign: {res["executed"]} runs executed, {res["cached"]} from the cache; '
        f'results in {a.out}',
        file=sys.stderr,
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
