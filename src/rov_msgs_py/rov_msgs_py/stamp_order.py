"""
Stamp order of a sample stream, with resynchronisation (pure; no middleware).

Every node that consumes a stamped stream keeps only samples newer than the newest it has taken
(a late, reordered or repeated sample is stale). A stamp far behind the newest, by more than
`resync_s`, is not a late sample but a new time base: a vehicle or simulator restarted, or a
stream from a different clock; the stream is then taken from that sample on (`RESYNC`) instead
of being rejected until its stamps catch up with the old ones, which may be never.
"""

from __future__ import annotations

import math

NEW = 'new'
STALE = 'stale'
RESYNC = 'resync'


class StampOrder:
    """
    Order of stamps: new, stale or a resynchronization.

    `check(t)`: NEW (t after the newest, taken), STALE (t not after it, within resync_s: drop)
    or RESYNC (t more than resync_s behind, or not finite before: taken as the new newest).
    """

    def __init__(self, resync_s: float, eps_s: float = 1e-6) -> None:
        if not (math.isfinite(resync_s) and resync_s > 0.0):
            raise ValueError(f'StampOrder: resync_s must be > 0 s, got {resync_s!r}')
        self.resync_s = float(resync_s)
        self.eps_s = float(eps_s)
        self.newest = -math.inf
        self.stale = 0
        self.resyncs = 0

    def check(self, t: float) -> str:
        if t > self.newest + self.eps_s:
            self.newest = t
            return NEW
        if self.newest - t > self.resync_s:
            self.newest = t
            self.resyncs += 1
            return RESYNC
        self.stale += 1
        return STALE

    def reset(self) -> None:
        self.newest = -math.inf
