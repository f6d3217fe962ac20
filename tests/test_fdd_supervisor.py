"""The supervisor's state machine on scripted residual and isolation inputs."""
import math

import numpy as np
import pytest

from test_fdd_support import DT, FDD
from rov_fdd.config import build_supervisor
from rov_fdd.supervisor import Phase, Supervisor

SETTLE = FDD['supervisor.settle_s']
DURATION = FDD['afd.duration_s']


class Script:
    """Feeds residual samples at 200 Hz; `level(t)` gives ||Xi xi_eq||, the threshold is 400 N."""

    def __init__(self, sup: Supervisor):
        self.sup = sup
        self.k = 0
        self.commands = []
        self.phases = []

    def run(self, until, level, valid=lambda t: True, on_deciding=None):
        while self.k * DT < until - 1e-9:
            t = self.k * DT
            self.k += 1
            out = self.sup.step(t, level(t), 400.0, valid(t))
            if self.sup.waiting_for_isolation:
                assert out == []
                if on_deciding is not None:
                    out = on_deciding(self.sup, t)
            self.commands.extend(out)
            self.phases.append((t, self.sup.phase))


def disturbance(sup, t):
    return sup.on_isolation(sup.current_t0, 'disturbance', [1e-4, 2e-4, 1e-4], None, sup.w_hat, True)


def fault_on_3(sup, t):
    w = sup.w_hat.copy()
    w[2] = 0.7
    return sup.on_isolation(sup.current_t0, 'fault', [3e-4, 2e-3, 3e-3], 3, w, True)


def test_full_cycle_detect_settle_inject_decide_resume_and_commands():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(40.0, lambda t: 800.0 if 10.0 <= t < 25.0 else 100.0, on_deciding=disturbance)
    assert len(sup.phases) == 1
    ph = sup.phases[0]
    assert ph.t_detect == pytest.approx(10.0 + FDD['supervisor.persistence_s'], abs=2 * DT)
    assert ph.t_start == pytest.approx(ph.t_detect + SETTLE, abs=2 * DT)
    assert ph.t_end == pytest.approx(ph.t_start + DURATION, abs=2 * DT)
    assert ph.decision == 'disturbance' and ph.w_hat == [1.0, 1.0, 1.0, 1.0]
    # one command per residual sample, in order, answering its stamp
    assert [c.stamp for c in s.commands] == pytest.approx([k * DT for k in range(len(s.commands))])
    by_t = {round(c.stamp, 6): c for c in s.commands}
    assert not by_t[round(5.0, 6)].hold
    c = by_t[round(ph.t_start + 1.0, 6)]
    assert c.hold and c.afd_active and c.t0 == ph.t_start
    assert (c.amplitude, c.frequency, c.duration) == (FDD['afd.amplitude_n'], FDD['afd.frequency_hz'], DURATION)
    assert by_t[round(ph.t_detect + 1.0, 6)].hold and not by_t[round(ph.t_detect + 1.0, 6)].afd_active
    assert not by_t[round(ph.t_end + 0.5, 6)].hold
    # the residual stayed high until 25 s: no second phase (detection re-armed only after it fell)
    events = [e.message for e in sup.drain_events()]
    assert any('re-armed' in m for m in events)
    assert sum('nominal -> detected' in m for m in events) == 1


def test_persistent_disturbance_gives_one_phase_then_rearms_and_detects_again():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(80.0, lambda t: 800.0 if (10.0 <= t < 40.0 or t >= 60.0) else 100.0, on_deciding=disturbance)
    assert len(sup.phases) == 2
    assert sup.phases[1].t_detect == pytest.approx(60.0 + FDD['supervisor.persistence_s'], abs=2 * DT)


def test_fault_identification_publishes_w_hat_once_and_holds_for_identify_hold():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(40.0, lambda t: 900.0 if 20.0 <= t < 34.0 else 100.0, on_deciding=fault_on_3)
    ph = sup.phases[0]
    assert ph.decision == 'fault' and ph.isolated_thruster == 3
    assert ph.w_hat == [1.0, 1.0, 0.7, 1.0]
    np.testing.assert_allclose(sup.take_w_hat_update(), [1.0, 1.0, 0.7, 1.0])
    assert sup.take_w_hat_update() is None
    identifying = [t for t, p in s.phases if p is Phase.IDENTIFYING]
    assert identifying and identifying[-1] - identifying[0] == pytest.approx(FDD['supervisor.identify_hold_s'],
                                                                             abs=2 * DT)
    resume = {round(c.stamp, 6): c for c in s.commands}
    assert resume[round(identifying[0], 6)].hold and not resume[round(identifying[-1] + DT, 6)].hold


def test_fault_during_the_hold_of_a_disturbance_phase():
    """A fault appears while the vehicle is held for a disturbance: the same phase diagnoses it."""
    sup = build_supervisor(FDD)
    s = Script(sup)
    # disturbance from 10 s; at 12 s (during the settle hold) a fault adds to it
    s.run(50.0, lambda t: 100.0 if t < 10.0 else (700.0 if t < 12.0 else 1200.0), on_deciding=fault_on_3)
    assert len(sup.phases) == 1
    assert sup.phases[0].decision == 'fault' and sup.phases[0].isolated_thruster == 3
    assert sup.w_hat[2] == 0.7


