"""
The detection-delay bound of (9)-(10) for each fault of a closed-loop run (campaign, issue 15).

The residual that the thruster faults alone make is the generalized force they take away,
B(psi) (W_hat - W) u, with u the thrust the thrusters deliver (after their lag). Through the LPF
(9) it is what an exact observer would inject: no sensor noise, no model error, no disturbance.
The bound of a fault is the first time after its onset (and after the detector's warm-up) at which
the norm of that filtered residual has stayed over the threshold (10) of the run for the
supervisor's persistence_s: no detector that compares this residual with (10) can see the fault
sooner, except where a disturbance or noise happens to push the same way. A fault whose bound is
over the 2 s target is late whatever the supervisor does; the detection delay above the bound is
what the supervisor (warm-up, AFD phases, re-arming) and the noise add.

Computed after the run from its step series, vectorized: scipy.signal.sosfilt runs the same
second-order sections as the detector's SosFilter.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from rov_model.model import effectiveness_matrices, ModelParameters, ThrusterGeometry
import scipy.signal


@dataclass(frozen=True)
class BoundInputs:
    """Per step of a run: t, psi (n,); delivered thrust, W, W_hat (n, 4); threshold (10) (n,)."""

    t: np.ndarray
    psi: np.ndarray
    thrust: np.ndarray
    w: np.ndarray
    w_hat: np.ndarray
    threshold: np.ndarray


def fault_residual(inputs: BoundInputs, params: ModelParameters | ThrusterGeometry) -> np.ndarray:
    """Return B(psi) (W_hat - W) u per step, (n, 3) (rov_model's B(psi) of (3))."""
    mismatch = (inputs.w_hat - inputs.w) * inputs.thrust
    return (effectiveness_matrices(inputs.psi, params) @ mismatch[:, :, None])[:, :, 0]


def detection_bounds(
    inputs: BoundInputs,
    params: ModelParameters | ThrusterGeometry,
    sos: np.ndarray,
    onsets: list[tuple[int, float]],
    warmup_s: float,
    persistence_s: float,
) -> list[dict]:
    """
    Return [{'thruster', 't', 'bound_s'}] for each (thruster, onset time) of ``onsets``.

    bound_s: the time from the onset to the first step at which ||LPF(fault_residual)|| has been
    over the threshold for persistence_s (at least one step), counting only steps at or after
    warmup_s; None if that never happens in the run. A threshold that is not finite (the
    detector's invalid samples) counts as not over.
    """
    if len(inputs.t) == 0:
        return [{'thruster': i, 't': t0, 'bound_s': None} for i, t0 in onsets]
    filtered = scipy.signal.sosfilt(sos, fault_residual(inputs, params), axis=0)
    with np.errstate(invalid='ignore'):
        over = (np.linalg.norm(filtered, axis=1) > inputs.threshold) & (
            inputs.t >= warmup_s - 1e-9
        )
    dt = float(np.median(np.diff(inputs.t))) if len(inputs.t) > 1 else 1.0
    need = max(1, int(math.ceil(persistence_s / dt - 1e-9)))  # steps in a row
    out = []
    for thruster, t0 in onsets:
        k0 = int(np.searchsorted(inputs.t, t0 - 1e-9))
        after = over[k0:].astype(np.int64)
        # windows of `need` steps, all over, that begin at or after the onset (none if the run
        # ends sooner: np.convolve would swap its arguments)
        full = (
            np.convolve(after, np.ones(need, dtype=np.int64), 'valid')
            if len(after) >= need
            else after[:0]
        )
        hits = np.nonzero(full == need)[0]
        bound = float(inputs.t[k0 + hits[0] + need - 1] - t0) if len(hits) else None
        out.append({'thruster': thruster, 't': t0, 'bound_s': bound})
    return out
