"""
The campaign's scenario distribution: seeded, documented, every bound in config/campaign.yaml.

Scenario i of a campaign with seed s is drawn from its own generator `numpy.random.default_rng([s,
i])`, so it does not depend on how many scenarios are drawn (`--runs 100` is the first half of
`--runs 200` and reuses its cached results). Its category is `categories[i mod len(categories)]`
(equal shares). Every scenario starts from the base scenario (initial state, nominal current,
reference and duration of the bundled `paper`) and adds the events of its category:

=====================  ============================================================================
category               events (ranges: campaign.yaml)
=====================  ============================================================================
fault_free             none
single                 one abrupt loss of effectiveness, random thruster, onset and health w
incipient              one ramp from w = 1 to a random w over a random length
failure                one total failure (w = 0)
two_faults             two abrupt faults on distinct thrusters, onsets a random gap apart
three_faults           three of them
current                one unmeasured current change of random size, direction, start and duration
disturbance            one world-frame force: an impact (impulse), a step or a slow sinusoid,
                       random direction
fault_in_disturbance   a trigger (current change or step force) and an abrupt fault while it acts
fault_in_afd           the same, the fault timed to land in the AFD injection the trigger causes
fault_in_rearm         the same, the fault timed to land after the disturbance decision, before
                       re-arming
sensor_timing          odometry sample loss, loss bursts and delay jitter (scenario block
                       `timing.odometry`, rov_sim.sensor_link)
model_error_*          fault_free, single, current and disturbance on a plant whose parameters
                       differ from the model's (issue 27): factors within +-`model_error.bound`
                       drawn per scenario (rov_sim.plant_error), in the spec's `plant_error`
                       (the run and its twin get them; the controller and observer keep the
                       model). Not in the default mix: `campaign --categories`
=====================  ============================================================================

The sensor noise seed is drawn too, from `campaign.noise_seeds` values (0 .. noise_seeds - 1):
the fault-free twin of a run (same mission and noise, no event; it gives the tracking RMSE
excess) is then one of at most noise_seeds runs that all scenarios share, not one more run per
scenario. The truth the scoring uses is the scenario document itself
(`faults`); `category` only selects the correctness rule (rov_eval.scoring).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any, Callable

import numpy as np
from ros_param_file import ParamFileError, params_for_node
from rov_scenario.scenario import load_scenario, ScenarioError
from rov_sim.plant_error import draw_plant_error

DEFAULT_CAMPAIGN_FILE = Path(__file__).with_name('config') / 'campaign.yaml'
VEHICLE_CAMPAIGN_FILES = {
    'bluerov2_heavy': DEFAULT_CAMPAIGN_FILE.with_name('campaign_bluerov2_heavy.yaml'),
}
"""The scenario distribution of a bundled vehicle profile sized for it (a pool mission, forces in
its thrust range), by profile name: campaign --vehicle NAME without --params takes it, as the
profile brings its FDD calibration (rov_fdd.config.VEHICLE_FDD_FILES)."""


def campaign_file(params: str | Path | None, vehicle: str | Path | None) -> Path:
    """Return the campaign file: --params, else the profile's (VEHICLE_CAMPAIGN_FILES)."""
    if params is not None:
        return Path(params)
    return VEHICLE_CAMPAIGN_FILES.get(str(vehicle), DEFAULT_CAMPAIGN_FILE)

MODEL_ERROR = 'model_error_'
"""Prefix of the categories whose plant differs from the model: model_error_<base category>."""
MODEL_ERROR_BASES = ('fault_free', 'single', 'current', 'disturbance')
"""The base categories that also run on a plant with model error."""
_BASE_FAULT = (
    'single',
    'incipient',
    'failure',
    'two_faults',
    'three_faults',
    'fault_in_disturbance',
    'fault_in_afd',
    'fault_in_rearm',
)
_BASE_CATEGORIES = (
    'fault_free',
    'single',
    'incipient',
    'failure',
    'two_faults',
    'three_faults',
    'current',
    'disturbance',
    'fault_in_disturbance',
    'fault_in_afd',
    'fault_in_rearm',
    'sensor_timing',
)
CATEGORIES = _BASE_CATEGORIES + tuple(MODEL_ERROR + c for c in MODEL_ERROR_BASES)
FAULT_CATEGORIES = tuple(c for c in CATEGORIES if c.removeprefix(MODEL_ERROR) in _BASE_FAULT)
NO_FAULT_CATEGORIES = tuple(c for c in CATEGORIES if c not in FAULT_CATEGORIES)


class CampaignError(ValueError):
    """A campaign parameter file or option that is missing, malformed or out of range."""


