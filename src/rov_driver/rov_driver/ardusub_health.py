"""
What the ArduSub driver reports of its steps, without ROS: /diagnostics content and the counts.

* `COUNTS`: the driver's counters (links, odometry, commands, RC overrides, restores).
* `Report`: one diagnostic status as data: level ('ok', 'warn', 'error'), message, key/values;
  the node copies it into its /diagnostics status.
* `autopilot_report(link, url, now)`: the session's health with its reason (no link, HEARTBEAT
  lost, parameters not confirmed, disarmed, waiting for the EKF origin), the parameters in
  flight and to restore, the counts. `command_report(link, now)`: the thrust command's watchdog
  (no command yet: WARN; stale: ERROR, neutral PWM) and the PWM sent.
* `HealthWatch`: the autopilot health's changes, for one log line per change into ERROR.
"""

from dataclasses import dataclass, field
from typing import Any

COUNTS = (
    'connects',
    'links lost',
    'odometry published',
    'odometry rejected',
    'bad MAVLink data',
    'rejected commands',
    'rc overrides sent',
    'heartbeats sent',
    'parameters restored',
)


@dataclass
class Report:
    """One diagnostic status: level 'ok' | 'warn' | 'error', message, ordered key/values."""

    level: str
    message: str
    values: list[tuple[str, Any]] = field(default_factory=list)


def autopilot_report(link: Any, url: str, now: float) -> Report:
    """Return the 'autopilot' status of an `ArduSubLink` at now (its monotonic clock, s)."""
    s, ledger = link.session, link.ledger
    level, reason = s.status(now)
    age = s.heartbeat_age(now)
    values: list[tuple[str, Any]] = [
        ('url', url),
        ('heartbeat age (s)', 'none' if age is None else age),
        ('armed', s.armed),
        ('custom mode', s.custom_mode),
        ('parameters set', s.params_applied),
        ('parameters not confirmed', s.params_failed or 'none'),
        ('parameters not answered', ledger.unread()),
        ('parameters not at their value', sorted(ledger.to_set())),
        ('parameters to restore', dict(ledger.original)),
    ]
    return Report(level, reason, values + list(link.counts.items()))


def command_report(link: Any, now: float) -> Report:
    """Return the 'commands' status of an `ArduSubLink`: its watchdog and the PWM sent."""
    watchdog = link.watchdog
    if watchdog.last_feed is None:
        level, text = 'warn', 'no thruster command yet: neutral'
    elif watchdog.expired(now):
        level, text = 'error', f'no valid thruster command for {watchdog.timeout_s:g} s: neutral'
    else:
        level, text = 'ok', 'commanding'
    return Report(
        level,
        text,
        [
            ('PWM sent', link.sent_pwm),
            ('rejected commands', link.counts['rejected commands']),
            ('clamped commands', link.pwm_map.clamped_commands),
            ('watchdog expirations', watchdog.expirations),
        ],
    )


class HealthWatch:
    """The last (level, reason) seen; `update` tells whether the level changed."""

    def __init__(self) -> None:
        self.health = ('', '')

    def update(self, health: tuple[str, str]) -> tuple[bool, bool]:
        """Return (the level changed, and it had one before: publish the change at once)."""
        changed = health[0] != self.health[0]
        had_one = bool(self.health[0])
        self.health = health
        return changed, changed and had_one
