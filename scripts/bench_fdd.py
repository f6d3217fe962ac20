#!/usr/bin/env python3
"""
Per-sample cost of the FDD chain (detector, isolator, supervisor) and Goertzel vs FFT.

Prints numbers (no timed asserts). Target (issue 5): the whole FDD chain below 50 us per 200 Hz
sample on one core. Also the sequential test (sequential.test cusum, issue 27) in the supervisor
and in the supervisor node's step (residual decoding included), and the detector node's pairing
with and without the allocation it then needs.

    .venv/bin/python scripts/bench_fdd.py
"""

from pathlib import Path
import sys
import time

import numpy as np
from rov_fdd.config import (
    build_detector,
    build_isolator,
    build_sequential_step,
    build_supervisor,
    DEFAULT_FDD_FILE,
    load_fdd_params,
)
from rov_fdd.goertzel import Goertzel, goertzel
from rov_fdd.node_common import StampSync
from rov_fdd.supervisor_io import StepSettings
from rov_fdd.supervisor_step import SupervisorStep
from rov_model.model import DEFAULT_VEHICLE_FILE, ModelParameters, ThrusterParameters

sys.path.insert(0, str(Path(__file__).resolve().parent))
import closed_loop  # noqa: E402, I100 (after the sys.path entry for closed_loop)


def per_call_us(fn, n):
    t0 = time.perf_counter()
    for k in range(n):
        fn(k)
    return (time.perf_counter() - t0) / n * 1e6


def main() -> int:
    p = load_fdd_params(DEFAULT_FDD_FILE)
    vehicle = ModelParameters.from_yaml(DEFAULT_VEHICLE_FILE)
    rate = p['fdd.rate_hz']
    rng = np.random.default_rng(0)
    det_us, idle_us, inject_us, finish_ms, sup_us, samples = bench_chain(p, vehicle, rng)
    stream_us, batch_us, fft_us, err = bench_goertzel(rng, rate)
    seq = bench_sequential(p, vehicle, samples)

    print(f'detector (SMO + LPF + (10))        {det_us:7.1f} us/sample')
    print(f'isolator, no AFD phase (recording) {idle_us:7.1f} us/sample')
    print(
        f'isolator, during the injection     {inject_us:7.1f} us/sample (Goertzel on the last 4 s)'
    )
    print(
        f'isolator, end of phase             {finish_ms:7.2f} ms once (decision + identification)'
    )
    print(f'supervisor                          {sup_us:7.1f} us/sample')
    print(
        f'FDD chain, worst per-sample        {det_us + inject_us + sup_us:7.1f} us/sample (target '
        '< 50)'
    )
    print(
        f'Goertzel streaming, 800 x 3        {stream_us:7.1f} us per window '
        f'({stream_us / 800:.2f} us/sample)'
    )
    print(f'Goertzel batch (numpy), 800 x 3    {batch_us:7.1f} us per window')
    for name, us in seq.items():
        print(f'{name:35s}{us:7.1f} us/sample')
    print(
        f'numpy FFT, 800 x 3 (whole spectrum){fft_us:7.1f} us per window   |Goertzel - FFT| = '
        f'{err:.1e}'
    )
    for test in ('paper', 'cusum'):
        s = closed_loop.run('paper', 0, dict(p, **{'sequential.test': test}))
        print(
            f"closed loop 'paper', sequential.test {test}: {s['wall_time_s']:.2f} s wall for "
            f'{s["sim_time_s"]:.0f} s, {s["sim_time_s"] / s["wall_time_s"]:.1f}x real time; FDD '
            f'chain {s["fdd_us_per_sample"]:.1f} us/sample on average'
        )
    return 0


