"""
The ArduSub driver's MAVLink side that is neither a rule nor ROS: opening a link, reading it.

* `open_link`: pymavlink's connection as system 255 (ArduSub's SYSID_MYGCS, README), opened in a
  thread of its own (a TCP connect may block); an EOF or a reset ends the link instead of being
  printed and retried by pymavlink.
* `receive`: the messages waiting on a link, read without blocking, each handed on; unreadable
  or malformed data counted and logged, never raised; a closed link returned as its reason.
* `Mav`: what the driver's steps send with (pymavlink's `MAVLink` object, or a test's recorder);
  `command_long`: a COMMAND_LONG with its seven parameters padded with 0.
* `ThrottledLog`: log lines through one emit function, repeats of a key at most once per period.
"""

import os
import queue
import time
from typing import Any, Callable, Protocol

os.environ.setdefault('MAVLINK20', '1')  # RC_CHANNELS_OVERRIDE ch9..18 need MAVLink 2
from pymavlink import mavutil  # noqa: E402,I100 (after MAVLINK20 is set)
from rov_driver.ardusub import GCS_SYSID  # noqa: E402

MAV = mavutil.mavlink
MAX_MESSAGES_PER_TICK = 2000
"""At most this many messages read per poll (400 Hz streams at --speedup 4 are 3200/s)."""


class Mav(Protocol):
    """The sending half of pymavlink's MAVLink object that the driver uses."""

    def heartbeat_send(self, *args: Any) -> Any: ...
    def command_long_send(self, *args: Any) -> Any: ...
    def param_request_read_send(self, *args: Any) -> Any: ...
    def param_set_send(self, *args: Any) -> Any: ...
    def manual_control_send(self, *args: Any) -> Any: ...
    def rc_channels_override_send(self, *args: Any) -> Any: ...


def command_long(mav: Mav, target: tuple[int, int], command: int, *params: float) -> None:
    """Send COMMAND_LONG `command` to (system, component) with params 1..7 (missing: 0)."""
    values = [float(p) for p in params] + [0.0] * (7 - len(params))
    mav.command_long_send(target[0], target[1], command, 0, *values)


class ThrottledLog:
    """
    `log(level, text, key='')`: emit(level, text); with a key, once per period_s (s) per key.

    level is 'info', 'warn' or 'error'; clock is a monotonic clock (s).
    """

    def __init__(
        self,
        emit: Callable[[str, str], None],
        period_s: float,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.emit = emit
        self.period_s = float(period_s)
        self.clock = clock
        self._last: dict[str, float] = {}

    def __call__(self, level: str, text: str, key: str = '') -> None:
        if key:
            now = self.clock()
            if now < self._last.get(key, -float('inf')) + self.period_s:
                return
            self._last[key] = now
        self.emit(level, text)


Log = Callable[..., None]
"""A `ThrottledLog` or anything called as log(level, text, key='')."""


def _connection_closed() -> None:
    raise ConnectionError('the autopilot closed the connection')


def open_link(url: str, component: int, out: 'queue.SimpleQueue') -> None:
    """Open the link (run in a thread); put the connection, or the error as one line, in out."""
    try:
        conn = mavutil.mavlink_connection(
            url,
            source_system=GCS_SYSID,
            source_component=component,
            autoreconnect=False,
            retries=0,
        )
    except Exception as exc:  # noqa: BLE001 -- any failure to open is reported, then retried
        out.put(f'{type(exc).__name__}: {exc}')
        return
    conn.handle_eof = _connection_closed
    conn.handle_disconnect = _connection_closed
    out.put(conn)


def receive(conn: Any, handle: Callable[[Any], None], counts: dict, log: Log) -> str | None:
    """
    Hand each waiting message of conn to handle(m); return why the link ended, or None.

    counts['bad MAVLink data'] counts what could not be read or handled (logged, skipped).
    """
    for _ in range(MAX_MESSAGES_PER_TICK):
        try:
            m = conn.recv_match(blocking=False)
        except (OSError, ConnectionError) as exc:
            return str(exc)
        except Exception as exc:  # noqa: BLE001 -- a malformed message must not end the node
            counts['bad MAVLink data'] += 1
            log('warn', f'unreadable MAVLink data ({type(exc).__name__}: {exc}); skipped', 'read')
            continue
        if m is None:
            return None
        try:
            handle(m)
        except (AttributeError, TypeError, ValueError) as exc:
            counts['bad MAVLink data'] += 1
            log('warn', f'malformed {m.get_type()} ignored ({exc})', 'malformed')
    return None
