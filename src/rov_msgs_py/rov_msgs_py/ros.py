"""
The middleware facade: rclpy where ROS 2 is sourced, else the embedded Cyclone DDS runtime.

Node code imports only this module (and rov_msgs_py.msg)::

    from rov_msgs_py import ros
    from rov_msgs_py.msg import Odometry

    def main(args=None):
        ros.init(args=args)
        node = MyNode()
        try:
            ros.spin(node)
        except (KeyboardInterrupt, ros.ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
            ros.try_shutdown()

The names are rclpy's (Jazzy): init, shutdown, try_shutdown, ok, spin, spin_once,
spin_until_future_complete, create_node, Node, Client, Service, Parameter, ParameterDescriptor,
ParameterValue, ParameterEvent, ListParametersResult, SetParametersResult, ParameterType,
parameter_value_to_python, Time, Duration, Clock, ClockType, QoSProfile and the policy enums,
qos_profile_sensor_data, ExternalShutdownException, InvalidParameterTypeException, and the
submodules ``executors``, ``qos``, ``context``, ``task``, ``exceptions``, ``logging``. Service
types come from rov_msgs_py.srv.

Backend: ``ROV_ROS_BACKEND=auto`` (default: rclpy if importable), ``rclpy`` or ``dds``.
``BACKEND`` is 'rclpy' or 'dds'. Asking for rclpy where it cannot be imported raises ImportError
with one line saying so.

The embedded backend (``dds``, package ``rclpy_cyclonedds``) is a ROS 2 participant on the
wire (Cyclone DDS, topic ``rt/<name>``, type ``pkg::msg::dds_::T_``, XCDR1, ROS QoS mapped as
rmw_cyclonedds_cpp maps it; one DDS participant per Context; ROS_DOMAIN_ID,
ROS_AUTOMATIC_DISCOVERY_RANGE / ROS_LOCALHOST_ONLY / ROS_STATIC_PEERS). Services and clients
(``rq/<name>Request`` / ``rr/<name>Reply`` with rmw_cyclonedds_cpp's request header), rclpy's
parameter services on every node and ``/parameter_events`` interoperate with rclpy nodes and the
``ros2`` CLI. Where it differs:

* no actions, /rosout, ~/get_type_description service, guard conditions or callback groups
  (MultiThreadedExecutor runs callbacks one at a time; a service callback blocks the executor
  while it runs, as in a mutually exclusive group);
* a request or response without fields (std_srvs/Trigger's request) has rosidl's placeholder
  field ``structure_needs_at_least_one_member``, which rclpy's classes hide;
* message classes are rov_msgs_py.msg's; rosidl's field checks apply (AssertionError);
* Node.count_publishers/count_subscribers come from DDS discovery data;
* logging goes to stderr only, in rcutils' default format.
"""

import os
import sys

_choice = os.environ.get('ROV_ROS_BACKEND', 'auto').strip().lower() or 'auto'
if _choice not in ('auto', 'rclpy', 'dds'):
    raise ImportError(f'ROV_ROS_BACKEND={_choice!r}: expected auto, rclpy or dds')


class BackendUnavailable(ImportError):
    pass


def _have_rclpy():
    try:
        import rclpy  # noqa: F401
        import rclpy.node  # noqa: F401

        return True
    except ImportError:
        return False


if _choice == 'rclpy' and not _have_rclpy():
    raise BackendUnavailable(
        'ROV_ROS_BACKEND=rclpy but rclpy cannot be imported: source ROS 2 Jazzy '
        '(source /opt/ros/jazzy/setup.bash) or use ROV_ROS_BACKEND=dds'
    )

if _choice == 'rclpy' or (_choice == 'auto' and _have_rclpy()):
    BACKEND = 'rclpy'
    from rcl_interfaces.msg import (
        FloatingPointRange,
        IntegerRange,
        ListParametersResult,
        ParameterDescriptor,
        ParameterEvent,
        ParameterType,
        ParameterValue,
        SetParametersResult,
    )
    from rclpy import (
        create_node,
        init,
        ok,
        shutdown,
        spin,
        spin_once,
        spin_until_future_complete,
        try_shutdown,
    )
    from rclpy.client import Client
    import rclpy.clock as clock
    from rclpy.clock import Clock, ClockType, ROSClock
    import rclpy.context as context
    from rclpy.duration import Duration
    import rclpy.exceptions as exceptions
    from rclpy.exceptions import (
        InvalidParameterTypeException,
        InvalidParameterValueException,
        ParameterAlreadyDeclaredException,
        ParameterNotDeclaredException,
    )
    import rclpy.executors as executors
    import rclpy.logging as logging
    import rclpy.parameter as parameter
    from rclpy.parameter import parameter_value_to_python
    import rclpy.qos as qos
    from rclpy.service import Service
    import rclpy.task as task

    try:
        from rclpy.exceptions import ParameterUninitializedException
    except ImportError:  # pragma: no cover
        ParameterUninitializedException = exceptions.ParameterException
    from rclpy import get_global_executor
    from rclpy.context import Context
    from rclpy.executors import (
        ExternalShutdownException,
        MultiThreadedExecutor,
        SingleThreadedExecutor,
    )
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        qos_profile_sensor_data,
        qos_profile_system_default,
        QoSDurabilityPolicy,
        QoSHistoryPolicy,
        QoSProfile,
        QoSReliabilityPolicy,
        ReliabilityPolicy,
    )

    LivelinessPolicy = getattr(qos, 'LivelinessPolicy', None)
    from rclpy.task import Future
    from rclpy.time import Time
    from rclpy.utilities import get_default_context, remove_ros_args

    try:
        from rclpy.exceptions import UnknownROSArgsError
    except ImportError:  # pragma: no cover
        UnknownROSArgsError = Exception
    try:
        from rclpy._rclpy_pybind11 import RCLError
    except ImportError:  # pragma: no cover
        RCLError = RuntimeError
