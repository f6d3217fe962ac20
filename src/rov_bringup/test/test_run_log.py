"""The recorder's run log without a node: time origin, phase log, pauses, safe state, record."""

import numpy as np
import pytest
from rov_bringup.recorder import DECODERS
from rov_bringup.run_log import RunLog
from rov_control import safe_state
from rov_msgs_py import topics
from rov_msgs_py.codecs import FddCommand, Isolation, Residual
from rov_msgs_py.convert import array_msg
from rov_msgs_py.serialization import serialize_message


def cdr(values, layout):
    return serialize_message(array_msg(values, layout))


def test_the_first_stamp_sets_the_origin_sim_or_wall():
    sim = RunLog(DECODERS)
    sim.advance(0.5, wall=3.0)
    sim.advance(0.25, wall=3.1)  # an older stamp does not move the time back
    assert sim.time_origin == 0.0 and sim.sim_time == 0.5 and sim.elapsed == 0.5
    assert sim.first_sample_wall == 3.0 and sim.sim_time_ns == 500_000_000
    vehicle = RunLog(DECODERS)
    vehicle.advance(1.7e9, wall=1.0)
    assert vehicle.time_origin == 1.7e9 and vehicle.elapsed == 0.0


def test_on_an_autopilots_clock_the_first_odometry_is_the_origin():
    """SITL's /clock starts at its boot, the mission at the first odometry (~40 s later)."""
    log = RunLog(DECODERS)
    log.advance(1.5, wall=1.0, origin='none')  # /clock before the EKF origin
    assert log.time_origin is None and log.elapsed == 0.0
    log.advance(41.125, wall=11.0, origin='this')  # the first odometry
    log.advance(51.125, wall=13.5, origin='none')
    assert log.time_origin == 41.125 and log.elapsed == 10.0 and log.first_sample_wall == 11.0


def test_phase_changes_and_pauses_from_the_supervisor_status():
    log = RunLog(DECODERS)
    values = {'phase': 'nominal', 'paused': 'False'}
    assert 'FDD phase - -> nominal' in log.on_supervisor_status(0.0, '', values)
    assert log.on_supervisor_status(0.1, '', values) == ''
    log.on_supervisor_status(1.0, '', {'phase': 'deciding', 'paused': 'False'})
    done = {'phase': 'nominal', 'decision': 'fault', 'isolated_thruster': '3', 'w_hat': '1,1'}
    line = log.on_supervisor_status(2.0, '', {**done, 'paused': 'True'})
    assert 'decision fault' in line and 'thruster 3' in line and len(log.status_log) == 3
    assert log.record('x', 1.0, 0.1, (1.0, 1.0, 1.0)).extra['pauses'] == [(2.0, True)]


def test_the_sequential_peak_of_the_statuses_reaches_the_summary_only_when_sent():
    from rov_bringup.run_report import build_summary, SUMMARY_KEYS

    log = RunLog(DECODERS)
    for t, peak in ((0.0, '0.25'), (1.0, '3.5'), (2.0, '3.5')):  # a running peak, repeated
        log.on_supervisor_status(t, '', {'phase': 'nominal', 'sequential_peak_ns': peak})
    log.on_supervisor_status(2.5, '', {'phase': 'settle', 'sequential_peak_ns': '4.125'})
    rec = log.record('x', 1.0, 0.1, (1.0, 1.0, 1.0))
    assert rec.extra['sequential_peak_ns'] == 4.125  # the phase change carries the last one
    assert build_summary(rec)['sequential'] == {'max_statistic_ns': 4.125}
    paper = RunLog(DECODERS)  # sequential.test paper: the statuses carry no peak
    paper.on_supervisor_status(0.0, '', {'phase': 'nominal'})
    assert tuple(build_summary(paper.record('x', 1.0, 0.1, (1.0, 1.0, 1.0)))) == SUMMARY_KEYS


def test_safe_state_decisions_are_kept_once_and_in_time_order():
    log = RunLog(DECODERS)
    values = {
        't (s)': '5.0',
        'code': 'c',
        'reason': 'r',
        'policy': 'hold',
        'action': 'hold',
        'w_hat': '1,0,1,1',
        'utilisation': 'nan',
    }
    log.on_safe_state(safe_state.STATUS_NAME, True, values)
    log.on_safe_state(safe_state.STATUS_NAME, True, dict(values, reason='again'))
    log.on_safe_state(safe_state.STATUS_NAME, False, dict(values, **{'t (s)': '1.0'}))
    log.on_safe_state('other', True, dict(values, **{'t (s)': '2.0'}))
    decisions = log.safe_state_decisions()
    assert [d['t'] for d in decisions] == [5.0] and decisions[0]['reason'] == 'r'


def test_the_record_reads_the_arrays_through_their_codecs():
    log = RunLog(DECODERS)
    log.advance(1.7e9, wall=0.0)  # wall stamps: times counted from the first
    for k in range(3):
        t = 1.7e9 + k
        res = Residual((0.1 * k, 0.0, 0.0), 50.0 + k, 400.0, t)
        log.received[topics.RESIDUAL].append(cdr(res.to_values(), topics.RESIDUAL_LAYOUT))
        cmd = FddCommand(t, k > 0, k > 1, 1.7e9 + 1.5, 80.0, 0.5, 4.0, (1.0, 1.0, 0.7, 1.0))
        log.received[topics.FDD_COMMAND].append(cdr(cmd.to_values(), topics.FDD_COMMAND_LAYOUT))
    w = (1.0, 1.0, 0.7, 1.0)
    iso = Isolation(1.7e9 + 2.0, 1.7e9 + 1.5, 'fault', (1e-3, 2e-3, 3e-3), 3, w, True)
    log.received[topics.ISOLATION].append(cdr(iso.to_values(), topics.ISOLATION_LAYOUT))
    log.received[topics.RESIDUAL].append(cdr([1.0, 2.0], None))  # wrong length: left out
    rec = log.record('x', 1.0, 0.1, (1.0, 1.0, 1.0))
    assert rec.residual.t.tolist() == [0.0, 1.0, 2.0]
    assert rec.residual.v[:, Residual.column('norm_Xi_xi_eq')].tolist() == [50.0, 51.0, 52.0]
    assert rec.command.v[:, FddCommand.column('afd_t0_s')].tolist() == [1.5] * 3
    assert rec.w_hat.v[-1].tolist() == [1.0, 1.0, 0.7, 1.0]
    got = Isolation.from_series_row(rec.isolation.t[0], rec.isolation.v[0])
    assert got.t0 == pytest.approx(1.5) and got.isolated_thruster == 3 and got.valid
    assert log.last_command_stamp() == 1.7e9 + 2.0
    assert np.all(rec.thrust.v.shape == (0, 4))