class Params:
    """The flat parameters of campaign.yaml with checked accessors (errors name the key)."""

    def __init__(self, flat: dict[str, Any], source: str) -> None:
        self.flat = flat
        self.source = source

    @classmethod
    def load(cls, path: str | Path = DEFAULT_CAMPAIGN_FILE) -> 'Params':
        try:
            flat = params_for_node(path)
        except ParamFileError as exc:
            raise CampaignError(str(exc)) from None
        p = cls(flat, str(path))
        p.validate()
        return p

    def _get(self, key: str) -> Any:
        if key not in self.flat:
            raise CampaignError(f"{self.source}: missing parameter '{key}'")
        return self.flat[key]

    def number(self, key: str, lo: float = -math.inf, hi: float = math.inf) -> float:
        v = self._get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
            raise CampaignError(
                f"{self.source}: '{key}' must be a number in [{lo:g}, {hi:g}], got {v!r}"
            )
        return float(v)

    def range(  # noqa: A003 (a method: the builtin stays visible)
        self, key: str, lo: float = -math.inf, hi: float = math.inf
    ) -> tuple[float, float]:
        v = self._get(key)
        ok = (
            isinstance(v, list)
            and len(v) == 2
            and all(
                not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x)
                for x in v
            )
        )
        if not ok or not lo <= v[0] <= v[1] <= hi:
            raise CampaignError(
                f"{self.source}: '{key}' must be a range [lo, hi] with {lo:g} <= lo <= hi <= "
                f'{hi:g}, '
                f'got {v!r}'
            )
        return float(v[0]), float(v[1])

    def categories(self) -> list[str]:
        v = self._get('campaign.categories')
        if not isinstance(v, list) or not v or any(c not in CATEGORIES for c in v):
            raise CampaignError(
                f"{self.source}: 'campaign.categories' must be a non-empty list of "
                f'{", ".join(CATEGORIES)}; got {v!r}'
            )
        return list(v)

    def validate(self) -> None:
        """Every parameter the generators and the scoring read, checked once up front."""
        self.categories()
        base = self._get('campaign.base_scenario')
        try:
            load_scenario(str(base))
        except ScenarioError as exc:
            raise CampaignError(f"{self.source}: 'campaign.base_scenario': {exc}") from None
        self.number('campaign.decimals', 0, 9)
        for key, lo, hi in RANGES:
            self.range(key, lo, hi)
        kinds = self._get('disturbance.kinds')
        if (
            not isinstance(kinds, list)
            or not kinds
            or any(k not in ('impulse', 'step', 'sinusoid') for k in kinds)
        ):
            raise CampaignError(
                f"{self.source}: 'disturbance.kinds' must be a non-empty list of impulse, step, "
                f'sinusoid; got {kinds!r}'
            )
        self.number('scoring.w_tolerance', 0.0, 1.0)
        self.number('scoring.failure_w_hat_max', 0.0, 1.0)
        self.number('model_error.bound', 0.0, 0.999)


HEALTH = (1e-6, 1.0)
TIME = (0.0, math.inf)
POSITIVE = (1e-6, math.inf)
RANGES = (
    ('fault.t_s', *TIME),
    ('fault.w', *HEALTH),
    ('incipient.t_s', *TIME),
    ('incipient.ramp_s', *POSITIVE),
    ('incipient.w', *HEALTH),
    ('failure.t_s', *TIME),
    ('sequential.first_t_s', *TIME),
    ('sequential.gap_s', *POSITIVE),
    ('sequential.w', *HEALTH),
    ('current.t_s', *TIME),
    ('current.duration_s', *POSITIVE),
    ('current.delta_m_s', 0.0, math.inf),
    ('disturbance.t_s', *TIME),
    ('disturbance.impulse_force_n', 0.0, math.inf),
    ('disturbance.impulse_s', *POSITIVE),
    ('disturbance.step_force_n', 0.0, math.inf),
    ('disturbance.step_s', *POSITIVE),
    ('disturbance.sinusoid_force_n', 0.0, math.inf),
    ('disturbance.sinusoid_hz', *POSITIVE),
    ('disturbance.sinusoid_s', *POSITIVE),
    ('disturbance.moment_nm', -math.inf, math.inf),
    ('overlap.t_s', *TIME),
    ('overlap.duration_s', *POSITIVE),
    ('overlap.delta_m_s', 0.0, math.inf),
    ('overlap.step_force_n', 0.0, math.inf),
    ('overlap.w', *HEALTH),
    ('overlap.during_offset_s', *TIME),
    ('overlap.afd_offset_s', *TIME),
    ('overlap.rearm_offset_s', *TIME),
    ('sensor_timing.dropout_rate', 0.0, 0.999),
    ('sensor_timing.burst_rate_hz', *POSITIVE),
    ('sensor_timing.burst_length_s', *POSITIVE),
    ('sensor_timing.jitter_s', 0.0, math.inf),
)


