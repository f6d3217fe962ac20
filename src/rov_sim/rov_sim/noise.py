"""
Sensor noise of the measured state: white Gaussian, seeded, reproducible per sample index.

The figures (and where they come from) are in config/sim.yaml `noise.*`. The noise of
sample k depends only on (seed, k), not on how often or in which order the simulator is
measured: draws are generated in fixed blocks of a seeded numpy PCG64 generator.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any

import numpy as np
from ros_param_file import params_for_node, section

DEFAULT_SIM_FILE = Path(__file__).with_name('config') / 'sim.yaml'

_BLOCK = 4096
"""Samples per generated block: amortizes numpy's per-call overhead (~1 us) over many samples."""


@dataclass(frozen=True)
class NoiseParameters:
    """
    Standard deviations of the white measurement noise.

    On x1 = [x, y, psi] and x2 = [x_dot, y_dot, psi_dot].
    """

    position_sigma_m: float
    heading_sigma_rad: float
    velocity_sigma_m_s: float
    yaw_rate_sigma_rad_s: float

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(
                    f'noise.{name} must be a finite standard deviation >= 0, got {value}'
                )

    @property
    def sigmas(self) -> np.ndarray:
        """Per-channel sigma in the order x, y, psi, x_dot, y_dot, psi_dot."""
        p, h, v, r = (
            self.position_sigma_m,
            self.heading_sigma_rad,
            self.velocity_sigma_m_s,
            self.yaw_rate_sigma_rad_s,
        )
        return np.array([p, p, h, v, v, r])

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> 'NoiseParameters':
        names = list(cls.__dataclass_fields__)
        missing = [n for n in names if n not in values]
        unknown = [n for n in values if n not in names]
        if missing or unknown:
            raise ValueError(f'noise parameters: missing {missing}, unknown {unknown}')
        for n in names:
            if isinstance(values[n], bool) or not isinstance(values[n], (int, float)):
                raise ValueError(f'noise.{n} must be a number, got {values[n]!r}')
        return cls(**{n: float(values[n]) for n in names})

    @classmethod
    def from_yaml(cls, path: str | Path = DEFAULT_SIM_FILE) -> 'NoiseParameters':
        """Read the `noise.*` parameters of a ROS 2 parameter file (default: bundled sim.yaml)."""
        return cls.from_dict(section(params_for_node(path), 'noise'))


class SensorNoise:
    """Zero-mean white Gaussian noise, sigma per channel, indexed by sample number k >= 0."""

    def __init__(self, sigmas: np.ndarray, seed: int) -> None:
        sigmas = np.asarray(sigmas, dtype=float)
        if sigmas.shape != (6,) or not np.all(np.isfinite(sigmas)) or np.any(sigmas < 0.0):
            raise ValueError(f'SensorNoise needs 6 finite sigmas >= 0, got {sigmas}')
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f'noise seed must be an integer >= 0, got {seed!r}')
        self._sigmas = sigmas
        self._seed = int(seed)
        self._silent = not np.any(sigmas > 0.0)
        self._restart()

    def _restart(self) -> None:
        self._rng = np.random.Generator(np.random.PCG64(self._seed))
        self._block_index = -1
        self._block: list[list[float]] = []

    def sample(self, k: int) -> list[float]:
        """
        Return the 6 noise values of sample k.

        The same for the same seed and k, whatever was asked before.
        """
        if self._silent:
            return [0.0] * 6
        b = k // _BLOCK
        if b < self._block_index:
            self._restart()
        while self._block_index < b:
            self._block = (self._rng.standard_normal((_BLOCK, 6)) * self._sigmas).tolist()
            self._block_index += 1
        return self._block[k - b * _BLOCK]
