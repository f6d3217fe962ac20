"""
The autopilot parameters the ArduSub driver changes, each change confirmed by its PARAM_VALUE.

No middleware, no pymavlink (names and numbers in, the PARAM_* requests to send out), after
../shared/ardusub/README.md (ArduSub answers PARAM_REQUEST_READ and PARAM_SET with PARAM_VALUE):

* `ParamLedger`: the parameters the driver sets (the RC passthrough, RC_OVERRIDE_TIME), their
  values before it did, what is still to read, to set or to restore.
* `Retries`: one request per name, sent again every `retry_s` until answered, at most `attempts`
  times; then the name is given up (`exhausted`).
* `ParamBook`: the ledger and its retries on one link. `due(now)` gives the reads and sets to
  send; a parameter the autopilot did not answer or confirm within its attempts is `failure` (the
  driver then neither sets the mode nor arms, and keeps neutral PWM) until the next link.
* `Confirmations`: other PARAM_SETs (SITL's fault parameters, the restores on exit), each sent
  again until its PARAM_VALUE echo or its attempts are spent (`failed`).
"""

from dataclasses import dataclass, field
import math

from rov_driver.sitl_events import ParamSet

MAV_PARAM_TYPE_REAL32 = 9
"""MAVLink common.xml MAV_PARAM_TYPE_REAL32: the type of a parameter not read yet."""


def same_value(a: float, b: float) -> bool:
    """Return whether a PARAM_VALUE (float32 on the wire) carries the value b."""
    return abs(float(a) - float(b)) <= 1e-4 * max(1.0, abs(float(b)))


@dataclass
class ParamLedger:
    """
    The autopilot parameters the driver sets, and their values before it did.

    `targets`: name -> value the driver wants; `fallbacks`: name -> value to restore when the
    parameter already held the target when first read (a driver before this one did not restore
    it). `original` is kept across reconnects (an autopilot that rebooted kept what was saved).
    """

    targets: dict[str, float]
    fallbacks: dict[str, float] = field(default_factory=dict)
    original: dict[str, float] = field(default_factory=dict)
    current: dict[str, float] = field(default_factory=dict)
    types: dict[str, int] = field(default_factory=dict)

    def reset_session(self) -> None:
        """Forget the current values: a new link."""
        self.current.clear()

    def observe(self, name: str, value: float, param_type: int) -> str | None:
        """Record a PARAM_VALUE; return a warning if the first value read is the target."""
        if name not in self.targets:
            return None
        self.current[name] = float(value)
        self.types[name] = int(param_type)
        if name in self.original:
            return None
        if same_value(value, self.targets[name]) and name in self.fallbacks:
            self.original[name] = self.fallbacks[name]
            return (
                f'{name} already {value:g} (a driver before did not restore it): '
                f'{self.fallbacks[name]:g} will be restored on exit'
            )
        self.original[name] = float(value)
        return None

    def unread(self) -> list[str]:
        return [n for n in self.targets if n not in self.current]

    def to_set(self) -> dict[str, float]:
        """Parameters read and not at their target yet."""
        return {
            n: v
            for n, v in self.targets.items()
            if n in self.current and not same_value(self.current[n], v)
        }

    def applied(self) -> bool:
        return all(
            n in self.current and same_value(self.current[n], v) for n, v in self.targets.items()
        )

    def to_restore(self) -> dict[str, float]:
        """Parameters whose last known value is not their original one."""
        return {
            n: v
            for n, v in self.original.items()
            if not same_value(self.current.get(n, math.nan), v)
        }

    def param(self, name: str, value: float) -> ParamSet:
        """Return the PARAM_SET of name = value, in the type the autopilot gave it."""
        return ParamSet(name, float(value), self.types.get(name, MAV_PARAM_TYPE_REAL32))


