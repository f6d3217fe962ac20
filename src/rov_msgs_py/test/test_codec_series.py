"""The codecs' report side: Series rows (stamp first), field columns, and the allocation."""

import math

import numpy as np
import pytest
from rov_msgs_py.codecs import Allocation, CodecError, FddCommand, Isolation, Residual
from rov_msgs_py.topics import ALLOCATION_LAYOUT, ISOLATION_LAYOUT, RESIDUAL_LAYOUT


def test_residual_rows_put_the_stamp_first():
    rows = np.array([Residual((1.0, 2.0, 3.0), 4.0, 5.0, 0.25).to_values()])
    got = Residual.stamp_first(rows)
    assert got[:, :6].tolist() == [[0.25, 1.0, 2.0, 3.0, 4.0, 5.0]]
    assert got.shape == (1, len(RESIDUAL_LAYOUT)) and np.all(np.isnan(got[0, 6:]))
    assert Residual.column('norm_Xi_xi_eq') == 3 and Residual.column('threshold') == 4


def test_a_series_row_reads_back_as_the_message():
    iso = Isolation(2.0, 1.5, 'fault', (1e-3, 2e-3, 3e-3), 3, (1.0, 1.0, 0.7, 1.0), True)
    row = Isolation.stamp_first(np.array([iso.to_values()]))[0]
    assert Isolation.from_series_row(row[0], row[1:]) == iso
    assert row[1 + Isolation.column('afd_t0_s')] == 1.5
    assert len(row) == len(ISOLATION_LAYOUT)


def test_command_columns_follow_its_layout():
    assert FddCommand.column('hold') == 0 and FddCommand.column('afd_t0_s') == 2
    assert FddCommand.column('w1') == 6


def test_allocation_round_trip():
    a = Allocation((1.0, -2.0, 3.0, -4.0), (0.5, 0.0, -0.5, 0.0), (0.0, 0.1, 0.0), True, 7.0)
    values = a.to_values()
    assert len(values) == len(ALLOCATION_LAYOUT) and values[-1] == 7.0 and values[11] == 1.0
    assert Allocation.from_values(values) == a
    assert Allocation.stamp_first(np.array([values]))[0, 0] == 7.0


def test_allocation_refuses_a_wrong_length_or_a_non_finite_stamp():
    with pytest.raises(CodecError, match='13'):
        Allocation.from_values([0.0] * 12)
    with pytest.raises(CodecError, match='stamp_s'):
        Allocation.from_values([0.0] * 12 + [math.nan])


def test_residual_layout_is_the_codecs():
    assert Residual.LAYOUT == RESIDUAL_LAYOUT
