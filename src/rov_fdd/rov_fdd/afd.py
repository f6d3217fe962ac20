"""
The auxiliary input of active fault diagnosis (11).

    u_aux = a n_aux sin(2 pi f t_bar),    n_aux = W_hat^-1 [1, -1, -1, 1]^T,

a basis of null(B(psi) W_hat) for every psi, so that with W_hat = W the injection leaves
tau = B(psi) W (u_c + u_aux) + d unchanged (13), while a mismatch W != W_hat lets
B(psi)(W - W_hat) u_aux through (14). t_bar runs from 0 to Delta t during the AFD phase and the
input is zero outside it. In the graph the controller synthesizes u_aux from the supervisor's
command (t_bar = t - t0 at its own sample time), so transport jitter cannot shift its phase.
"""

import math
from typing import Sequence

import numpy as np
from rov_model.model import null_space_direction

Vector = Sequence[float] | np.ndarray
"""A vector of floats: a sequence or a 1-d array."""


def auxiliary_input(
    t_bar: float,
    w_hat: Vector,
    amplitude: float,
    frequency_hz: float,
    duration_s: float | None = None,
) -> np.ndarray:
    """u_aux of (11) in N (4 thrusters) at phase time t_bar (s); zero outside [0, duration_s)."""
    if not (math.isfinite(amplitude) and math.isfinite(frequency_hz)):
        raise ValueError(
            f'auxiliary_input: amplitude and frequency must be finite, got {amplitude}, '
            f'{frequency_hz}'
        )
    n_aux = null_space_direction(np.asarray(w_hat, dtype=float))
    if not math.isfinite(t_bar) or t_bar < 0.0 or (duration_s is not None and t_bar >= duration_s):
        return np.zeros(4)
    return amplitude * n_aux * math.sin(2.0 * math.pi * frequency_hz * t_bar)
