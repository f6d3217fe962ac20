"""
Typed codecs of the Float64MultiArray layouts of rov_msgs_py.topics that carry structure.

One frozen dataclass per layout, with ``to_values()`` (the floats in layout order, what a
publisher sends) and ``from_values(seq)`` (what a subscriber reads; ValueError with a clear
reason for a wrong length or a non-finite value where the layout has no room for one). Flags are
bools here and 0.0 / 1.0 on the wire (a reader takes > 0.5 as true). Middleware-free: the
publishing and the reading node use the same class, and pure code (the supervisor, the
controller's lockstep schedule) uses it as its own type. The report reads the recorded rows of a
layout through the same class: `stamp_first` gives its Series rows (the stamp, then the other
fields in layout order), `column` the index of a field in them, `from_series_row` the message back.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import ClassVar, Iterable, Sequence

import numpy as np

from .topics import (
    ALLOCATION_LAYOUT,
    FDD_COMMAND_LAYOUT,
    ISOLATION_LAYOUT,
    LEGACY_RESIDUAL_LAYOUT,
    RESIDUAL_LAYOUT,
    RESIDUAL_RECORD_LAYOUT,
)

STAMP = 'stamp_s'


class CodecError(ValueError):
    """A Float64MultiArray that does not fit its layout."""


def _floats(name: str, values: Sequence, layout: tuple[str, ...]) -> list[float]:
    try:
        out = [float(v) for v in values]
    except (TypeError, ValueError) as exc:
        raise CodecError(f'{name}: values are not numbers ({exc})') from None
    if len(out) != len(layout):
        raise CodecError(
            f'{name}: {len(out)} values, expected {len(layout)} ({", ".join(layout)})'
        )
    return out


def _require_finite(name: str, values: list[float], layout: tuple[str, ...], fields) -> None:
    bad = [f'{layout[i]} = {values[i]}' for i in fields if not math.isfinite(values[i])]
    if bad:
        raise CodecError(f'{name}: non-finite {", ".join(bad)}')


def _flag(v: float) -> bool:
    return v > 0.5


class _Layout:
    """The recorded rows of a layout as the report reads them (a Series: the stamp first)."""

    LAYOUT: ClassVar[tuple[str, ...]]

    @classmethod
    def stamp_first(cls, rows: np.ndarray) -> np.ndarray:
        """Return rows (n, len(LAYOUT)) with the stamp column first, the others in order."""
        i = cls.LAYOUT.index(STAMP)
        if i == 0:
            return rows
        order = [i, *range(i), *range(i + 1, len(cls.LAYOUT))]
        return rows[:, order]

    @classmethod
    def column(cls, name: str) -> int:
        """Return the index of field `name` in a Series row's values (the stamp left out)."""
        return [f for f in cls.LAYOUT if f != STAMP].index(name)

    @classmethod
    def from_series_row(cls, t: float, values: Sequence):
        """Return the message of a Series row: time t (s) and its values."""
        v = list(values)
        v.insert(cls.LAYOUT.index(STAMP), t)
        return cls.from_values(v)  # type: ignore[attr-defined]


@dataclass(frozen=True)
class FddCommand(_Layout):
    """
    FDD_COMMAND_LAYOUT.

    The supervisor's command answering residual sample `stamp` (s): freeze the reference
    (hold), inject u_aux (11) from t0 (s) with amplitude a (N), frequency f (Hz) for duration
    Delta t (s), and the diag(W_hat) in force (4 values; empty until the supervisor's node adds
    the W_hat it publishes with, `with_w_hat`).
    """

    LAYOUT: ClassVar[tuple[str, ...]] = FDD_COMMAND_LAYOUT
    stamp: float
    hold: bool
    afd_active: bool
    t0: float
    amplitude: float
    frequency: float
    duration: float
    w_hat: tuple[float, ...] = ()

    def __init__(
        self,
        stamp: float,
        hold: bool,
        afd_active: bool,
        t0: float,
        amplitude: float,
        frequency: float,
        duration: float,
        w_hat: tuple[float, ...] = (),
    ) -> None:
        # the supervisor makes one per residual sample: filling the instance dict at once is
        # cheaper than the generated __init__'s object.__setattr__ per field; same signature, still
        # frozen
        self.__dict__.update(
            stamp=stamp,
            hold=hold,
            afd_active=afd_active,
            t0=t0,
            amplitude=amplitude,
            frequency=frequency,
            duration=duration,
            w_hat=w_hat,
        )

    def with_w_hat(self, w_hat: Iterable[float]) -> 'FddCommand':
        """Return this command carrying diag(W_hat) `w_hat` (4 values)."""
        return FddCommand(
            self.stamp,
            self.hold,
            self.afd_active,
            self.t0,
            self.amplitude,
            self.frequency,
            self.duration,
            tuple(float(w) for w in w_hat),
        )

    def to_values(self) -> list[float]:
        if len(self.w_hat) != 4:
            raise CodecError(f'FDD command: w_hat needs 4 values, got {list(self.w_hat)}')
        return [
            float(self.stamp),
            1.0 if self.hold else 0.0,
            1.0 if self.afd_active else 0.0,
            float(self.t0),
            float(self.amplitude),
            float(self.frequency),
            float(self.duration),
            *map(float, self.w_hat),
        ]

    @classmethod
    def from_values(cls, values: Sequence) -> 'FddCommand':
        v = _floats('FDD command', values, FDD_COMMAND_LAYOUT)
        _require_finite('FDD command', v, FDD_COMMAND_LAYOUT, range(len(v)))
        return cls(v[0], _flag(v[1]), _flag(v[2]), v[3], v[4], v[5], v[6], tuple(v[7:11]))


