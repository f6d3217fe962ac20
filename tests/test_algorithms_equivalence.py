"""
The per-step algorithm code is written on plain floats for speed.

These tests check it against the straightforward vector formulas of the paper's equations on random
inputs (relative tolerance 1e-12), so a future change that breaks the equivalence fails here.
"""

import math

import numpy as np
import pytest
from rov_control.backstepping import BacksteppingController, BacksteppingGains
from rov_control.core import ControllerCore
from rov_control.reference import EllipseReference, HoldableReference, ReferenceSample
from rov_model.heading import wrap_angle
from rov_model.model import (
    drift,
    inertia_matrix,
    MarineCurrent,
    ModelParameters,
    null_space_direction,
)

RTOL = 1e-12


def assert_close(a, b, atol=0.0):
    np.testing.assert_allclose(
        np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=RTOL, atol=atol
    )


@pytest.fixture(scope='module')
def vehicle():
    return ModelParameters.from_yaml()


# ---------------------------------------------------------------- reference (x_d, x_d_dot,
# x_d_ddot)


def ellipse_reference_formula(ref: EllipseReference, t: float):
    """
    Return the ellipse reference by its formula.

    p(theta) = c + (a cos theta, b sin theta) and its time derivatives through theta(t),
    tangent heading.
    """
    a, b = ref.semi_axis_x, ref.semi_axis_y
    th, thd, thdd = ref.path_parameter(t)
    c, s = math.cos(th), math.sin(th)
    dp = np.array([-a * s, b * c])
    ddp = np.array([-a * c, -b * s])
    pos = np.array([ref.center_x + a * c, ref.center_y + b * s, 0.0])
    vel = np.zeros(3)
    acc = np.zeros(3)
    vel[:2] = dp * thd
    acc[:2] = ddp * thd * thd + dp * thdd
    if ref.heading == 'tangent':
        den = a * a * s * s + b * b * c * c
        dpsi = a * b / den
        ddpsi = -2.0 * a * b * (a * a - b * b) * s * c / (den * den)
        pos[2] = 0.5 * math.pi + th + math.atan2((a - b) * s * c, b * c * c + a * s * s)
        vel[2] = dpsi * thd
        acc[2] = ddpsi * thd * thd + dpsi * thdd
    else:
        pos[2] = ref.heading_rad
    return pos, vel, acc


@pytest.mark.parametrize('heading', ['tangent', 'fixed'])
def test_ellipse_sample_matches_formula(heading):
    rng = np.random.default_rng(1)
    for _ in range(300):
        ref = EllipseReference(
            center_x=float(rng.normal() * 10),
            center_y=float(rng.normal() * 10),
            semi_axis_x=float(rng.uniform(1, 40)),
            semi_axis_y=float(rng.uniform(1, 40)),
            period_s=float(rng.uniform(10, 200)),
            heading=heading,
            heading_rad=float(rng.normal()),
            ramp_s=float(rng.choice([0.0, rng.uniform(1, 20)])),
        )
        t = float(rng.uniform(-5, 300))
        pos, vel, acc = ellipse_reference_formula(ref, t)
        sample = ref.sample(t)
        assert_close(sample.pos, pos)
        assert_close(sample.vel, vel, atol=1e-300)
        assert_close(sample.acc, acc, atol=1e-300)
        comps = ref.sample_components(t)
        assert_close(comps[0], pos)
        assert_close(comps[1], vel, atol=1e-300)
        assert_close(comps[2], acc, atol=1e-300)


def holdable_formula(
    h: HoldableReference, t: float, delta: np.ndarray, t_release: float, tau0: float
):
    """
    Re-timed base reference.

    x_d = x_b(tau) + delta (1 - s), tau' = sigma = s(u), u = (t - t_release) / r.
    """
    if t_release == -math.inf:
        base = h.base.sample(t)
        return base.pos, base.vel, base.acc
    r = h.resume_ramp_s
    u = (t - t_release) / r
    if u <= 0.0:
        integral, s, ds, dds = 0.0, 0.0, 0.0, 0.0
    elif u >= 1.0:
        integral, s, ds, dds = 0.5 + (u - 1.0), 1.0, 0.0, 0.0
    else:
        integral = u**4 * (2.5 - 3.0 * u + u * u)
        s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
        ds = 30.0 * u * u * (1.0 - u) ** 2
        dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    base = h.base.sample(tau0 + r * integral)
    sigma, dsigma = s, ds / r
    pos = base.pos + delta * (1.0 - s)
    vel = base.vel * sigma - delta * (ds / r)
    acc = base.acc * sigma**2 + base.vel * dsigma - delta * (dds / r**2)
    return pos, vel, acc