def bench_chain(p, vehicle, rng):
    """Return the detector's, the isolator's (idle, injecting, end) and supervisor's costs."""
    rate = p['fdd.rate_hz']
    dt = 1.0 / rate
    n = 20000
    x1 = (rng.normal(size=(n, 3)) * [0.01, 0.01, 1e-3] + [30.0, 0.0, 1.57]).tolist()
    x2 = (rng.normal(size=(n, 3)) * 1e-3).tolist()
    tau = (rng.normal(size=(n, 3)) * 50.0 + [2000.0, -1000.0, 300.0]).tolist()
    u = (rng.normal(size=(n, 4)) * 20.0 + 1000.0).tolist()

    det = build_detector(p, vehicle)
    det_us = per_call_us(lambda k: det.step(k * dt, x1[k], x2[k], tau[k]), n)
    outs = [det.step((n + k) * dt, x1[k], x2[k], tau[k]) for k in range(n)]
    xi = [o.xi_eq.tolist() for o in outs]

    iso = build_isolator(p, vehicle)
    idle_us = per_call_us(lambda k: iso.step(k * dt, x2[k], x1[k][2], u[k], tau[k], xi[k]), n)
    duration = p['afd.duration_s']
    phase_n = int(round(duration * rate))
    iso2 = build_isolator(p, vehicle)
    for k in range(n - phase_n - 1):
        iso2.step(k * dt, x2[k], x1[k][2], u[k], tau[k], xi[k])
    t0 = (n - phase_n - 1) * dt
    iso2.announce(t0, duration, [1.0, 1.0, 1.0, 1.0])
    start = time.perf_counter()
    for k in range(n - phase_n - 1, n - 1):
        iso2.step(k * dt, x2[k], x1[k][2], u[k], tau[k], xi[k])
    inject_us = (time.perf_counter() - start) / phase_n * 1e6
    start = time.perf_counter()
    result = iso2.step((n - 1) * dt + 1e-9 + dt, x2[-1], x1[-1][2], u[-1], tau[-1], xi[-1])
    finish_ms = (time.perf_counter() - start) * 1e3
    assert result is not None

    sup = build_supervisor(p)
    sup_us = per_call_us(lambda k: sup.step(k * dt, outs[k].norm, outs[k].threshold, True), n)
    # the residual messages as the detector node publishes them (heading, rates, thrust)
    samples = [o.message().with_sample(x1[k][2], x2[k], u[k]) for k, o in enumerate(outs)]
    return det_us, idle_us, inject_us, finish_ms, sup_us, samples


class _NullOutbox:
    """The supervisor step's outbox, publishing nothing (supervisor_io.Outbox)."""

    def command(self, cmd):
        pass

    def w_hat(self, w_hat):
        pass

    def status(self, report):
        pass

    def record_rows(self, rows):
        pass

    def diagnostics(self):
        pass

    def log(self, level, text):
        pass


def bench_sequential(p, vehicle, samples) -> dict[str, float]:
    """Return the per-sample costs of the sequential test in the supervisor and its node step."""
    n, dt = len(samples), 1.0 / p['fdd.rate_hz']
    bounds = ThrusterParameters.from_yaml(DEFAULT_VEHICLE_FILE).bounds
    cusum = dict(p, **{'sequential.test': 'cusum'})
    out: dict[str, float] = {}
    for test, params in (('paper', p), ('cusum', cusum)):
        sup = build_supervisor(params)
        sup.sequential = build_sequential_step(params, vehicle, (bounds.lower, bounds.upper))
        r = samples
        out[f'supervisor with its sample, {test}'] = per_call_us(
            lambda k: sup.step(k * dt, r[k].norm, r[k].threshold, True, sample=r[k]), n
        )

        def build(params=params):
            s = build_supervisor(params)
            s.sequential = build_sequential_step(params, vehicle, (bounds.lower, bounds.upper))
            return s

        step = SupervisorStep(
            build, StepSettings(1.0, 1e9, 1.0, 1.0, 1e9, 1.0, 100), str, _NullOutbox(), 0.0
        )
        step.on_control_w_hat([1.0] * 4, 0.0)
        values = [(n + k) * dt for k in range(n)]
        data = [r[k].to_values()[:-1] + [values[k]] for k in range(n)]
        out[f'supervisor node step (decode), {test}'] = per_call_us(
            lambda k: step.on_residual(data[k], 0.0), n
        )
    for names in (('odom', 'wrench'), ('odom', 'wrench', 'allocation')):
        sync = StampSync(names, held=names[1:], hold_s=0.5)
        out[f'detector pairing, {len(names)} streams'] = per_call_us(
            lambda k: [sync.add(name, k * dt, k) for name in names], n
        )
    return out


def bench_goertzel(rng, rate):
    """Return the streaming and batch Goertzel's and numpy FFT's costs, and their difference."""
    window = rng.standard_normal((800, 3))
    reps = 200
    start = time.perf_counter()
    for _ in range(reps):
        g = Goertzel.for_frequency(0.5, rate, 3)
        for row in window.tolist():
            g.update(row)
        g.value()
    stream_us = (time.perf_counter() - start) / reps * 1e6
    start = time.perf_counter()
    for _ in range(reps):
        goertzel(window, 2.0)
    batch_us = (time.perf_counter() - start) / reps * 1e6
    start = time.perf_counter()
    for _ in range(reps):
        np.fft.fft(window, axis=0)[2]
    fft_us = (time.perf_counter() - start) / reps * 1e6
    err = np.max(np.abs(goertzel(window, 2.0) - np.fft.fft(window, axis=0)[2]))
    return stream_us, batch_us, fft_us, err


if __name__ == '__main__':
    sys.exit(main())
