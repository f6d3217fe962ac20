"""
ROS domain ids claimed on this host, so that concurrent graphs and tests do not see each other.

A process claims a domain id with an exclusive flock on a file per id (in the temporary folder),
held until it releases it or ends, and writes its pid into the file. run_graph refuses a domain
id that another process holds (a test's, or another run_graph's on the same host), with the
reason, unless the holder is one of its parent processes: a run_graph a test starts on the test's
id is the test's own run. Linux: the parents are read from /proc; elsewhere none is known.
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

_held: dict[int, IO[str]] = {}  # domain id -> its open, flock'ed claim file
# spread concurrent processes over the range
_DOMAINS = itertools.cycle(IDS)
for _ in range(random.Random(os.getpid()).randrange(len(IDS))):
    next(_DOMAINS)


def claim(domain: int) -> bool:
    """Claim `domain` for this process; False when another process holds it."""
    if domain in _held:
        return True
    CLAIMS.mkdir(exist_ok=True)
    handle = open(CLAIMS / str(domain), 'a+')  # not 'w': a holder's pid stays readable
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        return False
    handle.seek(0)
    handle.truncate()
    handle.write(f'{os.getpid()}\n')
    handle.flush()
    _held[domain] = handle
    return True


def release(domain: int) -> None:
    """Give a claimed id back."""
    handle = _held.pop(domain, None)
    if handle is not None:
        handle.close()


def _parents() -> set[int]:
    """Return the pids of this process's parents, up to init (Linux /proc; else the direct one)."""
    pids = set()
    pid = os.getppid()
    while pid > 1 and pid not in pids:
        pids.add(pid)
        try:
            stat = Path(f'/proc/{pid}/stat').read_text()
        except OSError:
            break
        pid = int(stat.rpartition(')')[2].split()[1])  # the field after the state
    return pids


def held_by_caller(domain: int) -> bool:
    """Return whether this process or a parent of it holds `domain` (its pid in the claim file)."""
    if domain in _held:
        return True
    try:
        text = (CLAIMS / str(domain)).read_text().strip()
    except OSError:
        return False
    return text.isdigit() and int(text) in _parents()


def next_domain_id() -> int:
    """Return an id of IDS no other process on this host holds, claimed (if all are: the next)."""
    for _ in IDS:
        domain = next(_DOMAINS)
        if domain not in _held and claim(domain):
            return domain
    return next(_DOMAINS)
