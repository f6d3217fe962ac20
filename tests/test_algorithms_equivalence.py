"""The per-step algorithm code is written on plain floats for speed; these tests check it against the
straightforward vector formulas of the paper's equations on random inputs (relative tolerance 1e-12), so a
future change that breaks the equivalence fails here."""
import math

import numpy as np
import pytest

from rov_control.backstepping import BacksteppingController, BacksteppingGains
from rov_control.core import ControllerCore
from rov_control.reference import EllipseReference, HoldableReference, ReferenceSample, wrap_angle
from rov_sim.model import MarineCurrent, ModelParameters, drift, inertia_matrix, null_space_direction

RTOL = 1e-12


def close(a, b, atol=0.0):
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=RTOL, atol=atol)


@pytest.fixture(scope='module')
def vehicle():
    return ModelParameters.from_yaml()


# ---------------------------------------------------------------- reference (x_d, x_d_dot, x_d_ddot)

def ellipse_reference_formula(ref: EllipseReference, t: float):
    """p(theta) = c + (a cos theta, b sin theta) and its time derivatives through theta(t), tangent heading."""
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
        ref = EllipseReference(center_x=float(rng.normal() * 10), center_y=float(rng.normal() * 10),
                               semi_axis_x=float(rng.uniform(1, 40)), semi_axis_y=float(rng.uniform(1, 40)),
                               period_s=float(rng.uniform(10, 200)), heading=heading,
                               heading_rad=float(rng.normal()), ramp_s=float(rng.choice([0.0, rng.uniform(1, 20)])))
        t = float(rng.uniform(-5, 300))
        pos, vel, acc = ellipse_reference_formula(ref, t)
        sample = ref.sample(t)
        close(sample.pos, pos)
        close(sample.vel, vel, atol=1e-300)
        close(sample.acc, acc, atol=1e-300)
        comps = ref.sample_components(t)
        close(comps[0], pos)
        close(comps[1], vel, atol=1e-300)
        close(comps[2], acc, atol=1e-300)


def holdable_formula(h: HoldableReference, t: float, delta: np.ndarray, t_release: float, tau0: float):
    """Re-timed base reference: x_d = x_b(tau) + delta (1 - s), tau' = sigma = s(u), u = (t - t_release) / r."""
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
        integral = u ** 4 * (2.5 - 3.0 * u + u * u)
        s = u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u)
        ds = 30.0 * u * u * (1.0 - u) ** 2
        dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    base = h.base.sample(tau0 + r * integral)
    sigma, dsigma = s, ds / r
    pos = base.pos + delta * (1.0 - s)
    vel = base.vel * sigma - delta * (ds / r)
    acc = base.acc * sigma ** 2 + base.vel * dsigma - delta * (dds / r ** 2)
    return pos, vel, acc


def test_holdable_reference_matches_formula():
    rng = np.random.default_rng(2)
    base = EllipseReference(center_x=30.0, center_y=0.0, semi_axis_x=30.0, semi_axis_y=15.0, period_s=120.0,
                            ramp_s=10.0)
    h = HoldableReference(base, 5.0)
    t_release, tau0, delta = -math.inf, 0.0, np.zeros(3)
    t = 0.0
    for _ in range(400):
        t += float(rng.uniform(0.0, 2.0))
        if rng.uniform() < 0.05 and not h.held:
            h.hold(t, base.sample(t).pos + rng.normal(size=3) * [1.0, 1.0, 0.3] + [0.0, 0.0, 2 * math.pi])
            held = h.sample(t).pos.copy()
            tau_hold = h._clock(t)[0]
        elif rng.uniform() < 0.2 and h.held:
            h.release(t)
            delta = held - base.sample(tau_hold).pos
            t_release, tau0 = t, tau_hold
        sample = h.sample(t)
        if h.held:
            close(sample.pos, held)
            assert not np.any(sample.vel) and not np.any(sample.acc)
            continue
        pos, vel, acc = holdable_formula(h, t, delta, t_release, tau0)
        close(sample.pos, pos, atol=1e-12)
        close(sample.vel, vel, atol=1e-12)
        close(sample.acc, acc, atol=1e-12)


def test_wrap_angle_same_on_floats_and_numpy_scalars():
    rng = np.random.default_rng(3)
    angles = np.concatenate([rng.uniform(-50, 50, 20000), np.arange(-20, 21) * math.pi,
                             np.arange(-20, 21) * math.pi + 1e-15])
    for a in angles.tolist():
        assert wrap_angle(a) == wrap_angle(np.float64(a))


