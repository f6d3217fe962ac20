"""
The ROS test fixtures of the suite and of each package's test/ (their conftest.py import them).

* ``ros_domain`` (autouse where imported): every test gets its own ROS_DOMAIN_ID (so tests, and
  concurrent runs on one host, do not see each other: a domain id is claimed with an flock on a
  file per id, see next_domain_id) with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST;
* ``context``: an initialized rov_msgs_py.ros context, shut down after the test, as rclpy's own
  tests use per-test contexts: ``node = ros.create_node('n', context=context)``; ``make_context``
  makes more;
* ``spin_until``, ``spin_for``: spin an executor until a predicate holds, or for a time.

Only tests import this module (it imports pytest).
"""

import time

import pytest
from rov_msgs_py.domain_claims import next_domain_id
from rov_msgs_py.domain_claims import release as release_domain_id

__all__ = ['next_domain_id', 'release_domain_id']


@pytest.fixture(autouse=True)
def ros_domain(monkeypatch):
    """Set a fresh ROS_DOMAIN_ID for this test, localhost-only discovery; yield the domain id."""
    domain = next_domain_id()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
    yield domain
    release_domain_id(domain)


@pytest.fixture
def context(ros_domain):
    """Return an initialized ros.context.Context on this test's domain (no global ROS args)."""
    from rov_msgs_py import ros

    ctx = ros.context.Context()
    ros.init(args=[], context=ctx)
    yield ctx
    ros.try_shutdown(context=ctx)


@pytest.fixture
def make_context(ros_domain):
    """Return a factory of further contexts (keyword arguments args=None, domain_id=None)."""
    from rov_msgs_py import ros

    made = []

    def make(args=None, domain_id=None):
        ctx = ros.context.Context()
        ros.init(args=args or [], context=ctx, domain_id=domain_id)
        made.append(ctx)
        return ctx

    yield make
    for ctx in made:
        ros.try_shutdown(context=ctx)


def _spin_until(executor, predicate, timeout=5.0, step=0.05):
    """Spin ``executor`` until predicate() or ``timeout`` (s) passes; return predicate()."""
    end = time.monotonic() + timeout
    while not predicate():
        left = end - time.monotonic()
        if left <= 0:
            return bool(predicate())
        executor.spin_once(timeout_sec=min(step, left))
    return True


def _spin_for(executor, duration):
    """Spin for ``duration`` s of wall time (only to show that something does NOT arrive)."""
    end = time.monotonic() + duration
    while True:
        left = end - time.monotonic()
        if left <= 0:
            return
        executor.spin_once(timeout_sec=left)


@pytest.fixture
def spin_until():
    return _spin_until


@pytest.fixture
def spin_for():
    return _spin_for
