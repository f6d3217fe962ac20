"""rov_msgs_py.codecs: one typed codec per Float64MultiArray layout (middleware-free)."""

import math

import pytest
from rov_msgs_py.codecs import CodecError, FddCommand, Isolation, Residual, ResidualRecordRow
from rov_msgs_py.topics import (
    FDD_COMMAND_LAYOUT,
    ISOLATION_LAYOUT,
    LEGACY_RESIDUAL_LAYOUT,
    RESIDUAL_LAYOUT,
    RESIDUAL_RECORD_LAYOUT,
)

COMMAND = FddCommand(12.5, True, True, 10.0, 500.0, 0.5, 10.0, (1.0, 0.4, 1.0, 1.0))
RESIDUAL = Residual((0.1, -0.2, 0.003), 310.0, 300.5, 7.005)
ISOLATION = Isolation(20.0, 10.0, 'fault', (1e-4, 2e-3, 3e-5), 2, (1.0, 0.4, 1.0, 1.0), True)
ROW = ResidualRecordRow(11.0, (0.1, 0.2, 0.3), True, 10.0, 10.0, (1.0, 1.0, 0.7, 1.0))


@pytest.mark.parametrize(
    'obj, layout',
    [
        (COMMAND, FDD_COMMAND_LAYOUT),
        (RESIDUAL, RESIDUAL_LAYOUT),
        (ISOLATION, ISOLATION_LAYOUT),
        (ROW, RESIDUAL_RECORD_LAYOUT),
    ],
)
def test_values_round_trip_in_layout_order(obj, layout):
    values = obj.to_values()
    assert len(values) == len(layout) and all(type(v) is float for v in values)
    assert type(obj).from_values(values) == obj


def test_flags_are_bools_and_travel_as_0_or_1():
    values = COMMAND.to_values()
    assert values[FDD_COMMAND_LAYOUT.index('hold')] == 1.0
    off = FddCommand.from_values([3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    assert off.hold is False and off.afd_active is False and off.w_hat == (1.0, 1.0, 1.0, 1.0)


def test_the_supervisor_command_gets_its_w_hat_in_one_place():
    bare = FddCommand(1.0, False, False, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(CodecError, match='w_hat needs 4 values'):
        bare.to_values()
    assert bare.with_w_hat([1, 0.5, 1, 1]).to_values()[7:] == [1.0, 0.5, 1.0, 1.0]


@pytest.mark.parametrize(
    'cls, n', [(FddCommand, 11), (Residual, 14), (Isolation, 12), (ResidualRecordRow, 11)]
)
def test_a_wrong_length_is_a_clear_error(cls, n):
    with pytest.raises(CodecError, match=f'{n - 1} values, expected {n}'):
        cls.from_values([0.0] * (n - 1))


def test_non_finite_values_are_refused_where_the_layout_has_no_room_for_them():
    values = COMMAND.to_values()
    values[FDD_COMMAND_LAYOUT.index('afd_t0_s')] = math.nan
    with pytest.raises(CodecError, match='non-finite afd_t0_s = nan'):
        FddCommand.from_values(values)
    with pytest.raises(CodecError, match='non-finite stamp_s'):
        Residual.from_values([0.0, 0.0, 0.0, 1.0, 1.0, math.inf])
    with pytest.raises(CodecError, match='non-finite stamp_s'):
        Residual.from_values([0.0] * 13 + [math.nan])
    with pytest.raises(CodecError, match='non-finite afd_t0_s'):
        Isolation.from_values([1.0, math.nan] + [0.0] * 10)
    with pytest.raises(CodecError, match='not numbers'):
        Residual.from_values(['a'] * 6)


def test_an_invalid_residual_sample_reads_as_not_valid():
    res = Residual.from_values([math.nan, math.nan, math.nan, math.nan, math.nan, 3.0])
    assert res.stamp == 3.0 and not res.valid
    assert RESIDUAL.valid


def test_an_isolation_result_flagged_valid_with_nan_cannot_decide():
    values = ISOLATION.to_values()
    values[ISOLATION_LAYOUT.index('r2')] = math.nan
    iso = Isolation.from_values(values)
    assert not iso.valid and iso.decision is None and iso.isolated_thruster is None
    disturbance = Isolation(20.0, 10.0, 'disturbance', (0.0, 0.0, 0.0), None, (1.0,) * 4, True)
    assert Isolation.from_values(disturbance.to_values()) == disturbance


def test_the_residual_carries_its_samples_heading_rates_and_thrust_before_the_stamp():
    res = RESIDUAL.with_sample(0.5, (1.0, -1.0, 0.1), (100.0, -200.0, 300.0, -400.0))
    values = res.to_values()
    assert values[RESIDUAL_LAYOUT.index('psi')] == 0.5 and values[-1] == res.stamp
    assert values[RESIDUAL_LAYOUT.index('u3')] == 300.0 and res.valid
    back = Residual.from_values(values)
    assert back == res and back.x2 == (1.0, -1.0, 0.1) and back.u[3] == -400.0
    with pytest.raises(CodecError, match='u 4'):
        RESIDUAL.with_sample(0.5, (1.0, -1.0, 0.1), (1.0, 2.0))


def test_a_residual_of_the_six_legacy_values_still_reads_its_sample_unknown():
    old = Residual.from_values([0.1, -0.2, 0.003, 310.0, 300.5, 7.005])
    assert (old.xi_eq, old.norm, old.threshold, old.stamp) == (
        (0.1, -0.2, 0.003),
        310.0,
        300.5,
        7.005,
    )
    assert math.isnan(old.psi) and all(map(math.isnan, (*old.x2, *old.u))) and old.valid
    assert len(LEGACY_RESIDUAL_LAYOUT) == 6 and LEGACY_RESIDUAL_LAYOUT[:5] == RESIDUAL_LAYOUT[:5]