class Retries:
    """Requests by name, each sent at most `attempts` times `retry_s` (s) apart until answered."""

    def __init__(self, attempts: int, retry_s: float) -> None:
        if int(attempts) < 1 or not (math.isfinite(retry_s) and retry_s > 0.0):
            raise ValueError(
                f'param retries: expected attempts >= 1 and retry_s > 0 s, got {attempts!r} and '
                f'{retry_s!r}'
            )
        self.attempts = int(attempts)
        self.retry_s = float(retry_s)
        self.sent: dict[str, int] = {}
        self._next: dict[str, float] = {}

    def reset(self) -> None:
        self.sent.clear()
        self._next.clear()

    def forget(self, name: str) -> None:
        """Forget name: it was answered, a later request starts with all its attempts."""
        self.sent.pop(name, None)
        self._next.pop(name, None)

    def due(self, name: str, now: float) -> bool:
        """Return True when name's request is to be sent now, and count it."""
        count = self.sent.get(name, 0)
        if count >= self.attempts or now < self._next.get(name, -math.inf):
            return False
        self.sent[name] = count + 1
        self._next[name] = now + self.retry_s
        return True

    def exhausted(self, name: str, now: float) -> bool:
        """Return whether every attempt was sent and the last one's retry_s went unanswered."""
        return self.sent.get(name, 0) >= self.attempts and now >= self._next[name]


class ParamBook:
    """The `ParamLedger` on one link: reads and sets retried, each confirmed, or a `failure`."""

    def __init__(self, ledger: ParamLedger, attempts: int, retry_s: float) -> None:
        self.ledger = ledger
        self._reads = Retries(attempts, retry_s)
        self._sets = Retries(attempts, retry_s)
        self.failure = ''

    def start_link(self) -> None:
        """Start a new link: every parameter is read again, with all its attempts."""
        self.ledger.reset_session()
        self._reads.reset()
        self._sets.reset()
        self.failure = ''

    def due(self, now: float) -> tuple[list[str], list[ParamSet]]:
        """Return (names to read, PARAM_SETs to send) now; nothing once a parameter failed."""
        self._check(now)
        if self.failure:
            return [], []
        reads = [n for n in self.ledger.unread() if self._reads.due(n, now)]
        sets = [
            self.ledger.param(n, v)
            for n, v in self.ledger.to_set().items()
            if self._sets.due(n, now)
        ]
        return reads, sets

    def _check(self, now: float) -> None:
        if self.failure:
            return
        n = self._reads.attempts
        for name in self.ledger.unread():
            if self._reads.exhausted(name, now):
                self.failure = f'no PARAM_VALUE for {name} after {n} PARAM_REQUEST_READs'
                return
        for name, value in self.ledger.to_set().items():
            if self._sets.exhausted(name, now):
                self.failure = (
                    f'{name} = {value:g} not confirmed after {n} PARAM_SETs (the autopilot says '
                    f'{self.ledger.current[name]:g})'
                )
                return

    def observe(self, name: str, value: float, param_type: int) -> str | None:
        """Record a PARAM_VALUE; return the ledger's warning, if any."""
        warning = self.ledger.observe(name, value, param_type)
        target = self.ledger.targets.get(name)
        if target is not None and same_value(value, target):
            self._sets.forget(name)  # confirmed: a later change gets all its attempts again
        return warning

    def applied(self) -> bool:
        return self.ledger.applied()


class Confirmations:
    """PARAM_SETs each sent until its PARAM_VALUE echo, at most `attempts` times."""

    def __init__(self, attempts: int, retry_s: float) -> None:
        self._retries = Retries(attempts, retry_s)
        self.pending: dict[str, ParamSet] = {}
        self.confirmed: list[str] = []

    def request(self, p: ParamSet) -> None:
        """Set p.name = p.value (a later request for the same name replaces it)."""
        self.pending[p.name] = p
        self._retries.forget(p.name)

    def due(self, now: float) -> list[ParamSet]:
        """Return the PARAM_SETs to send now, in the order they were requested."""
        return [p for n, p in self.pending.items() if self._retries.due(n, now)]

    def observe(self, name: str, value: float) -> bool:
        """Record a PARAM_VALUE; return True when it confirms a pending PARAM_SET."""
        p = self.pending.get(name)
        if p is None or not same_value(value, p.value):
            return False
        del self.pending[name]
        self._retries.forget(name)
        self.confirmed.append(name)
        return True

    def failed(self, now: float) -> list[ParamSet]:
        """Return (and stop trying) the PARAM_SETs whose every attempt went unconfirmed."""
        out = [p for n, p in self.pending.items() if self._retries.exhausted(n, now)]
        for p in out:
            del self.pending[p.name]
        return out
