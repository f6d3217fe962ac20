"""
Plant/model error: the plant's parameters differ from the model the controller and observer use.

A run with plant error simulates (1)-(3) with perturbed parameters while the controller, the
allocation (4)-(5), the observer (6)-(7) and the identification keep the vehicle profile's. Each
perturbed parameter is the profile's times a factor; the factors are drawn per run, uniform in
[1 - bound, 1 + bound], from the run's seed (a stream of its own: the sensor noise of the seed is
unchanged). The parameters:

- mass and added mass: p1 (surge/sway) and p6 (yaw);
- damping: p2, p3 (surge, sway), p7 (yaw);
- thruster gain: the force delivered per force commanded, one factor common to the four thrusters
  as drawn (a supply voltage or thrust-curve error; applied to the command before the plant's
  saturation and lag). A gain of one thruster alone is a loss of effectiveness, W of (3): u_aux
  of (11) leaks through it as through a fault, so it is drawn only as a fault is, not here;
  explicit factors may still give four different gains;
- thruster lag: thrusters.time_constant;
- thruster angle and arm: alpha, l_x, l_y of (3).
"""

from dataclasses import replace
import math
from pathlib import Path
from typing import Any

import numpy as np
from rov_model.model import ModelParameters, ThrusterParameters

VEHICLE_FACTORS = ('p1', 'p6', 'p2', 'p3', 'p7', 'alpha', 'l_x', 'l_y')
"""The vehicle.* parameters a plant error perturbs (mass, inertia, damping, angle, arms)."""
THRUSTER_FACTORS = ('time_constant',)
"""The thrusters.* parameters a plant error perturbs (lag)."""
GAIN = 'gain'
"""The key of the 4 thruster gain factors."""
STREAM = 0x706C616E  # 'plan': the random stream of the draw, apart from the sensor noise's


def draw_plant_error(bound: float, seed: int) -> dict[str, Any]:
    """Return factors {name: f} (GAIN: 4 equal ones), each uniform in [1 - bound, 1 + bound]."""
    if not (isinstance(bound, (int, float)) and math.isfinite(bound) and 0.0 <= bound < 1.0):
        raise ValueError(f'plant error bound must be a fraction in [0, 1), got {bound!r}')
    rng = np.random.default_rng([int(seed), STREAM])
    names = VEHICLE_FACTORS + THRUSTER_FACTORS
    f = 1.0 + rng.uniform(-bound, bound, len(names) + 1)
    out: dict[str, Any] = {n: float(v) for n, v in zip(names, f)}
    out[GAIN] = [float(f[-1])] * 4
    return out


def check_factors(factors: dict[str, Any]) -> dict[str, Any]:
    """Return the factors with every name known and every factor finite and > 0 (ValueError)."""
    known = set(VEHICLE_FACTORS + THRUSTER_FACTORS) | {GAIN}
    unknown = sorted(set(factors) - known)
    if unknown:
        raise ValueError(
            f'plant error: unknown parameters {unknown}; expected some of {sorted(known)}'
        )
    out: dict[str, Any] = {}
    for name, value in factors.items():
        values = np.atleast_1d(np.asarray(value, dtype=float))
        if values.shape != ((4,) if name == GAIN else (1,)) or not (
            np.all(np.isfinite(values)) and np.all(values > 0.0)
        ):
            raise ValueError(f'plant error {name}: expected finite factors > 0, got {value!r}')
        out[name] = values.tolist() if name == GAIN else float(values[0])
    return out


def perturbed_plant(
    vehicle: ModelParameters, thrusters: ThrusterParameters, factors: dict[str, Any]
) -> tuple[ModelParameters, ThrusterParameters, np.ndarray]:
    """Return the plant's (vehicle, thrusters, per-thruster gain) for these factors."""
    factors = check_factors(factors)
    v = replace(
        vehicle,
        **{n: getattr(vehicle, n) * factors[n] for n in VEHICLE_FACTORS if n in factors},
    )
    th = replace(
        thrusters,
        **{n: getattr(thrusters, n) * factors[n] for n in THRUSTER_FACTORS if n in factors},
    )
    return v, th, np.asarray(factors.get(GAIN, [1.0] * 4), dtype=float)


def resolve_plant_error(plant_error: float | dict | None, seed: int) -> dict[str, Any] | None:
    """None (exact plant), a bound (factors drawn from the seed) or explicit factors."""
    if plant_error is None:
        return None
    if isinstance(plant_error, dict):
        return check_factors(plant_error)
    return draw_plant_error(plant_error, seed)


def plant_parameters(
    vehicle_file: str | Path, bound: float, seed: int
) -> tuple[ModelParameters, ThrusterParameters, np.ndarray | None, dict[str, Any] | None]:
    """Return the simulated plant's (vehicle, thrusters, gain, factors); bound 0: exact, Nones."""
    vehicle, thrusters = (
        ModelParameters.from_yaml(vehicle_file),
        ThrusterParameters.from_yaml(vehicle_file),
    )
    if not bound:
        return vehicle, thrusters, None, None
    factors = draw_plant_error(bound, seed)
    return (*perturbed_plant(vehicle, thrusters, factors), factors)


def format_factors(factors: dict[str, Any]) -> str:
    """Return plant error factors as 'name x1.023, ...' for a log line (the gain once)."""
    return ', '.join(
        f'{n} x{(f[0] if n == GAIN else f):.3f}' for n, f in factors.items()
    )
