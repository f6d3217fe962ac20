"""The ROS fixtures of this package's tests: rov_msgs_py.pytest_fixtures (a ROS_DOMAIN_ID each)."""

from rov_msgs_py.pytest_fixtures import (  # noqa: F401 (fixtures of the tests beside this file)
    context,
    make_context,
    ros_domain,
    spin_for,
    spin_until,
)