# ---------------------------------------------------------------- backstepping law

def backstepping_formula(law: BacksteppingController, x1, x2, ref: ReferenceSample, current) -> np.ndarray:
    """tau_c = M (alpha_dot - f - Lambda z1 - K2 z2), z1 = x1 - x_d (psi wrapped), alpha = x_d_dot - K1 z1."""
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
        gains = BacksteppingGains(k1=rng.uniform(0.05, 2.0, 3), k2=rng.uniform(0.05, 2.0, 3),
                                  lam=rng.uniform(0.0, 1.0, 3))
        law = BacksteppingController(vehicle, gains)
        x1 = rng.normal(size=3) * [30.0, 30.0, 10.0]
        x2 = rng.normal(size=3) * [1.0, 1.0, 0.5]
        ref = ReferenceSample(x1 + rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 0.1)
        current = MarineCurrent(float(rng.normal() * 0.3), float(rng.normal() * 0.3))
        expected = backstepping_formula(law, x1, x2, ref, current)
        close(law.wrench(x1, x2, ref, current), expected, atol=1e-9)
        comps = law.wrench_components(x1.tolist(), x2.tolist(), ref.pos.tolist(), ref.vel.tolist(),
                                      ref.acc.tolist(), current)
        close(comps, expected, atol=1e-9)
    assert law.wrench_components([math.nan, 0.0, 0.0], [0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 3, current) is None
    assert np.all(np.isnan(law.wrench([math.inf, 0.0, 0.0], np.zeros(3), ref, current)))


# ---------------------------------------------------------------- one controller step (4), (5), (11)

def controller_step_formula(core: ControllerCore, t, x1, x2):
    """The vector form of ControllerCore.step: reference, law, allocation inside the AFD reservation,
    u = u_c + u_aux of (11), clipped to +-u_max."""
    ref = core.reference.sample(t - core.time_origin)
    tau_d = backstepping_formula(core.law, x1, x2, ref, core.current_estimate)
    afd = core.afd
    w_hat = core.w_hat
    if afd.active and afd.t0 <= t <= afd.t0 + afd.duration:
        n_aux = null_space_direction(np.maximum(w_hat, 1e-9))
        bounds = np.maximum(core.u_max - afd.amplitude * np.abs(n_aux), 0.0)
        alloc = core.allocator.allocate(tau_d, float(x1[2]), w_hat, bounds)
        u_aux = afd.amplitude * n_aux * math.sin(2.0 * math.pi * afd.frequency * (t - afd.t0))
    else:
        alloc = core.allocator.allocate(tau_d, float(x1[2]), w_hat)
        u_aux = np.zeros(4)
    u = alloc.u_c + u_aux
    saturated = bool(np.any(np.abs(u) > core.u_max))
    return ref, tau_d, alloc, u_aux, np.clip(u, -core.u_max, core.u_max), saturated


def test_controller_step_matches_formula(vehicle):
    from rov_msgs_py.param_file import params_for_node
    from rov_sim.plant import ThrusterParameters
    from rov_sim.scenario import load_scenario
    from pathlib import Path
    flat = params_for_node(Path(__file__).resolve().parents[1] / 'src' / 'rov_control' / 'rov_control' / 'config'
                           / 'controller.yaml')
    u_max = ThrusterParameters.from_yaml().u_max
    sc = load_scenario('paper')
    core = ControllerCore.from_param_dict(flat, vehicle, u_max, reference_dict=sc.reference,
                                          current_estimate=sc.nominal_current)
    twin = ControllerCore.from_param_dict(flat, vehicle, u_max, reference_dict=sc.reference,
                                          current_estimate=sc.nominal_current)
    rng = np.random.default_rng(5)
    t = 0.0
    n_window = n_sat = 0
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
        close(out.reference.pos, ref_f.pos)
        close(out.reference.vel, ref_f.vel, atol=1e-300)
        close(out.reference.acc, ref_f.acc, atol=1e-300)
        close(out.tau_demand, tau_d, atol=1e-9)
        close(out.u_c, alloc.u_c, atol=1e-9)
        close(out.tau_c, alloc.attained, atol=1e-9)
        close(out.unattained, alloc.unattained, atol=1e-9)
        close(out.u_aux, u_aux, atol=1e-300)
        close(out.u, u, atol=1e-9)
        assert out.injection_saturated == saturated and out.valid
        assert out.allocation.status == alloc.status and out.allocation.feasible == alloc.feasible
    assert n_window > 100 and n_sat > 0
