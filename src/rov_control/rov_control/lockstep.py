"""
The controller's lockstep schedule, middleware-free.

Which odometry sample to compute when, and which supervisor command is in force for it.

In lockstep the graph runs one step per odometry sample: the controller computes u_k from odom_k
with the supervisor's command answering step k-L (L = `lag` >= 1), which arrives after the
controller published step k-L (the residual of step k-L needs its wrench). So:

* a sample re-published with the same stamp and state (the simulator repeats step 0 until it
  hears the controller) is not computed twice (`is_repeat`);
* stamp order (`check_stamp`, rov_msgs_py.stamp_order, both modes): only odometry newer than the
  newest taken is computed (a late, reordered or repeated sample is STALE: dropped); a stamp more
  than `resync_s` behind is a new time base (a restarted vehicle or simulator, RESYNC): the steps
  before it are not waited for and the queued commands of the old time base are dropped (the
  command in force stays, with its W_hat);
* FDD link (`link`, rov_control.fdd_link.FddLink): while the FDD chain is unavailable (no command
  for the link's timeout while steps are computed) no step waits for the supervisor;
* once a command has ever been received and `wait` is on, odom_k waits (without blocking) until a
  command answers t_{k-L}, i.e. has stamp >= t_{k-L}; a command arriving then releases it;
* a new sample arriving while one still waits means that the plant stepped without our answer
  (its own timeout ran out first): the waiting sample is dropped (`overruns`) and the new one is
  computed at once. A plant cannot tell which sample a thruster command answers, so the command of
  the old sample would step it once more, and every later command would answer the sample before
  the current one (the controller one step behind for good, each step an overrun);
* `timeout_s` of wall time without the answer releases the waiting step (`timeouts`, see `poll`);
* the command in force for a step is the newest received one answering a step <= t_{k-L}; newer
  ones stay queued, so which command a step applies does not depend on how far the FDD chain has
  run ahead, nor on the order in which the executor delivers odometry and commands.

Every call returns the steps to compute now, in order, each with the command in force for it
(`Ready`); the schedule counts a step as computed once it hands it out. Wall time is passed in.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Any, Generic, Protocol, Sequence, TypeVar

from rov_msgs_py.stamp_order import RESYNC, StampOrder

STAMP_EPS = 1e-6  # s; stamps are integer nanoseconds, this absorbs float round trips


class Stamped(Protocol):
    @property
    def stamp(self) -> float: ...


C = TypeVar('C', bound=Stamped)


@dataclass(frozen=True)
class Ready(Generic[C]):
    """
    A step to compute now.

    Its odometry stamp t (s), what the caller queued with it, and the command in force for it
    (None until the first command arrived).
    """

    t: float
    sample: Any
    command: C | None


class LockstepSchedule(Generic[C]):
    """
    See the module docstring.

    `lag` L >= 1 steps, `wait` for the supervisor, `timeout_s` > 0 wall s; `resync_s` > 0 s
    (stamp order; None: no stamp order, only `is_repeat`), `link`: an FddLink (or anything with
    `available`) or None (always available).
    """

    def __init__(
        self,
        lag: int,
        wait: bool,
        timeout_s: float,
        resync_s: float | None = None,
        link: Any = None,
    ) -> None:
        if isinstance(lag, bool) or not isinstance(lag, int) or lag < 1:
            raise ValueError(f'lockstep lag must be an integer >= 1 step, got {lag!r}')
        if not (
            isinstance(timeout_s, (int, float)) and math.isfinite(timeout_s) and timeout_s > 0.0
        ):
            raise ValueError(f'lockstep timeout must be a finite time > 0 s, got {timeout_s!r}')
        self.lag = lag
        self.order = StampOrder(resync_s) if resync_s is not None else None
        self.link = link
        self.wait = bool(wait)
        self.timeout_s = float(timeout_s)
        self.timeouts = 0  # waiting steps released by `poll`
        self.overruns = 0  # waiting steps released by the next sample
        self._recent_t: deque[float] = deque(
            maxlen=lag
        )  # t_{k-L} .. t_{k-1} of the last computed steps
        self._queue: deque[C] = deque()  # received commands not yet in force, oldest first
        self._in_force: C | None = None
        self._newest_stamp = -math.inf  # newest command stamp received
        self._pending: tuple[float, Any, float] | None = (
            None  # (t, sample, wall time it started waiting)
        )
        self._last: tuple[float, tuple, tuple] | None = (
            None  # (t, x1, x2) of the last sample, for is_repeat
        )

    # ------------------------------------------------------------------ state
    @property
    def in_force(self) -> C | None:
        """Return the command applied by the last step handed out."""
        return self._in_force

    @property
    def newest_stamp(self) -> float:
        """Stamp of the newest command received (-inf before the first)."""
        return self._newest_stamp

    @property
    def waiting(self) -> bool:
        return self._pending is not None

    @property
    def required_stamp(self) -> float | None:
        """t_{k-L}: the step whose answer the next step applies (None for the first L steps)."""
        return self._recent_t[0] if len(self._recent_t) == self.lag else None

    def _must_wait(self) -> bool:
        required = self.required_stamp
        return (
            self.wait
            and (self.link is None or self.link.available)
            and self._newest_stamp > -math.inf
            and required is not None
            and self._newest_stamp < required - STAMP_EPS
        )

    # ------------------------------------------------------------------ inputs
    def is_repeat(self, t: float, x1: Sequence[float], x2: Sequence[float]) -> bool:
        """Return True for the same sample (stamp and state) as the last; else remember it."""
        x1, x2 = tuple(map(float, x1)), tuple(map(float, x2))
        last = self._last
        if last is not None and abs(t - last[0]) <= STAMP_EPS and x1 == last[1] and x2 == last[2]:
            return True
        self._last = (t, x1, x2)
        return False

    def check_stamp(self, t: float) -> str:
        """
        Stamp order of odometry stamp t (s).

        NEW, STALE (drop the sample) or RESYNC (a new time base: taken, the schedule starts
        again, the command in force kept). Needs `resync_s`.
        """
        assert self.order is not None, 'check_stamp needs resync_s'
        order = self.order.check(t)
        if order == RESYNC:
            self._recent_t.clear()
            self._queue.clear()
            self._pending = None
            self._newest_stamp = -math.inf
            self._last = None
        return order

    @property
    def stale(self) -> int:
        """Odometry samples dropped by `check_stamp` as not newer than the newest."""
        return 0 if self.order is None else self.order.stale

    def skip(self) -> None:
        """
        Skip a sample without valid odometry.

        No step is computed for it and no residual will answer it, so the steps before it
        are not waited for either.
        """
        self._recent_t.clear()

    def on_odometry(self, t: float, sample: Any, now: float) -> list[Ready[C]]:
        """Take a new valid sample at stamp t (s); `now`: wall time (s)."""
        if self._pending is not None:
            self.overruns += 1
            self._pending = None
            return [self._hand_out(t, sample)]
        if self._must_wait():
            self._pending = (t, sample, now)
            return []
        return [self._hand_out(t, sample)]

    def on_command(self, command: C) -> list[Ready[C]]:
        """Take a received (valid) command; release the waiting step if it answers it."""
        self._queue.append(command)
        self._newest_stamp = max(self._newest_stamp, command.stamp)
        if self._pending is not None and not self._must_wait():
            return [self._release()]
        return []

    def poll(self, now: float) -> list[Ready[C]]:
        """
        Wall-clock watchdog (sim time stands still while a step waits).

        Releases the waiting step once it has waited `timeout_s`; it then applies the last
        command.
        """
        if self._pending is not None and now - self._pending[2] >= self.timeout_s:
            self.timeouts += 1
            return [self._release()]
        return []

    # ------------------------------------------------------------------ steps
    def _release(self) -> Ready[C]:
        assert self._pending is not None
        t, sample, _ = self._pending
        self._pending = None
        return self._hand_out(t, sample)

    def _hand_out(self, t: float, sample: Any) -> Ready[C]:
        required = self.required_stamp
        limit = math.inf if required is None else required + STAMP_EPS
        queue = self._queue
        while queue and (queue[0].stamp <= limit or self._in_force is None):
            self._in_force = queue.popleft()
        self._recent_t.append(t)
        return Ready(t, sample, self._in_force)