_NAN3 = (math.nan,) * 3
_NAN4 = (math.nan,) * 4


@dataclass(frozen=True)
class Residual(_Layout):
    """
    RESIDUAL_LAYOUT.

    xi_eq of (9), ||Xi xi_eq|| (N) and the threshold of (10) (N) at sample `stamp` (s). xi_eq,
    norm and threshold are NaN for a sample the detector could not evaluate (`valid` False);
    the stamp is always finite. The same sample's heading psi (rad), world-frame rates x2 and
    thrust u in force (N) follow (`with_sample`; NaN when not known: u without the detector's
    thrust input, all three in a LEGACY_RESIDUAL_LAYOUT message of 6 values, which
    `from_values` still reads).
    """

    LAYOUT: ClassVar[tuple[str, ...]] = RESIDUAL_LAYOUT
    xi_eq: tuple[float, float, float]
    norm: float
    threshold: float
    stamp: float
    psi: float = math.nan
    x2: tuple[float, float, float] = _NAN3
    u: tuple[float, float, float, float] = _NAN4

    def __init__(
        self,
        xi_eq: tuple[float, float, float],
        norm: float,
        threshold: float,
        stamp: float,
        psi: float = math.nan,
        x2: tuple[float, float, float] = _NAN3,
        u: tuple[float, float, float, float] = _NAN4,
    ) -> None:
        # one per sample on both ends: as FddCommand, the instance dict filled at once
        self.__dict__.update(
            xi_eq=xi_eq, norm=norm, threshold=threshold, stamp=stamp, psi=psi, x2=x2, u=u
        )

    @property
    def valid(self) -> bool:
        return (
            all(map(math.isfinite, self.xi_eq))
            and math.isfinite(self.norm)
            and math.isfinite(self.threshold)
        )

    def with_sample(self, psi: float, x2: Iterable[float], u: Iterable[float]) -> 'Residual':
        """Return this residual with its sample's heading (rad), rates x2 (3) and thrust u (4)."""
        x = [float(v) for v in x2]
        f = [float(v) for v in u]
        if len(x) != 3 or len(f) != 4:
            raise CodecError(f'residual: x2 needs 3 values and u 4, got {x}, {f}')
        return Residual(
            self.xi_eq,
            self.norm,
            self.threshold,
            self.stamp,
            float(psi),
            (x[0], x[1], x[2]),
            (f[0], f[1], f[2], f[3]),
        )

    def to_values(self) -> list[float]:
        return [
            float(self.xi_eq[0]),
            float(self.xi_eq[1]),
            float(self.xi_eq[2]),
            float(self.norm),
            float(self.threshold),
            float(self.psi),
            *map(float, self.x2),
            *map(float, self.u),
            float(self.stamp),
        ]

    @classmethod
    def from_values(cls, values: Sequence) -> 'Residual':
        if len(values) == len(LEGACY_RESIDUAL_LAYOUT):
            v = _floats('residual', values, LEGACY_RESIDUAL_LAYOUT)
            _require_finite('residual', v, LEGACY_RESIDUAL_LAYOUT, (5,))
            return cls((v[0], v[1], v[2]), v[3], v[4], v[5])
        v = _floats('residual', values, RESIDUAL_LAYOUT)
        _require_finite('residual', v, RESIDUAL_LAYOUT, (13,))
        return cls(
            (v[0], v[1], v[2]),
            v[3],
            v[4],
            v[13],
            v[5],
            (v[6], v[7], v[8]),
            (v[9], v[10], v[11], v[12]),
        )