def test_holdable_reference_matches_formula():
    rng = np.random.default_rng(2)
    base = EllipseReference(
        center_x=30.0,
        center_y=0.0,
        semi_axis_x=30.0,
        semi_axis_y=15.0,
        period_s=120.0,
        ramp_s=10.0,
    )
    h = HoldableReference(base, 5.0)
    t_release, tau0, delta = -math.inf, 0.0, np.zeros(3)
    t = 0.0
    for _ in range(400):
        t += float(rng.uniform(0.0, 2.0))
        if rng.uniform() < 0.05 and not h.held:
            h.hold(
                t,
                base.sample(t).pos
                + rng.normal(size=3) * [1.0, 1.0, 0.3]
                + [0.0, 0.0, 2 * math.pi],
            )
            held = h.sample(t).pos.copy()
            tau_hold = h._clock(t)[0]
        elif rng.uniform() < 0.2 and h.held:
            h.release(t)
            delta = held - base.sample(tau_hold).pos
            t_release, tau0 = t, tau_hold
        sample = h.sample(t)
        if h.held:
            assert_close(sample.pos, held)
            assert not np.any(sample.vel) and not np.any(sample.acc)
            continue
        pos, vel, acc = holdable_formula(h, t, delta, t_release, tau0)
        assert_close(sample.pos, pos, atol=1e-12)
        assert_close(sample.vel, vel, atol=1e-12)
        assert_close(sample.acc, acc, atol=1e-12)


def test_wrap_angle_same_on_floats_and_numpy_scalars():
    rng = np.random.default_rng(3)
    angles = np.concatenate(
        [
            rng.uniform(-50, 50, 20000),
            np.arange(-20, 21) * math.pi,
            np.arange(-20, 21) * math.pi + 1e-15,
        ]
    )
    for a in angles.tolist():
        assert wrap_angle(a) == wrap_angle(np.float64(a))


# ---------------------------------------------------------------- backstepping law


def backstepping_formula(
    law: BacksteppingController, x1, x2, ref: ReferenceSample, current
) -> np.ndarray:
    """
    Return the backstepping law (4) by its formula.

    tau_c = M (alpha_dot - f - Lambda z1 - K2 z2), z1 = x1 - x_d (psi wrapped), alpha = x_d_dot
    - K1 z1.
    """
    g = law.gains
    z1 = np.asarray(x1, dtype=float) - ref.pos
    z1[2] = (z1[2] + math.pi) % (2.0 * math.pi) - math.pi
    z2 = np.asarray(x2, dtype=float) - (ref.vel - g.k1 * z1)
    alpha_dot = ref.acc - g.k1 * (np.asarray(x2, dtype=float) - ref.vel)
    m = np.diag(inertia_matrix(law.params))
    return m * (alpha_dot - drift(x1, x2, current, law.params) - g.lam * z1 - g.k2 * z2)


