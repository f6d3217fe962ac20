"""
The recorder's bookkeeping and decoding, without middleware.

`RunLog` keeps what the recorder node (rov_bringup.recorder) takes during a run: the CDR bytes of
the report topics (REPORT_TOPICS, with `sim_time` at arrival for ARRIVAL_STAMPED_TOPICS), the run's
time (the newest stamp of /clock, /rov/odom or /rov/sim/truth, from the first one on), the
samples per topic, the supervisor's phase log and pauses from its statuses, the controller's
safe-state decisions; `record()` decodes the kept samples in bulk (rov_msgs_py.cdr_columns, each
array through its codec's layout) into a `run_report.RunRecord`. The decoders for what
cdr_columns does not read in place are the node's (`Decoders`).
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple, Sequence

import numpy as np
from rov_control import safe_state
from rov_msgs_py import cdr_columns, topics
from rov_msgs_py.codecs import FddCommand, Isolation, Residual
from rov_msgs_py.orientation import body_to_world_rates

from .run_report import RunRecord, Series

REPORT_TOPICS = (
    topics.ODOM,
    topics.REFERENCE,
    topics.THRUSTER_CMD,
    topics.RESIDUAL,
    topics.FDD_COMMAND,
    topics.ISOLATION,
    topics.SIM_TRUTH,
    topics.FAULT_EVENTS,
)
"""The topics whose samples `RunLog.record()` decodes into the RunRecord (W_hat: the one in
force with each FDD command, stamped by the step it answers; /rov/fdd/w_hat carries no stamp)."""

ARRIVAL_STAMPED_TOPICS = (topics.THRUSTER_CMD,)
"""Report topics without a stamp of their own: their rows take `sim_time` at arrival."""

EPOCH_S = 1e6
"""A first stamp beyond this (s) is wall time (a vehicle), counted from itself; else sim time."""

class Decoders(NamedTuple):
    """Per-message decoders (CDR bytes -> message) of the arrays, odometry and poses."""

    array: Callable[[bytes], object]
    odometry: Callable[[bytes], object]
    pose: Callable[[bytes], object]


class RunLog:
    """The recorder's record of a run; see the module docstring."""

    def __init__(self, decoders: Decoders) -> None:
        self.decoders = decoders
        self.received: dict[str, list[bytes]] = {t: [] for t in REPORT_TOPICS}
        """The CDR bytes of each report topic's samples, in arrival order."""
        self.arrival_time: dict[str, list[float]] = {t: [] for t in ARRIVAL_STAMPED_TOPICS}
        """`sim_time` when each sample of these topics came."""
        self.sim_time = 0.0
        self.sim_time_ns = 0  # int(sim_time * 1e9): the MCAP log time of what comes now
        self.time_origin: float | None = None  # first stamp: 0 in simulation, wall on a vehicle
        self.first_sample_wall: float | None = None  # wall clock of the first sample
        self.samples = 0  # messages received (all topics)
        self.counts: dict[str, int] = {}  # messages received per topic
        self.status_log: list[str] = []
        # the controller's safe-state decisions (rov_control.safe_state), by (t, action): each
        # comes at once and again every diagnostics period
        self._safe_state: dict[tuple[str, str], dict[str, str]] = {}
        self._last_status = ''
        # (stamp s, paused) at each change of the supervisor's `paused` (an operator's pause)
        self._pauses: list[tuple[float, bool]] = []
        # the sequential test's peak statistic (N s; statuses carry it with sequential.test cusum)
        self._sequential_peak: float | None = None
        # phase number -> its detection time (stamp s), from statuses with sequential.test cusum
        self._phase_detects: dict[str, float] = {}
        self._truth_stamp = cdr_columns.Float64MultiArrayLastValue(
            len(topics.TRUTH_LAYOUT), decoders.array
        )

    @property
    def elapsed(self) -> float:
        """Time since the first stamp seen (simulated or wall), s."""
        return 0.0 if self.time_origin is None else self.sim_time - self.time_origin

    def advance(self, t: float, wall: float, origin: str = 'first') -> None:
        """
        Take a stamp t (s) of the run's time, at wall clock `wall` (s).

        origin: 'first' (the first stamp is the origin: 0 in simulation, wall on a vehicle),
        'this' (this stamp exactly: a driver's first odometry on its autopilot's /clock, the
        mission's start) or 'none' (a /clock tick before that odometry: no origin).
        """
        if self.time_origin is None and origin != 'none':
            self.time_origin = t if origin == 'this' or t >= EPOCH_S else 0.0
            self.first_sample_wall = wall
        if t > self.sim_time:
            self.sim_time = t
            self.sim_time_ns = int(t * 1e9)

    def on_truth(self, data: bytes, wall: float) -> None:
        """Take the stamp of a /rov/sim/truth sample (its CDR bytes)."""
        t = self._truth_stamp(data)
        if t is not None:
            self.advance(t, wall)

    def last_command_stamp(self) -> float:
        """Return the stamp of the newest FDD command received, s (-inf before the first)."""
        kept = self.received[topics.FDD_COMMAND]
        if not kept:
            return -math.inf
        data = self.decoders.array(kept[-1]).data  # type: ignore[attr-defined]
        return float(data[0]) if len(data) else -math.inf

    # ------------------------------------------------------------------ statuses
    def on_safe_state(self, name: str, error: bool, values: dict[str, str]) -> None:
        """Keep a controller's safe-state decision (its ERROR 'safe state' status)."""
        if name == safe_state.STATUS_NAME and error:
            key = (values.get('t (s)', ''), values.get('action', ''))
            self._safe_state.setdefault(key, values)

    def safe_state_decisions(self) -> list[dict]:
        """Return the safe-state decisions received, in time order, on the recorder's time."""
        out = []
        for values in self._safe_state.values():
            try:
                out.append(safe_state.from_status_values(values, self.time_origin or 0.0))
            except (KeyError, ValueError):
                continue
        return sorted(out, key=lambda d: d['t'])

    def on_supervisor_status(self, stamp: float, message: str, values: dict[str, str]) -> str:
        """Take a supervisor status at stamp (s); return its phase-log line ('' for none)."""
        paused = values.get('paused') == 'True'
        if paused != (bool(self._pauses) and self._pauses[-1][1]):
            self._pauses.append((stamp, paused))
        if 'sequential_peak_ns' in values:  # a running peak: the largest one received is the last
            peak = float(values['sequential_peak_ns'])
            self._sequential_peak = max(peak, self._sequential_peak or 0.0)
        if 'phase_t_detect' in values and 'afd_phases' in values:
            self._phase_detects.setdefault(values['afd_phases'], float(values['phase_t_detect']))
        phase = values.get('phase', message)
        if phase == self._last_status:
            return ''
        previous, self._last_status = self._last_status, phase
        line = f't = {self.elapsed:7.2f} s  FDD phase {previous or "-"} -> {phase}'
        if previous == 'deciding':
            # the status says isolated_thruster 'none' when none was isolated
            isolated = values.get('isolated_thruster')
            line += (
                f'  decision {values.get("decision")}, r = [{values.get("r1")}, '
                f'{values.get("r2")}, {values.get("r3")}]'
                + (f', thruster {isolated}' if isolated in ('1', '2', '3', '4') else '')
                + f', W_hat = [{values.get("w_hat")}]'
            )
        self.status_log.append(line)
        return line

    # ------------------------------------------------------------------ the record
    def _arrays(self, topic: str, width: int) -> np.ndarray:
        """Return the data of the samples of `topic` that have `width` values (others left out)."""
        return cdr_columns.float64_multiarray_select(
            self.received[topic], self.decoders.array, width
        )[0]

    def _series(self, rows: np.ndarray, width: int, shift_columns: Sequence[int] = ()) -> Series:
        """Series.from_rows of rows (n, 1 + width), time first, counted from the first stamp."""
        t0 = self.time_origin or 0.0
        out = (
            Series(rows[:, 0].copy(), rows[:, 1:].copy())
            if len(rows)
            else Series.from_rows([], width)
        )
        out.t -= t0
        for c in shift_columns:
            out.v[:, c] -= t0
        return out

    def _decoded(self, topic: str, codec, shift: Sequence[str] = ()) -> Series:
        """Series of the samples of `topic`, read through its codec's layout."""
        rows = codec.stamp_first(self._arrays(topic, len(codec.LAYOUT)))
        shift_columns = tuple(codec.column(name) for name in shift)
        return self._series(rows, len(codec.LAYOUT) - 1, shift_columns)

    def record(self, scenario: str, wall_time_s: float, c3: float, mass_diag) -> RunRecord:
        """Return the recorded arrays, with times counted from the first stamp (see `elapsed`)."""
        truth = self._arrays(topics.SIM_TRUTH, len(topics.TRUTH_LAYOUT))
        truth = np.concatenate([truth[:, -1:], truth[:, :-1]], axis=1)  # the stamp first
        thrust = cdr_columns.float64_multiarray_data(
            self.received[topics.THRUSTER_CMD], self.decoders.array
        )
        arrival = np.array(self.arrival_time[topics.THRUSTER_CMD], dtype=np.float64)
        command = self._decoded(topics.FDD_COMMAND, FddCommand, shift=('afd_t0_s',))
        w = FddCommand.column('w1')
        events = topics.FAULT_EVENTS_LAYOUT
        t0 = self.time_origin or 0.0
        return RunRecord(
            scenario=scenario,
            wall_time_s=wall_time_s,
            odom=self._series(self._odometry_rows(), 6),
            reference=self._series(
                cdr_columns.pose_stamped_columns(
                    self.received[topics.REFERENCE], self.decoders.pose
                ),
                3,
            ),
            thrust=self._series(np.column_stack([arrival, thrust]), 4),
            residual=self._decoded(topics.RESIDUAL, Residual),
            command=command,
            isolation=self._decoded(topics.ISOLATION, Isolation, shift=('afd_t0_s',)),
            w_hat=Series(command.t.copy(), command.v[:, w:w + 4].copy()),
            truth=self._series(truth, len(topics.TRUTH_LAYOUT) - 1) if len(truth) else None,
            injections=self._series(
                self._arrays(topics.FAULT_EVENTS, len(events)), len(events) - 1
            ),
            c3=c3,
            mass_matrix_diag=tuple(mass_diag),
            extra={
                'safe_state': self.safe_state_decisions(),
                'pauses': [(t - t0, paused) for t, paused in self._pauses],
                'sequential_peak_ns': self._sequential_peak,
                'phase_detects': sorted(t - t0 for t in self._phase_detects.values()),
            },
        )

    def _odometry_rows(self) -> np.ndarray:
        """
        Return the (n, 7) rows t, x1, x2 of convert.odometry_to_state per odometry sample.

        The same floats: its body_to_world_rates per element, as np.cos/np.sin need not round
        like math's.
        """
        t, x, y, psi, vx, vy, r = cdr_columns.odometry_columns(
            self.received[topics.ODOM], self.decoders.odometry
        ).T
        rates = np.array(
            list(map(body_to_world_rates, psi.tolist(), vx.tolist(), vy.tolist())),
            dtype=np.float64,
        ).reshape(len(psi), 2)
        return np.column_stack([t, x, y, psi, rates, r])