@dataclass(frozen=True)
class Isolation(_Layout):
    """
    ISOLATION_LAYOUT.

    The isolator's result at `stamp` (s) for the AFD phase started at t0 (s): decision 'fault'
    | 'disturbance' (None when not valid), r of (15), the isolated thruster 1..4 (None: none),
    the identified diag(W_hat). A result flagged valid with a non-finite r or W_hat reads as
    not valid (it cannot decide); stamp and t0 must be finite (the phase is named by t0).
    """

    LAYOUT: ClassVar[tuple[str, ...]] = ISOLATION_LAYOUT
    stamp: float
    t0: float
    decision: str | None
    r: tuple[float, float, float]
    isolated_thruster: int | None
    w_hat: tuple[float, float, float, float]
    valid: bool

    def to_values(self) -> list[float]:
        return [
            float(self.stamp),
            float(self.t0),
            1.0 if self.decision == 'fault' else 0.0,
            *map(float, self.r),
            float(self.isolated_thruster or 0),
            *map(float, self.w_hat),
            1.0 if self.valid else 0.0,
        ]

    @classmethod
    def from_values(cls, values: Sequence) -> 'Isolation':
        v = _floats('isolation result', values, ISOLATION_LAYOUT)
        _require_finite('isolation result', v, ISOLATION_LAYOUT, (0, 1))
        valid = _flag(v[11]) and all(map(math.isfinite, v))
        thruster = int(round(v[6])) if valid and 1 <= round(v[6]) <= 4 else None
        decision = ('fault' if _flag(v[2]) else 'disturbance') if valid else None
        return cls(
            v[0], v[1], decision, (v[3], v[4], v[5]), thruster, (v[7], v[8], v[9], v[10]), valid
        )


@dataclass(frozen=True)
class ResidualRecordRow(_Layout):
    """
    RESIDUAL_RECORD_LAYOUT.

    One residual sample for the isolator with the AFD phase the supervisor commands for it
    (afd_active, t0 and Delta t in s, 0 outside a phase) and the diag(W_hat) in force. xi_eq is
    NaN for an invalid sample; the other values are finite.
    """

    LAYOUT: ClassVar[tuple[str, ...]] = RESIDUAL_RECORD_LAYOUT
    stamp: float
    xi_eq: tuple[float, float, float]
    afd_active: bool
    t0: float
    duration: float
    w_hat: tuple[float, float, float, float]

    def to_values(self) -> list[float]:
        return [
            float(self.stamp),
            *map(float, self.xi_eq),
            1.0 if self.afd_active else 0.0,
            float(self.t0),
            float(self.duration),
            *map(float, self.w_hat),
        ]

    @classmethod
    def from_values(cls, values: Sequence) -> 'ResidualRecordRow':
        v = _floats('residual record row', values, RESIDUAL_RECORD_LAYOUT)
        _require_finite(
            'residual record row', v, RESIDUAL_RECORD_LAYOUT, (0, 4, 5, 6, 7, 8, 9, 10)
        )
        return cls(v[0], (v[1], v[2], v[3]), _flag(v[4]), v[5], v[6], (v[7], v[8], v[9], v[10]))


@dataclass(frozen=True)
class Allocation(_Layout):
    """
    ALLOCATION_LAYOUT.

    The controller's allocation at step `stamp` (s): u_c (4) and u_aux (4) of (5) in N, the part
    of tau_c it could not attain (N, N, N m), and whether u_c + u_aux hit a thruster limit (the
    injection left the null space). The stamp is always finite.
    """

    LAYOUT: ClassVar[tuple[str, ...]] = ALLOCATION_LAYOUT
    u_c: tuple[float, float, float, float]
    u_aux: tuple[float, float, float, float]
    unattained: tuple[float, float, float]
    injection_saturated: bool
    stamp: float

    def to_values(self) -> list[float]:
        return [
            *map(float, self.u_c),
            *map(float, self.u_aux),
            *map(float, self.unattained),
            1.0 if self.injection_saturated else 0.0,
            float(self.stamp),
        ]

    @classmethod
    def from_values(cls, values: Sequence) -> 'Allocation':
        v = _floats('allocation', values, ALLOCATION_LAYOUT)
        _require_finite('allocation', v, ALLOCATION_LAYOUT, (12,))
        return cls(
            (v[0], v[1], v[2], v[3]),
            (v[4], v[5], v[6], v[7]),
            (v[8], v[9], v[10]),
            _flag(v[11]),
            v[12],
        )
