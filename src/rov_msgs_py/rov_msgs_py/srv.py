"""
The service types of the graph.

The real rosidl classes where ROS 2 is sourced (rclpy backend, see rov_msgs_py.ros), else the
embedded ones (``Request`` / ``Response`` message classes on the wire as rmw_cyclonedds_cpp puts
them).

Flat names: Empty, Trigger, SetBool (std_srvs); DescribeParameters, GetParameters,
GetParameterTypes, ListParameters, SetParameters, SetParametersAtomically (rcl_interfaces).
Per-package namespaces: ``srv.std_srvs.Trigger``, ``srv.rcl_interfaces.GetParameters``.
"""

from .ros import BACKEND

if BACKEND == 'rclpy':
    import rcl_interfaces.srv as rcl_interfaces
    import std_srvs.srv as std_srvs
else:
    from rclpy_cyclonedds.msgs import SRV_PACKAGES

    rcl_interfaces = SRV_PACKAGES['rcl_interfaces']
    std_srvs = SRV_PACKAGES['std_srvs']

Empty = std_srvs.Empty
Trigger = std_srvs.Trigger
SetBool = std_srvs.SetBool
DescribeParameters = rcl_interfaces.DescribeParameters
GetParameters = rcl_interfaces.GetParameters
GetParameterTypes = rcl_interfaces.GetParameterTypes
ListParameters = rcl_interfaces.ListParameters
SetParameters = rcl_interfaces.SetParameters
SetParametersAtomically = rcl_interfaces.SetParametersAtomically

__all__ = [
    'BACKEND',
    'rcl_interfaces',
    'std_srvs',
    'Empty',
    'Trigger',
    'SetBool',
    'DescribeParameters',
    'GetParameters',
    'GetParameterTypes',
    'ListParameters',
    'SetParameters',
    'SetParametersAtomically',
]
