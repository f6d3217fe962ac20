"""
ROS domain ids claimed on this host, so that concurrent graphs and tests do not see each other.

A process claims a domain id with an exclusive flock on a file per id (in the temporary folder),
held until it releases it or ends. The ids a process holds are listed in the environment
variable ROV_CLAIMED_DOMAINS, which its child processes inherit: a run_graph started by a test
on the test's id is the test's own run, not a second claimant. run_graph refuses a domain id that
another process holds (a test's, or another run_graph's on the same host), with the reason.
"""

import fcntl
import itertools
import os
from pathlib import Path
import random
import tempfile
from typing import IO

IDS = range(1, 230)
"""The ids next_domain_id hands out (0 is left to the user, 230..232 to other tools)."""
CLAIMS = Path(tempfile.gettempdir()) / 'rov_aftc-ros-domain-ids'
"""The folder of the claim files, one per id."""
ENV = 'ROV_CLAIMED_DOMAINS'
"""Environment variable: the ids this process (or its parent) holds, comma-separated."""

_held: dict[int, IO[str]] = {}  # domain id -> its open, flock'ed claim file
# spread concurrent processes over the range
_DOMAINS = itertools.cycle(IDS)
for _ in range(random.Random(os.getpid()).randrange(len(IDS))):
    next(_DOMAINS)


def _listed() -> set[int]:
    return {int(x) for x in os.environ.get(ENV, '').split(',') if x.strip().isdigit()}


def _set_listed(ids: set[int]) -> None:
    os.environ[ENV] = ','.join(str(i) for i in sorted(ids))


def claim(domain: int) -> bool:
    """Claim `domain` for this process; False when another process holds it."""
    if domain in _held:
        return True
    CLAIMS.mkdir(exist_ok=True)
    handle = open(CLAIMS / str(domain), 'w')
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        return False
    _held[domain] = handle
    _set_listed(_listed() | {domain})
    return True


def release(domain: int) -> None:
    """Give a claimed id back."""
    handle = _held.pop(domain, None)
    if handle is not None:
        handle.close()
        _set_listed(_listed() - {domain})


def held_by_caller(domain: int) -> bool:
    """Return whether this process or a parent of it claimed `domain` (ROV_CLAIMED_DOMAINS)."""
    return domain in _listed()


def next_domain_id() -> int:
    """Return an id of IDS no other process on this host holds, claimed (if all are: the next)."""
    for _ in IDS:
        domain = next(_DOMAINS)
        if domain not in _held and claim(domain):
            return domain
    return next(_DOMAINS)