class _Draw:
    """Draws for one scenario: uniform in a parameter range, rounded to campaign.decimals."""

    def __init__(self, rng: np.random.Generator, p: Params) -> None:
        self.rng = rng
        self.p = p
        self.decimals = int(p.number('campaign.decimals'))

    def round(self, x: float) -> float:  # noqa: A003 (a method: the builtin stays visible)
        return round(float(x), self.decimals)

    def u(self, key: str) -> float:
        lo, hi = self.p.range(key)
        return self.round(self.rng.uniform(lo, hi))

    def thrusters(self, n: int) -> list[int]:
        return [int(i) for i in self.rng.choice(4, size=n, replace=False) + 1]

    def direction(self) -> tuple[float, float]:
        a = self.rng.uniform(0.0, 2.0 * math.pi)
        return math.cos(a), math.sin(a)

    def force(self, key: str) -> list[float]:
        magnitude = self.u(key)
        cx, cy = self.direction()
        return [
            self.round(magnitude * cx),
            self.round(magnitude * cy),
            self.u('disturbance.moment_nm'),
        ]

    def current_change(
        self, nominal: list[float], t0: float, duration: float, delta_key: str
    ) -> dict:
        delta = self.u(delta_key)
        cx, cy = self.direction()
        value = [self.round(nominal[0] + delta * cx), self.round(nominal[1] + delta * cy)]
        return {'t_start': t0, 't_end': self.round(t0 + duration), 'value': value}


def _fault_free(d: _Draw, doc: dict) -> None:
    pass


def _single(d: _Draw, doc: dict) -> None:
    doc['faults'] = [
        {
            'thruster': d.thrusters(1)[0],
            't': d.u('fault.t_s'),
            'kind': 'abrupt',
            'w': d.u('fault.w'),
        }
    ]


def _incipient(d: _Draw, doc: dict) -> None:
    t = d.u('incipient.t_s')
    doc['faults'] = [
        {
            'thruster': d.thrusters(1)[0],
            't': t,
            'kind': 'ramp',
            't_end': d.round(t + d.u('incipient.ramp_s')),
            'w': d.u('incipient.w'),
        }
    ]


def _failure(d: _Draw, doc: dict) -> None:
    doc['faults'] = [{'thruster': d.thrusters(1)[0], 't': d.u('failure.t_s'), 'kind': 'failure'}]


def _sequential(n: int) -> Callable[[_Draw, dict], None]:
    def generate(d: _Draw, doc: dict) -> None:
        t = d.u('sequential.first_t_s')
        faults = []
        for k, thruster in enumerate(d.thrusters(n)):
            if k:
                t = d.round(t + d.u('sequential.gap_s'))
            faults.append(
                {'thruster': thruster, 't': t, 'kind': 'abrupt', 'w': d.u('sequential.w')}
            )
        doc['faults'] = faults

    return generate


def _current(d: _Draw, doc: dict) -> None:
    doc['current']['changes'] = [
        d.current_change(
            doc['current']['nominal'],
            d.u('current.t_s'),
            d.u('current.duration_s'),
            'current.delta_m_s',
        )
    ]


def _disturbance(d: _Draw, doc: dict) -> None:
    kinds = d.p.flat['disturbance.kinds']
    kind = kinds[int(d.rng.integers(len(kinds)))]
    t0 = d.u('disturbance.t_s')
    if kind == 'impulse':
        dist = {
            'kind': 'impulse',
            't_start': t0,
            'duration': d.u('disturbance.impulse_s'),
            'force': d.force('disturbance.impulse_force_n'),
        }
    elif kind == 'step':
        dist = {
            'kind': 'step',
            't_start': t0,
            't_end': d.round(t0 + d.u('disturbance.step_s')),
            'force': d.force('disturbance.step_force_n'),
        }
    else:
        dist = {
            'kind': 'sinusoid',
            't_start': t0,
            't_end': d.round(t0 + d.u('disturbance.sinusoid_s')),
            'force': d.force('disturbance.sinusoid_force_n'),
            'frequency_hz': d.u('disturbance.sinusoid_hz'),
            'phase_rad': d.round(d.rng.uniform(0.0, 2.0 * math.pi)),
        }
    doc['disturbances'] = [dist]


