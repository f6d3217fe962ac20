"""rov_bringup.run_report on hand-made RunRecords."""

import numpy as np
from rov_bringup.run_report import build_summary, RunRecord, Series, tracking_error


def _record(truth_t, truth_xy):
    empty = Series(np.zeros(0), np.zeros((0, 1)))
    n = len(truth_t)
    truth_v = np.zeros((n, 15))
    truth_v[:, :2] = truth_xy
    truth_v[:, 6:10] = 1.0
    ref_t = np.array([0.0, 1.0])
    return RunRecord(
        scenario='hand',
        wall_time_s=1.0,
        odom=Series(np.array(truth_t, float), truth_v[:, :6]),
        reference=Series(ref_t, np.zeros((2, 3))),
        thrust=Series(ref_t, np.zeros((2, 4))),
        residual=empty,
        command=Series(np.zeros(0), np.zeros((0, 6))),
        isolation=Series(np.zeros(0), np.zeros((0, 11))),
        w_hat=empty,
        truth=Series(np.array(truth_t, float), truth_v),
    )


def test_a_repeated_step_counts_once():
    t = [0.0, 0.5, 1.0]
    xy = [[0.0, 0.0], [3.0, 4.0], [0.0, 0.0]]
    once = _record(t, xy)
    repeated = _record([0.0, 0.0, 0.0, 0.5, 1.0], [[0.0, 0.0]] * 3 + xy[1:])
    err = tracking_error(repeated)
    assert err.t.tolist() == t
    assert np.array_equal(err.v, tracking_error(once).v)
    a, b = build_summary(once), build_summary(repeated)
    assert a['tracking_rmse_m'] == b['tracking_rmse_m'] == np.sqrt(25.0 / 3.0)
    assert a['max_tracking_error_m'] == b['max_tracking_error_m'] == 5.0


def test_a_record_cut_at_a_time_keeps_what_came_before_in_every_series():
    rec = _record([0.0, 0.5, 1.0, 1.5], [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [9.0, 9.0]])
    cut = rec.until(1.0)
    assert cut.odom.t.tolist() == cut.truth.t.tolist() == [0.0, 0.5, 1.0]
    assert cut.thrust.t.tolist() == [0.0, 1.0] and cut.truth.v.shape == (3, 15)
    assert build_summary(cut)['sim_time_s'] == 1.0
    assert build_summary(cut)['max_tracking_error_m'] == 2.0  # the sample at 1.5 s is gone
    assert len(rec.odom) == 4  # the record itself is unchanged


def test_the_hold_at_the_end_of_the_mission_is_no_phase():
    """A hold without injection from the safe state on is the end, not a phase; one before is."""
    from dataclasses import replace

    from rov_bringup.run_report import afd_phases

    t = np.arange(0.0, 10.0, 1.0)
    cmd = np.zeros((len(t), 6))
    cmd[2:4, 0] = 1.0  # a hold at 2 s without an injection (an invalid phase)
    cmd[7:, 0] = 1.0  # the supervisor's hold after the safe state at 6.5 s
    rec = replace(_record([0.0, 1.0], [[0.0, 0.0]] * 2), command=Series(t, cmd))
    assert [p['t_detect'] for p in afd_phases(rec)] == [2.0, 7.0]
    rec.extra['safe_state'] = [{'t': 6.5, 'action': 'zero'}]
    (phase,) = afd_phases(rec)
    assert phase['t_detect'] == 2.0 and phase['decision'] == 'invalid'


def test_a_hold_while_the_operator_paused_the_mission_is_no_phase():
    """A hold without injection that starts in a pause (the supervisor's status) is no phase."""
    from dataclasses import replace

    from rov_bringup.run_report import afd_phases

    t = np.arange(0.0, 12.0, 1.0)
    cmd = np.zeros((len(t), 6))
    cmd[2:4, 0] = 1.0  # the operator's pause from 1.5 s to 3.5 s
    cmd[6:8, 0] = 1.0  # a detection at 6 s without an injection (an invalid phase)
    rec = replace(_record([0.0, 1.0], [[0.0, 0.0]] * 2), command=Series(t, cmd))
    assert [p['t_detect'] for p in afd_phases(rec)] == [2.0, 6.0]
    rec.extra['pauses'] = [(1.5, True), (3.5, False)]
    (phase,) = afd_phases(rec)
    assert phase['t_detect'] == 6.0 and phase['decision'] == 'invalid'
