"""
Shared support for the rov_fdd tests: a small closed loop on the shared model (1)-(3).

Not the project's simulator or controller (those are tested on their own): a plant integrated
with RK4 on rov_model.model.acceleration, a first-order thruster lag, and a feedback-linearizing
PD station keeper with least-norm allocation, enough to exercise the FDD algorithms on the
real model with known faults W(t), disturbances d(t) and an optional AFD injection (11).
"""

from dataclasses import dataclass, field
import math

import numpy as np
from rov_fdd.afd import auxiliary_input
from rov_fdd.config import DEFAULT_FDD_FILE, load_fdd_params
from rov_model.model import (
    acceleration,
    DEFAULT_VEHICLE_FILE,
    drift,
    effectiveness_matrix,
    MarineCurrent,
    ModelParameters,
)

VEHICLE = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
FDD = load_fdd_params(DEFAULT_FDD_FILE)
DT = 1.0 / 200.0


def test_support_is_importable():
    assert VEHICLE.p1 > 0.0 and FDD['fdd.rate_hz'] == 200.0


@dataclass
class Run:
    """Per-sample record of `simulate` (measured values unless named true_)."""

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    tau_c: np.ndarray
    u: np.ndarray
    tau_true: np.ndarray
    w: np.ndarray
    extra: dict = field(default_factory=dict)


def simulate(
    duration_s,
    w_of_t=None,
    d_of_t=None,
    current_of_t=None,
    w_hat=(1.0, 1.0, 1.0, 1.0),
    afd=None,
    noise=None,
    seed=0,
    x1_0=(0.0, 0.0, 0.3),
    setpoint=(0.0, 0.0, 0.3),
    lag_s=0.15,
    kp=0.4,
    kd=1.2,
    on_sample=None,
):
    """
    Station keeping at `setpoint`; returns a Run. afd = (t0, a, f, duration); noise = 6 sigmas.

    on_sample(k, t, x1_meas, x2_meas, tau_c, u) is called every sample (the FDD chain under test).
    """
    rng = np.random.default_rng(seed)
    nominal = MarineCurrent(0.2, 0.2)
    n = int(round(duration_s / DT))
    x1 = np.array(x1_0, dtype=float)
    x2 = np.zeros(3)
    thrust = np.zeros(4)
    minv = np.array([1.0 / VEHICLE.p1, 1.0 / VEHICLE.p1, 1.0 / VEHICLE.p6])
    m = 1.0 / minv
    rec = {k: [] for k in ('t', 'x1', 'x2', 'tau_c', 'u', 'tau_true', 'w')}
    w_hat = np.asarray(w_hat, dtype=float)
    sig = np.zeros(6) if noise is None else np.asarray(noise, dtype=float)
    sp = np.asarray(setpoint, dtype=float)
    alpha = math.exp(-DT / lag_s) if lag_s > 0.0 else 0.0
    for k in range(n):
        t = k * DT
        meas = np.concatenate([x1, x2]) + rng.standard_normal(6) * sig
        m1, m2 = meas[:3], meas[3:]
        err = m1 - sp
        err[2] = math.atan2(math.sin(err[2]), math.cos(err[2]))
        acc_cmd = -kp * err - kd * m2
        tau_c = m * (acc_cmd - drift(m1, m2, nominal, VEHICLE))
        b_hat = effectiveness_matrix(float(m1[2]), VEHICLE) * w_hat
        u_c = np.linalg.pinv(b_hat) @ tau_c
        u_aux = np.zeros(4)
        if afd is not None:
            t0, a, f, dur = afd
            u_aux = auxiliary_input(t - t0, w_hat, a, f, dur)
        u = u_c + u_aux
        if on_sample is not None:
            on_sample(k, t, m1.copy(), m2.copy(), tau_c.copy(), u.copy())
        w = np.ones(4) if w_of_t is None else np.asarray(w_of_t(t), dtype=float)
        d = np.zeros(3) if d_of_t is None else np.asarray(d_of_t(t), dtype=float)
        cur = nominal if current_of_t is None else current_of_t(t)
        for name, val in (('t', t), ('x1', m1), ('x2', m2), ('tau_c', tau_c), ('u', u), ('w', w)):
            rec[name].append(np.copy(val))
        # exact first-order lag under zero-order hold, its step average drives the RK4 step
        thrust_end = alpha * thrust + (1.0 - alpha) * u
        thrust_avg = u + (thrust - u) * (lag_s / DT * (1.0 - alpha) if lag_s > 0.0 else 0.0)
        tau = effectiveness_matrix(float(x1[2]), VEHICLE) @ (w * thrust_avg) + d
        rec['tau_true'].append(tau)

        def deriv(a1, a2):
            return a2, acceleration(a1, a2, tau, cur, VEHICLE)

        k1 = deriv(x1, x2)
        k2 = deriv(x1 + 0.5 * DT * k1[0], x2 + 0.5 * DT * k1[1])
        k3 = deriv(x1 + 0.5 * DT * k2[0], x2 + 0.5 * DT * k2[1])
        k4 = deriv(x1 + DT * k3[0], x2 + DT * k3[1])
        x1 = x1 + DT / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        x2 = x2 + DT / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        thrust = thrust_end
    return Run(**{k: np.array(v) for k, v in rec.items()})