def _overlap(offset_key: str) -> Callable[[_Draw, dict], None]:
    def generate(d: _Draw, doc: dict) -> None:
        t0, duration = d.u('overlap.t_s'), d.u('overlap.duration_s')
        if d.rng.integers(2) == 0:
            doc['current']['changes'] = [
                d.current_change(doc['current']['nominal'], t0, duration, 'overlap.delta_m_s')
            ]
        else:
            doc['disturbances'] = [
                {
                    'kind': 'step',
                    't_start': t0,
                    't_end': d.round(t0 + duration),
                    'force': d.force('overlap.step_force_n'),
                }
            ]
        doc['faults'] = [
            {
                'thruster': d.thrusters(1)[0],
                't': d.round(t0 + d.u(offset_key)),
                'kind': 'abrupt',
                'w': d.u('overlap.w'),
            }
        ]

    return generate


def _sensor_timing(d: _Draw, doc: dict) -> None:
    doc['timing'] = {
        'odometry': {
            'dropout_rate': d.u('sensor_timing.dropout_rate'),
            'burst_rate_hz': d.u('sensor_timing.burst_rate_hz'),
            'burst_length_s': d.u('sensor_timing.burst_length_s'),
            'jitter_s': d.u('sensor_timing.jitter_s'),
        }
    }


GENERATORS: dict[str, Callable[[_Draw, dict], None]] = {
    'fault_free': _fault_free,
    'single': _single,
    'incipient': _incipient,
    'failure': _failure,
    'two_faults': _sequential(2),
    'three_faults': _sequential(3),
    'current': _current,
    'disturbance': _disturbance,
    'fault_in_disturbance': _overlap('overlap.during_offset_s'),
    'fault_in_afd': _overlap('overlap.afd_offset_s'),
    'fault_in_rearm': _overlap('overlap.rearm_offset_s'),
    'sensor_timing': _sensor_timing,
}
GENERATORS.update({MODEL_ERROR + c: GENERATORS[c] for c in MODEL_ERROR_BASES})


def base_document(p: Params, duration_s: float | None = None) -> dict:
    """Return the scenario document every campaign scenario starts from (no events)."""
    sc = load_scenario(str(p.flat['campaign.base_scenario']))
    return {
        'name': 'campaign',
        'duration_s': float(duration_s if duration_s is not None else sc.duration_s),
        'initial_state': {'x1': list(sc.initial_x1), 'x2': list(sc.initial_x2)},
        'current': {
            'nominal': [sc.nominal_current.vx, sc.nominal_current.vy],
            'actual': [sc.actual_current.vx, sc.actual_current.vy],
        },
        'noise': {'scale': sc.noise_scale},
        'reference': copy.deepcopy(sc.reference),
    }


def fault_free_twin(doc: dict) -> dict:
    """
    Return the same mission without any event.

    The initial state, nominal current, reference, duration and noise are kept.
    """
    twin = {
        k: copy.deepcopy(v)
        for k, v in doc.items()
        if k not in ('faults', 'disturbances', 'timing')
    }
    twin['current'] = {k: v for k, v in twin['current'].items() if k != 'changes'}
    twin['name'] = 'fault_free_twin'
    return twin


def draw_scenarios(
    p: Params,
    n: int,
    seed: int,
    categories: list[str] | None = None,
    duration_s: float | None = None,
) -> list[dict]:
    """
    Return the N scenario specs of the campaign with this seed.

    Each is {'id', 'index', 'category', 'seed', 'scenario'}.

    duration_s shortens (or lengthens) every scenario; events drawn after the end simply do not
    happen.
    """
    cats = categories or p.categories()
    for c in cats:
        if c not in GENERATORS:
            raise CampaignError(f"unknown category '{c}'; expected one of {', '.join(CATEGORIES)}")
    base = base_document(p, duration_s)
    noise_seeds = int(p.number('campaign.noise_seeds', 1.0, 2.0**31 - 1))
    specs = []
    for i in range(n):
        category = cats[i % len(cats)]
        rng = np.random.default_rng([seed, i])
        doc = copy.deepcopy(base)
        doc['name'] = f'campaign-s{seed}-{i:05d}-{category}'
        GENERATORS[category](_Draw(rng, p), doc)
        spec = {
            'id': doc['name'],
            'index': i,
            'category': category,
            'seed': int(rng.integers(noise_seeds)),
            'scenario': doc,
        }
        if category.startswith(MODEL_ERROR):
            # drawn after the scenario's own draws: the base category's events stay the same
            spec['plant_error'] = draw_plant_error(
                p.number('model_error.bound'), int(rng.integers(2**31))
            )
        specs.append(spec)
    return specs