def test_backstepping_wrench_matches_formula(vehicle):
    rng = np.random.default_rng(4)
    for _ in range(2000):
        gains = BacksteppingGains(
            k1=rng.uniform(0.05, 2.0, 3),
            k2=rng.uniform(0.05, 2.0, 3),
            lam=rng.uniform(0.0, 1.0, 3),
        )
        law = BacksteppingController(vehicle, gains)
        x1 = rng.normal(size=3) * [30.0, 30.0, 10.0]
        x2 = rng.normal(size=3) * [1.0, 1.0, 0.5]
        ref = ReferenceSample(
            x1 + rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 0.1
        )
        current = MarineCurrent(float(rng.normal() * 0.3), float(rng.normal() * 0.3))
        expected = backstepping_formula(law, x1, x2, ref, current)
        assert_close(law.wrench(x1, x2, ref, current), expected, atol=1e-9)
        comps = law.wrench_components(
            x1.tolist(), x2.tolist(), ref.pos.tolist(), ref.vel.tolist(), ref.acc.tolist(), current
        )
        assert_close(comps, expected, atol=1e-9)
    assert (
        law.wrench_components(
            [math.nan, 0.0, 0.0], [0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 3, current
        )
        is None
    )
    assert np.all(np.isnan(law.wrench([math.inf, 0.0, 0.0], np.zeros(3), ref, current)))


# ---------------------------------------------------------------- one controller step (4), (5),
# (11)


def controller_step_formula(core: ControllerCore, t, x1, x2):
    """
    Return the vector form of ControllerCore.step.

    Reference, law, allocation inside the AFD reservation, u = u_c + u_aux of (11) with the
    amplitude fitted to the headroom, clipped to +-u_max.
    """
    ref = core.reference.sample(t - core.time_origin)
    tau_d = backstepping_formula(core.law, x1, x2, ref, core.current_estimate)
    afd = core.afd
    w_hat = core.w_hat
    if afd.active and afd.t0 <= t <= afd.t0 + afd.duration:
        n_aux = null_space_direction(np.maximum(w_hat, 1e-9))
        a = min(afd.amplitude, core.u_max / np.max(np.abs(n_aux)))
        bounds = np.maximum(core.u_max - a * np.abs(n_aux), 0.0)
        alloc = core.allocator.allocate(tau_d, float(x1[2]), w_hat, bounds)
        u_aux = a * n_aux * math.sin(2.0 * math.pi * afd.frequency * (t - afd.t0))
    else:
        alloc = core.allocator.allocate(tau_d, float(x1[2]), w_hat)
        u_aux = np.zeros(4)
    u = alloc.u_c + u_aux
    saturated = bool(np.any(np.abs(u) > core.u_max))
    return ref, tau_d, alloc, u_aux, np.clip(u, -core.u_max, core.u_max), saturated


def test_controller_step_matches_formula(vehicle):
    from pathlib import Path

    from ros_param_file import params_for_node
    from rov_model.model import ThrusterParameters
    from rov_scenario.scenario import load_scenario

    flat = params_for_node(
        Path(__file__).resolve().parents[1]
        / 'src'
        / 'rov_control'
        / 'rov_control'
        / 'config'
        / 'controller.yaml'
    )
    u_max = ThrusterParameters.from_yaml().u_max
    sc = load_scenario('paper')
    core = ControllerCore.from_param_dict(
        flat, vehicle, u_max, reference_dict=sc.reference, current_estimate=sc.nominal_current
    )
    twin = ControllerCore.from_param_dict(
        flat, vehicle, u_max, reference_dict=sc.reference, current_estimate=sc.nominal_current
    )
    rng = np.random.default_rng(5)
    t = 0.0
    n_window = n_sat = n_fitted = 0
    for k in range(3000):
        t += 0.005
        if k % 500 == 100:
            w = rng.uniform(0.2, 1.0, 4)
            core.set_w_hat(w)
            twin.set_w_hat(w)
        if k % 500 == 200:
            amplitude = float(rng.uniform(50, 1500))
            for c in (core, twin):
                c.set_afd(True, t + 0.1, amplitude, 0.5, 1.0)
        if k % 500 == 450:
            for c in (core, twin):
                c.set_afd(False)
        ref = core.reference.sample(t)
        x1 = ref.pos + rng.normal(size=3) * [0.5, 0.5, 0.2]
        x2 = ref.vel + rng.normal(size=3) * [0.3, 0.3, 0.1]
        out = core.step(t, x1, x2)
        ref_f, tau_d, alloc, u_aux, u, saturated = controller_step_formula(twin, t, x1, x2)
        n_window += out.afd_window
        n_sat += saturated
        n_fitted += out.afd_window and core.afd_amplitude() < core.afd.amplitude
        assert_close(out.reference.pos, ref_f.pos)
        assert_close(out.reference.vel, ref_f.vel, atol=1e-300)
        assert_close(out.reference.acc, ref_f.acc, atol=1e-300)
        assert_close(out.tau_demand, tau_d, atol=1e-9)
        assert_close(out.u_c, alloc.u_c, atol=1e-9)
        assert_close(out.tau_c, alloc.attained, atol=1e-9)
        assert_close(out.unattained, alloc.unattained, atol=1e-9)
        assert_close(out.u_aux, u_aux, atol=1e-300)
        assert_close(out.u, u, atol=1e-9)
        assert out.injection_saturated == saturated and out.valid
        assert out.allocation.status == alloc.status and out.allocation.feasible == alloc.feasible
    # the draws ask more than u_max of some thruster (a / w_hat up to 7500 N): fitted, never
    # clipped
    assert n_window > 100 and n_fitted > 0 and n_sat == 0


# ---------------------------------------------------------------- model (1)-(3) and the plant's
# RK4


def drift_formula(x1, x2, vcx, vcy, p: ModelParameters) -> np.ndarray:
    """F of (2): (1) solved for the accelerations with tau = 0, written as vectors."""
    x1, x2 = np.asarray(x1, dtype=float), np.asarray(x2, dtype=float)
    vc = np.array([vcx, vcy])
    vr = vc - x2[:2]
    rel = np.linalg.norm(vr)
    ac, as_ = abs(math.cos(x1[2])), abs(math.sin(x1[2]))
    drag = np.array([p.p2 * ac + p.p3 * as_, p.p2 * as_ + p.p3 * ac])
    lin = (drag * vr * rel - p.p4 * x1[:2] + p.p5 * vc * np.linalg.norm(vc)) / p.p1
    yaw = (
        -p.p7 * x2[2] * abs(x2[2])
        - p.p8 * (vcx**2 + vcy**2) * math.sin((x1[2] - math.atan2(vcy, vcx)) / 2.0)
        - p.p9
    ) / p.p6
    return np.array([lin[0], lin[1], yaw])


def test_drift_matches_formula(vehicle):
    from rov_model.model import (
        drift_components,
        drift_terms,
        drift_trig,
        effectiveness_matrix,
        generalized_force_components,
        generalized_force_trig,
    )

    rng = np.random.default_rng(6)
    for _ in range(3000):
        x1 = rng.normal(size=3) * [30.0, 30.0, 10.0]
        x2 = rng.normal(size=3) * [1.0, 1.0, 0.5]
        vcx, vcy = (rng.normal(size=2) * 0.3).tolist() if rng.uniform() < 0.8 else (0.0, 0.0)
        expected = drift_formula(x1, x2, vcx, vcy, vehicle)
        assert_close(
            drift_components(*x1.tolist(), *x2.tolist(), vcx, vcy, vehicle), expected, atol=1e-12
        )
        assert_close(
            drift_trig(
                *x1.tolist(),
                *x2.tolist(),
                math.cos(x1[2]),
                math.sin(x1[2]),
                drift_terms(vcx, vcy, vehicle),
            ),
            expected,
            atol=1e-12,
        )
        assert_close(drift(x1, x2, MarineCurrent(vcx, vcy), vehicle), expected, atol=1e-12)
        g = rng.normal(size=4) * 1000.0
        tau = effectiveness_matrix(float(x1[2]), vehicle) @ g
        assert_close(
            generalized_force_components(float(x1[2]), *g.tolist(), vehicle), tau, atol=1e-9
        )
        assert_close(
            generalized_force_trig(
                math.cos(x1[2]), math.sin(x1[2]), *g.tolist(), vehicle.geometry_constants
            ),
            tau,
            atol=1e-9,
        )


def test_plant_step_matches_rk4_of_the_vector_model(vehicle):
    """
    RK4 of the vector model (2)-(3).

    x' = (x2, f(x1, x2, V_c) + M^-1 (B(psi) W f_lag + d)), the lag f_lag exact at the stage
    times.
    """
    from rov_model.model import effectiveness_matrix, ThrusterParameters
    from rov_scenario.scenario import load_scenario
    from rov_sim.plant import Plant

    thrusters = ThrusterParameters.from_yaml()
    sc = load_scenario('paper')
    plant = Plant(vehicle, thrusters, sc, seed=0)
    rng = np.random.default_rng(7)
    minv = 1.0 / np.array([vehicle.p1, vehicle.p1, vehicle.p6])
    h = plant.dt
    T = thrusters.time_constant
    for k in range(int(round(sc.duration_s / h))):
        if k % 50:
            plant.step(rng.uniform(-1.2, 1.2, 4) * thrusters.u_max)
            continue
        truth = plant.truth()
        x = np.concatenate([truth.x1, truth.x2])
        f0 = truth.thrust
        u = np.clip(rng.uniform(-1.2, 1.2, 4) * thrusters.u_max, -thrusters.u_max, thrusters.u_max)

        def deriv(xs, s):
            lag = u + (f0 - u) * math.exp(-s / T)
            tau = effectiveness_matrix(float(xs[2]), vehicle) @ (truth.w * lag) + truth.d
            acc = (
                drift_formula(xs[:3], xs[3:], truth.current.vx, truth.current.vy, vehicle)
                + minv * tau
            )
            return np.concatenate([xs[3:], acc])

        k1 = deriv(x, 0.0)
        k2 = deriv(x + 0.5 * h * k1, 0.5 * h)
        k3 = deriv(x + 0.5 * h * k2, 0.5 * h)
        k4 = deriv(x + h * k3, h)
        expected = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        plant.step(u)
        after = plant.truth()
        assert_close(np.concatenate([after.x1, after.x2]), expected, atol=1e-12)
        assert_close(after.thrust, u + (f0 - u) * math.exp(-h / T), atol=1e-9)


# ---------------------------------------------------------------- FDD: SMO (6)-(7), LPF (9), (10),
# (15)


def test_sos_filter_step_matches_scipy_sosfilt():
    from rov_fdd.lowpass import design_residual_filter, SosFilter
    import scipy.signal

    sos, _, _ = design_residual_filter()
    rng = np.random.default_rng(8)
    for channels in (3, 2, 1):
        x = rng.normal(size=(3000, channels)) * rng.uniform(0.1, 100.0, channels)
        f = SosFilter(sos, channels)
        y = np.array([f.step(row) for row in x.tolist()])
        expected = scipy.signal.sosfilt(sos, x, axis=0)
        assert_close(y, expected, atol=1e-12 * np.max(np.abs(expected)))


def observer_formula(smo, x1_hat, x2_hat, x1, x2, tau_c):
    """
    One sample of the discretized SMO (module docstring of rov_fdd.observer), as vectors.

    Returns (v, x1_hat+, x2_hat+); v = Gamma n with the implicit set-valued term n.
    """
    from rov_fdd.observer import implicit_unit_injection

    h, k, gamma = smo.dt, np.array(smo.k_gain), np.array(smo.gamma_diag)
    e1 = x1 - x1_hat
    e1[2] = math.remainder(e1[2], 2.0 * math.pi)
    e2 = x2 - x2_hat
    s = e2 + k * e1
    v = gamma * np.array(implicit_unit_injection(tuple(s.tolist()), tuple((h * gamma).tolist())))
    f = drift_formula(x1, x2, smo.current.vx, smo.current.vy, smo.params)
    minv = 1.0 / np.array([smo.params.p1, smo.params.p1, smo.params.p6])
    return v, x1_hat + h * x2_hat, x2_hat + h * (f + minv * tau_c + k * e2 + v)


def test_observer_step_matches_formula(vehicle):
    from rov_fdd.observer import SlidingModeObserver

    rng = np.random.default_rng(9)
    for trial in range(20):
        smo = SlidingModeObserver(
            vehicle,
            MarineCurrent(*(rng.normal(size=2) * 0.3).tolist()),
            rng.uniform(1.0, 20.0, 3),
            float(rng.uniform(0.0, 0.5)),
            rng.uniform(0.1, 2.0, 3),
            0.005,
        )
        x1 = rng.normal(size=3) * [30.0, 30.0, 3.0]
        x2 = rng.normal(size=3)
        smo.reset(x1 + rng.normal(size=3) * 0.1, x2 + rng.normal(size=3) * 0.1)
        for _ in range(200):
            x1_hat, x2_hat = np.array(smo.x1_hat), np.array(smo.x2_hat)
            x1 = x1 + 0.005 * x2 + rng.normal(size=3) * 0.01
            x2 = x2 + rng.normal(size=3) * 0.05 * (10.0 if trial % 4 == 0 else 1.0)
            tau = rng.normal(size=3) * 1000.0
            v_exp, x1h_exp, x2h_exp = observer_formula(smo, x1_hat, x2_hat, x1, x2, tau)
            v = smo.step(x1, x2, tau)
            assert_close(v, v_exp, atol=1e-12)
            assert_close(smo.x1_hat, x1h_exp, atol=1e-12)
            assert_close(smo.x2_hat, x2h_exp, atol=1e-12)


def test_detector_matches_observer_lowpass_and_threshold_formula(vehicle):
    """
    Detector = SMO, LPF (9) and threshold (10) on a fresh SMO and LPF.

    The SMO driven by the lagged tau_c; xi_eq = LPF(v) (9) per component, ||Xi xi_eq|| and
    c1 + c2 ||tau_c|| (10).
    """
    from rov_fdd.config import build_detector, DEFAULT_FDD_FILE, load_fdd_params
    import scipy.signal

    p = load_fdd_params(DEFAULT_FDD_FILE)
    det = build_detector(p, vehicle)
    twin = build_detector(p, vehicle)
    rng = np.random.default_rng(10)
    n = 2000
    x1 = np.cumsum(rng.normal(size=(n, 3)) * 0.01, axis=0) + [30.0, 0.0, 3.0]
    x2 = rng.normal(size=(n, 3)) * 0.05
    tau = rng.normal(size=(n, 3)) * 500.0 + [2000.0, -1000.0, 300.0]
    # the SMO's input is tau_c through the thrusters' first-order lag T, its step average (the
    # exact response to tau_c held over the step, from the state left by the previous steps)
    tc, h = det.thruster_time_constant_s, 0.005
    assert tc > 0.0
    decay, mean = math.exp(-h / tc), tc / h * (1.0 - math.exp(-h / tc))
    thrust = tau[0].copy()
    vs, outs = [], []
    for k in range(n):
        outs.append(det.step(k * h, x1[k], x2[k], tau[k]))
        delivered = tau[k] + (thrust - tau[k]) * mean
        thrust = tau[k] + (thrust - tau[k]) * decay
        vs.append(
            twin.observer.step(
                (x1[k, 0], x1[k, 1], twin.unwrap_heading(float(x1[k, 2]))), x2[k], delivered
            )
        )
    xi = scipy.signal.sosfilt(det.lowpass.sos, np.array(vs), axis=0)
    scale = np.array(det.xi_scale)
    assert_close([o.injection for o in outs], vs, atol=1e-12)
    assert_close([o.xi_eq for o in outs], xi, atol=1e-12 * np.max(np.abs(xi)))
    assert_close([o.norm for o in outs], np.linalg.norm(scale * xi, axis=1), atol=1e-9)
    assert_close([o.threshold for o in outs], det.c1 + det.c2 * np.linalg.norm(tau, axis=1))


def test_isolator_records_inputs_and_r_is_the_normalized_dft(vehicle):
    """
    The ring buffer holds the floats it was given.

    r = 2 |X(f)| / N over the window (15) equals the FFT bin.
    """
    from rov_fdd.config import build_isolator, DEFAULT_FDD_FILE, load_fdd_params

    p = dict(load_fdd_params(DEFAULT_FDD_FILE))
    iso = build_isolator(p, vehicle)
    iso.identifier = None
    rng = np.random.default_rng(11)
    dt = iso.dt
    n_window = iso.window_samples
    duration = p['afd.duration_s']
    n = int(round(duration / dt)) + 50
    x2 = rng.normal(size=(n, 3)) * 1e-3
    u = rng.normal(size=(n, 4)) * 100.0
    tau = rng.normal(size=(n, 3)) * 100.0
    xi = rng.normal(size=(n, 3)) * 1e-3
    t0 = 20 * dt
    iso.announce(t0, duration, [1.0, 1.0, 1.0, 1.0])
    result = None
    for k in range(n):
        psi = float(rng.normal())
        if k % 3:
            r = iso.step(k * dt, x2[k], psi, u[k], tau[k], xi[k])
        else:
            r = iso.step(
                k * dt, x2[k].tolist(), psi, list(u[k]), tuple(tau[k]), xi[k].astype(np.float32)
            )
        assert iso._buffer[-1] == (
            k * dt,
            psi,
            *[float(v) for v in u[k]],
            *[float(v) for v in tau[k]],
            *[float(v) for v in xi[k].astype(np.float32 if k % 3 == 0 else np.float64)],
        )
        result = result or r
    assert result is not None and result.valid
    end = int(round((t0 + duration) / dt))
    window = x2[end - n_window:end]
    k_bin = p['afd.frequency_hz'] * n_window * dt
    expected = 2.0 * np.abs(np.fft.fft(window, axis=0)[int(round(k_bin))]) / n_window
    assert_close(result.r, expected, atol=1e-15)
    assert_close(result.velocities, window)


def test_supervisor_commands_follow_the_phase(vehicle):
    """Hold outside NOMINAL, injection parameters (11) only while INJECTING, t0 from then on."""
    from rov_fdd.config import build_supervisor, DEFAULT_FDD_FILE, load_fdd_params
    from rov_fdd.supervisor import Phase

    sup = build_supervisor(load_fdd_params(DEFAULT_FDD_FILE))
    seen = set()
    t = 0.0
    pending = False
    for k in range(6000):
        t = k * 0.005
        norm = 1e4 if 100 <= k < 4000 else 0.0
        cmds = sup.step(t, norm, 10.0, True)
        if sup.waiting_for_isolation and not pending:
            pending = True
            cmds += sup.on_isolation(
                sup.current_t0, 'fault', [1.0, 1.0, 1.0], 2, [1.0, 0.5, 1.0, 1.0], True
            )
        elif not sup.waiting_for_isolation:
            pending = False
        phase = sup.phase
        seen.add(phase)
        for c in cmds:
            assert isinstance(c.hold, bool) and isinstance(c.afd_active, bool)
        if cmds and not pending:
            c = cmds[-1]
            assert c.stamp == t
            assert c.hold == (phase is not Phase.NOMINAL)
            assert c.afd_active == (phase is Phase.INJECTING)
            if phase is Phase.INJECTING:
                assert (c.t0, c.amplitude, c.frequency, c.duration) == (
                    sup.current_t0,
                    sup.amplitude,
                    sup.frequency,
                    sup.duration,
                )
            else:
                assert (c.amplitude, c.frequency, c.duration) == (0.0, 0.0, 0.0)
                assert c.t0 == (
                    sup.current_t0 if phase in (Phase.DECIDING, Phase.IDENTIFYING) else 0.0
                )
    assert {Phase.NOMINAL, Phase.DETECTED, Phase.INJECTING, Phase.IDENTIFYING} <= seen


# ---------------------------------------------------------------- identification (after (15))


def test_effectiveness_matrices_stack_effectiveness_matrix(vehicle):
    from rov_model.model import effectiveness_matrices, effectiveness_matrix

    psi = np.random.default_rng(12).uniform(-20.0, 20.0, 3000)
    assert_close(
        effectiveness_matrices(psi, vehicle),
        np.stack([effectiveness_matrix(float(p), vehicle) for p in psi]),
        atol=1e-15,
    )
    assert effectiveness_matrices(np.zeros(0), vehicle).shape == (0, 3, 4)


def test_thrust_lag_average_matches_the_row_recursion():
    """out_k = u_k + (s_k - u_k) beta, s_k+1 = alpha s_k + (1 - alpha) u_k, s_0 = u_0."""
    from rov_fdd.identification import thrust_lag_average

    rng = np.random.default_rng(13)
    for shape in ((500, 4), (300,), (200, 3)):
        u = rng.normal(size=shape) * 1000.0
        tc, dt = float(rng.uniform(0.01, 1.0)), 0.005
        alpha = math.exp(-dt / tc)
        beta = tc / dt * (1.0 - alpha)
        expected = np.empty_like(u)
        state = u[0].copy()
        for k in range(u.shape[0]):
            expected[k] = u[k] + (state - u[k]) * beta
            state = alpha * state + (1.0 - alpha) * u[k]
        assert_close(thrust_lag_average(u, tc, dt), expected, atol=1e-12)


def test_batch_goertzel_matches_the_vector_recursion():
    from rov_fdd.goertzel import goertzel

    rng = np.random.default_rng(14)
    for shape in ((800, 3), (801, 12), (64,), (100, 2, 3)):
        x = rng.normal(size=shape)
        k = float(rng.uniform(0.5, 5.0))
        omega = 2.0 * math.pi * k / shape[0]
        s1 = np.zeros(shape[1:])
        s2 = np.zeros(shape[1:])
        for sample in x:
            s1, s2 = sample + 2.0 * math.cos(omega) * s1 - s2, s1
        expected = np.exp(-1j * omega * (shape[0] - 1)) * (s1 - np.exp(-1j * omega) * s2)
        value = goertzel(x, k)
        assert value.shape == expected.shape
        assert_close(value.real, expected.real, atol=1e-12)
        assert_close(value.imag, expected.imag, atol=1e-12)
        assert_close(goertzel(np.moveaxis(x, 0, -1), k, axis=-1).real, expected.real, atol=1e-12)


# ---------------------------------------------------------------- per-step result types


def test_written_out_inits_keep_the_frozen_dataclass_contract():
    """
    The per-step result types write their __init__ out for speed.

    It must take exactly the fields, in order, and the instances must stay frozen, comparable
    and printable as the generated ones are.
    """
    import dataclasses
    import inspect

    from rov_control.allocation import AllocationResult
    from rov_control.core import ControlOutput
    from rov_fdd.supervisor import FddCommand
    from rov_sim.plant import Measurement, Truth

    for cls in (Measurement, Truth, ReferenceSample, AllocationResult, ControlOutput, FddCommand):
        names = [f.name for f in dataclasses.fields(cls)]
        assert list(inspect.signature(cls.__init__).parameters)[1:] == names, cls
        values = list(range(len(names)))
        obj = cls(*values)
        assert [getattr(obj, n) for n in names] == values
        assert obj == cls(**dict(zip(names, values))) and obj != cls(*values[:-1], -1)
        assert (
            repr(obj)
            == f'{cls.__name__}({", ".join(f"{n}={v!r}" for n, v in zip(names, values))})'
        )
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, names[0], 1)
        assert dataclasses.replace(obj, **{names[-1]: 99}) == cls(*values[:-1], 99)
    assert hash(FddCommand(0.0, False, False, 0.0, 0.0, 0.0, 0.0)) == hash(
        FddCommand(0.0, False, False, 0.0, 0.0, 0.0, 0.0)
    )


