"""
Node processes of a graph run.

Bounded restarts (pure policy) and children that die with their runner.

`RestartPolicy` decides what the runner does when a node process exits: the simulator ending with
status 0 completed its scenario (the run is over); any other exit is a crash, answered by a restart
after `backoff_s` of wall time, at most `max_restarts` times per node over the run; after that the
runner gives up and ends the run as failed. Every decision carries a line for the log.

`die_with_parent` is a `preexec_fn` for subprocess.Popen on Linux: prctl(PR_SET_PDEATHSIG, SIGKILL)
in the child, so the kernel kills a node process when the runner dies, even by SIGKILL (no
orphans); if the runner is already gone when the child starts, the child exits at once.
"""

from __future__ import annotations

import ctypes
import ctypes.util
from dataclasses import dataclass, field
import os
import signal

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
COMPLETE_NODES = frozenset({'sim_node'})
"""Nodes whose exit with status 0 means the run's scenario is complete."""


@dataclass(frozen=True)
class Decision:
    action: str  # 'restart' | 'complete' | 'give_up'
    at: float  # wall time (s) when to act: now + backoff for a restart
    message: str


@dataclass
class RestartPolicy:
    max_restarts: int = 3
    backoff_s: float = 0.5
    restarts: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if (
            isinstance(self.max_restarts, bool)
            or int(self.max_restarts) != self.max_restarts
            or self.max_restarts < 0
        ):
            raise ValueError(
                f'RestartPolicy: max_restarts must be an integer >= 0, got {self.max_restarts!r}'
            )
        if not self.backoff_s >= 0.0:
            raise ValueError(f'RestartPolicy: backoff_s must be >= 0 s, got {self.backoff_s!r}')

    def on_exit(self, name: str, returncode: int, now: float) -> Decision:
        if name in COMPLETE_NODES and returncode == 0:
            return Decision('complete', now, f'{name} completed its scenario')
        n = self.restarts.get(name, 0)
        if n >= self.max_restarts:
            return Decision(
                'give_up',
                now,
                f'{name} exited with status {returncode}; '
                f'{n} restarts used of {self.max_restarts}: giving up',
            )
        self.restarts[name] = n + 1
        return Decision(
            'restart',
            now + self.backoff_s,
            f'{name} exited with status {returncode}; restart {n + 1} of {self.max_restarts} '
            f'in {self.backoff_s:g} s',
        )

    @property
    def total(self) -> int:
        return sum(self.restarts.values())


def die_with_parent(parent_pid: int | None = None):
    """
    Return a preexec_fn.

    The child gets SIGKILL when the process that started it dies (Linux prctl); elsewhere a
    no-op. `parent_pid` defaults to the caller's pid.
    """
    parent = os.getpid() if parent_pid is None else parent_pid
    libc_name = ctypes.util.find_library('c')

    def preexec() -> None:
        if libc_name is None:
            return
        libc = ctypes.CDLL(libc_name, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            return
        if os.getppid() != parent:  # the runner died before prctl took effect
            os._exit(1)

    return preexec
