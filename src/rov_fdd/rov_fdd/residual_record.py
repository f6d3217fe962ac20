"""
The supervisor's residual record for the isolator (/rov/fdd/afd_record); no middleware.

One RESIDUAL_RECORD_LAYOUT row per residual sample, with the AFD phase the supervisor commands
for it and the W_hat in force (rov_msgs_py.codecs.ResidualRecordRow), sent after the commands
answering the sample (those are on the lockstep chain): the ring buffer of the last
`record_samples` rows at the detection (the identification record reaches back before it), then
rows in batches of RECORD_BATCH_ROWS, and every sample from RECORD_LIVE_S before the end of the
injection on (the isolator decides at its last sample, and the supervisor waits for that), until
nominal again (the rest goes out then). Nothing in the nominal phase.
"""

from typing import Sequence

from rov_fdd.supervisor import Phase, Supervisor
from rov_msgs_py.codecs import ResidualRecordRow
from rov_msgs_py.record_stream import RECORD_LIVE_S, RecordStream


class ResidualRecord(RecordStream):
    """The RecordStream of the supervisor's rows; `add_sample` once per residual sample."""

    def add_sample(self, sup: Supervisor, t: float, xi_eq: Sequence[float]) -> list[list]:
        """Add the row of residual sample t (s); return the row lists to publish now."""
        active = sup.phase is Phase.INJECTING
        x, y, psi = xi_eq
        w1, w2, w3, w4 = sup.w_hat.tolist()
        row = tuple(
            ResidualRecordRow(
                t,
                (x, y, psi),
                active,
                sup.current_t0 if active else 0.0,
                sup.injection_s if active else 0.0,
                (w1, w2, w3, w4),
            ).to_values()
        )
        live = sup.phase is not Phase.DETECTED and not (
            active and t < sup.current_t0 + sup.injection_s - RECORD_LIVE_S
        )
        return self.add(row, sup.phase is not Phase.NOMINAL, live)
