"""
Shared fixtures and helpers of the tests that cross packages.

* the ROS fixtures (a ROS_DOMAIN_ID per test, ``context``, ``make_context``, ``spin_until``,
  ``spin_for``) are in rov_msgs_py.pytest_fixtures; each package's test/conftest.py imports them
  too;
* the helpers of the graph runs (run_graph_recorded, summary_but_wall_time) are graph_runs.py's,
  a module (a conftest.py is no module to import: pytest loads one per test directory, under one
  name);
* the test modules of a package that tests here reuse (rov_fdd's test_fdd_support and
  test_fdd_nodes: its small closed loop, its node driver) are importable from here too;
* under pytest-xdist (scripts/test.sh runs ``-n auto --dist loadgroup``), the tests of a module
  that share a module- or session-scoped fixture (one paper run read by many assertions) go to one
  worker, so that the fixture runs once; every other test goes to whichever worker is free.
"""

from pathlib import Path
import sys

import pytest
from rov_msgs_py.pytest_fixtures import (  # noqa: F401 (the fixtures of every test in tests/)
    context,
    make_context,
    ros_domain,
    spin_for,
    spin_until,
)

sys.path.append(str(Path(__file__).resolve().parents[1] / 'src' / 'rov_fdd' / 'test'))


def pytest_collection_modifyitems(config, items):
    """Give the tests that use a module's module- or session-scoped fixture one xdist group."""
    for item in items:
        info = getattr(item, '_fixtureinfo', None)
        if info is None:
            continue
        shared = any(
            d.scope in ('module', 'session', 'package')
            for name in info.names_closure
            for d in info.name2fixturedefs.get(name, ())
            if d.baseid  # a fixture of the test tree, not one of pytest's own (tmp_path_factory)
        )
        if shared:
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