def test_allocator_input_caches_give_the_same_results(vehicle):
    """Re-using the same W_hat / bounds tuples (validated once) equals using fresh copies."""
    from rov_control.allocation_active_set import ActiveSetAllocator
    from rov_model.model import effectiveness_matrix

    cached, fresh = ActiveSetAllocator(vehicle, 3500.0), ActiveSetAllocator(vehicle, 3500.0)
    rng = np.random.default_rng(15)
    w = (1.0, 1.0, 1.0, 1.0)
    bounds = None
    for k in range(3000):
        if k % 200 == 0:
            w = tuple(rng.uniform(0.1, 1.0, 4).tolist())
        if k % 300 == 0:
            bounds = None if bounds is not None else tuple(rng.uniform(500.0, 3500.0, 4).tolist())
        psi = float(rng.uniform(-math.pi, math.pi))
        tau = effectiveness_matrix(psi, vehicle) @ (
            np.asarray(w) * rng.uniform(-1.4, 1.4, 4) * 3500.0
        )
        a = cached.allocate(tau, psi, w, bounds)
        b = fresh.allocate(tau.copy(), psi, list(w), None if bounds is None else list(bounds))
        assert np.array_equal(a.u_c, b.u_c) and np.array_equal(a.attained, b.attained)
        assert (a.status, a.iterations, a.feasible) == (b.status, b.iterations, b.feasible)
    with pytest.raises(ValueError, match='w_hat'):
        cached.allocate(tau, psi, None)
    with pytest.raises(ValueError, match='w_hat'):
        cached.allocate(tau, psi, (2.0, 1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match='bounds'):
        cached.allocate(tau, psi, w, (1e9, 0.0, 0.0, 0.0))


# ---------------------------------------------------------------- message conversions


def test_array_msg_and_odometry_conversions_match_the_elementwise_formulas():
    from rov_msgs_py.convert import array_msg, array_values, odometry_to_state, state_to_odometry

    rng = np.random.default_rng(16)
    for values in (
        rng.normal(size=7),
        rng.integers(-5, 5, size=(2, 3)),
        [0.0, -0.0, math.nan, math.inf],
        (1, 2.5),
        np.float32(3.25),
    ):
        data = list(array_msg(values).data)
        expected = [float(v) for v in np.asarray(values, dtype=float).ravel()]
        assert all(type(v) is float for v in array_msg(values).data)
        np.testing.assert_array_equal(data, expected)
        assert [math.copysign(1.0, v) for v in data] == [math.copysign(1.0, v) for v in expected]
        np.testing.assert_array_equal(array_values(array_msg(values)), np.asarray(expected))
    for _ in range(500):
        x1 = rng.normal(size=3) * [30.0, 30.0, 4.0]
        x2 = rng.normal(size=3)
        msg = state_to_odometry(float(rng.uniform(0, 100)), x1, x2)
        c, s = math.cos(x1[2]), math.sin(x1[2])
        tw = msg.twist.twist
        assert_close(
            [tw.linear.x, tw.linear.y, tw.angular.z],
            [c * x2[0] + s * x2[1], -s * x2[0] + c * x2[1], x2[2]],
        )
        assert_close([msg.pose.pose.position.x, msg.pose.pose.position.y], x1[:2])
        _, y1, y2 = odometry_to_state(msg)
        assert_close(y1, [x1[0], x1[1], math.remainder(x1[2], 2.0 * math.pi)], atol=1e-12)
        assert_close(y2, x2, atol=1e-12)