def test_new_fault_on_top_of_a_persistent_disturbance_rearms_on_the_rise():
    sup = build_supervisor(FDD)
    s = Script(sup)
    rise = FDD['supervisor.rearm_rise_n']
    s.run(60.0, lambda t: 800.0 if t < 40.0 else 800.0 + rise + 200.0, on_deciding=disturbance)
    assert len(sup.phases) == 2 and sup.phases[1].t_detect >= 40.0


def test_deferral_buffers_samples_until_the_isolation_result():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(5.0 + SETTLE + DURATION + 0.6, lambda t: 800.0 if t >= 5.0 else 100.0)
    assert sup.waiting_for_isolation
    n_buffered = s.k - len(s.commands)
    assert n_buffered > 0
    out = sup.on_isolation(sup.current_t0 + 1.0, 'fault', [1, 1, 1], 3, [1, 1, 0.7, 1], True)
    assert out == [] and sup.waiting_for_isolation      # a result for another phase is ignored
    out = disturbance(sup, 0.0)
    assert len(out) == n_buffered and not sup.waiting_for_isolation
    assert [c.stamp for c in out] == pytest.approx([k * DT for k in range(len(s.commands), s.k)])


def test_isolation_timeout_and_invalid_results_never_change_w_hat():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(5.0 + SETTLE + DURATION + FDD['supervisor.decision_timeout_s'] + 1.0,
          lambda t: 800.0 if t >= 5.0 else 100.0)
    assert not sup.waiting_for_isolation and sup.phases[0].decision is None
    assert any(e.level == 'error' and 'timed out' not in e.message and 'no isolation result' in e.message
               for e in sup.drain_events())
    assert s.k == len(s.commands)
    sup2 = build_supervisor(FDD)
    s2 = Script(sup2)
    s2.run(30.0, lambda t: 800.0 if t >= 5.0 else 100.0,
           on_deciding=lambda sup, t: sup.on_isolation(sup.current_t0, None, [math.nan] * 3, None, sup.w_hat, False,
                                                       'non-finite velocity'))
    assert sup2.phases[0].decision is None and np.all(sup2.w_hat == 1.0) and sup2.take_w_hat_update() is None
    sup3 = build_supervisor(FDD)
    s3 = Script(sup3)
    s3.run(30.0, lambda t: 800.0 if t >= 5.0 else 100.0,
           on_deciding=lambda sup, t: sup.on_isolation(sup.current_t0, 'fault', [1e-2] * 3, None, sup.w_hat, True,
                                                       'not identified'))
    assert sup3.phases[0].decision == 'fault' and sup3.take_w_hat_update() is None


def test_invalid_residual_never_detects_and_is_reported():
    sup = build_supervisor(FDD)
    s = Script(sup)
    s.run(20.0, lambda t: 5000.0 if 5.0 <= t < 10.0 else 100.0, valid=lambda t: not (5.0 <= t < 10.0))
    assert sup.phases == []
    events = sup.drain_events()
    assert sum(e.level == 'error' for e in events) == 1
    assert any('resumed' in e.message for e in events)
    s.run(21.0, lambda t: math.nan)
    assert sup.phases == [] and not sup.input_ok


def test_bad_configuration_is_rejected():
    with pytest.raises(ValueError):
        Supervisor([1.0, 1.0, 0.0, 1.0], 500.0, 0.5, 10.0, 3.0, 1.0, 0.1, 1.0, 10.0, 300.0, 1.0)
    with pytest.raises(ValueError):
        Supervisor([1.0] * 4, 500.0, 0.5, -10.0, 3.0, 1.0, 0.1, 1.0, 10.0, 300.0, 1.0)


def test_no_rearm_while_the_vehicle_re_accelerates_after_the_release():
    """C1-like: the residual of a drag-borne disturbance vanishes while held and grows back with speed."""
    sup = build_supervisor(FDD)
    s = Script(sup)
    t_resume = 10.0 + FDD['supervisor.persistence_s'] + SETTLE + DURATION
    dip_end = t_resume + 0.8 * FDD['supervisor.rearm_delay_s']

    def level(t):
        if t < 10.0 or t >= 60.0:
            return 100.0
        if t < t_resume or t >= dip_end:
            return 800.0
        return 100.0          # held and re-accelerating: the disturbance is not visible
    s.run(70.0, level, on_deciding=disturbance)
    assert len(sup.phases) == 1
    assert any('re-armed' in e.message and e.t > 60.0 for e in sup.drain_events())


def test_requested_afd_phase_without_detection():
    sup = build_supervisor(FDD)
    sup.detection_enabled = False
    sup.request_afd(3.0)
    s = Script(sup)
    s.run(3.0 + SETTLE + DURATION + 1.0, lambda t: 5000.0, on_deciding=disturbance)
    assert len(sup.phases) == 1 and sup.phases[0].t_detect == pytest.approx(3.0)
    assert sup.phases[0].decision == 'disturbance'