else:
    BACKEND = 'dds'
    from rclpy_cyclonedds import (
        Clock,
        ClockType,
        Context,
        context,
        create_node,
        Duration,
        exceptions,
        executors,
        ExternalShutdownException,
        FloatingPointRange,
        Future,
        get_default_context,
        get_global_executor,
        init,
        IntegerRange,
        InvalidParameterTypeException,
        InvalidParameterValueException,
        logging,
        Node,
        ok,
        Parameter,
        parameter,
        ParameterAlreadyDeclaredException,
        ParameterDescriptor,
        ParameterNotDeclaredException,
        ParameterType,
        ParameterUninitializedException,
        qos,
        RCLError,
        ROSClock,
        SetParametersResult,
        shutdown,
        spin,
        spin_once,
        spin_until_future_complete,
        task,
        Time,
        try_shutdown,
        UnknownROSArgsError,
    )
    from rclpy_cyclonedds import time as clock
    from rclpy_cyclonedds.arguments import remove_ros_args
    from rclpy_cyclonedds.executors import MultiThreadedExecutor, SingleThreadedExecutor
    from rclpy_cyclonedds.parameter import (
        ListParametersResult,
        parameter_value_to_python,
        ParameterEvent,
        ParameterValue,
    )
    from rclpy_cyclonedds.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        LivelinessPolicy,
        qos_profile_sensor_data,
        qos_profile_system_default,
        QoSDurabilityPolicy,
        QoSHistoryPolicy,
        QoSProfile,
        QoSReliabilityPolicy,
        ReliabilityPolicy,
    )
    from rclpy_cyclonedds.service import Client, Service


def main_guard(node_factory, args=None, executor=None):
    """
    Run a node main with rclpy's idiom: init, spin until Ctrl-C / external shutdown, clean up.

    Returns 0 (for console-script mains).
    """
    init(args=args)
    node = None
    try:
        node = node_factory()
        if executor is None:
            spin(node)
        else:
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        try_shutdown()
    return 0


del os, sys

# The facade: the names the nodes use, from whichever backend was chosen above.
__all__ = [
    'BACKEND',
    'BackendUnavailable',
    'Client',
    'clock',
    'Clock',
    'ClockType',
    'context',
    'Context',
    'create_node',
    'DurabilityPolicy',
    'Duration',
    'exceptions',
    'executors',
    'ExternalShutdownException',
    'FloatingPointRange',
    'Future',
    'get_default_context',
    'get_global_executor',
    'HistoryPolicy',
    'init',
    'IntegerRange',
    'InvalidParameterTypeException',
    'InvalidParameterValueException',
    'ListParametersResult',
    'LivelinessPolicy',
    'logging',
    'main_guard',
    'MultiThreadedExecutor',
    'Node',
    'ok',
    'parameter',
    'Parameter',
    'parameter_value_to_python',
    'ParameterAlreadyDeclaredException',
    'ParameterDescriptor',
    'ParameterEvent',
    'ParameterNotDeclaredException',
    'ParameterType',
    'ParameterUninitializedException',
    'ParameterValue',
    'qos',
    'qos_profile_sensor_data',
    'qos_profile_system_default',
    'QoSDurabilityPolicy',
    'QoSHistoryPolicy',
    'QoSProfile',
    'QoSReliabilityPolicy',
    'RCLError',
    'ReliabilityPolicy',
    'remove_ros_args',
    'ROSClock',
    'Service',
    'SetParametersResult',
    'shutdown',
    'SingleThreadedExecutor',
    'spin',
    'spin_once',
    'spin_until_future_complete',
    'task',
    'Time',
    'try_shutdown',
    'UnknownROSArgsError',
]
