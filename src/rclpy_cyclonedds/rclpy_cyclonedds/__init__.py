"""
An rclpy-compatible runtime on Cyclone DDS (rclpy's API subset; see README.md).

Module-level functions mirror rclpy's (Jazzy): init, shutdown, try_shutdown, ok, spin, spin_once,
spin_until_future_complete, create_node, get_global_executor, get_default_context.
"""

from . import context, executors, graph, logging, parameter, qos, task
from . import time as _time_mod
from .context import (
    Context,
    get_default_context,
    install_signal_handlers,
    SignalHandlerOptions,
    try_shutdown_default,
)
from .exceptions import (
    InvalidNamespaceException,
    InvalidNodeNameException,
    InvalidParameterException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    InvalidTopicNameException,
    NameValidationException,
    NotInitializedException,
    NoTypeSupportImportedException,
    ParameterAlreadyDeclaredException,
    ParameterException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
    RCLError,
    ROSInterruptException,
    UnknownROSArgsError,
)
from .executors import ExternalShutdownException, get_global_executor
from .node import Node
from .parameter import (
    FloatingPointRange,
    IntegerRange,
    Parameter,
    ParameterDescriptor,
    ParameterType,
    ParameterValue,
    SetParametersResult,
)
from .task import Future
from .time import Clock, ClockType, Duration, ROSClock, Time

graph.install()  # ROS 2 graph visibility: ros_discovery_info, type hashes, graph queries

clock = _time_mod
duration = _time_mod
time = _time_mod


def init(*, args=None, context=None, domain_id=None, signal_handler_options=None):
    """Initialize as rclpy.init does (Jazzy); return None."""
    context = get_default_context() if context is None else context
    context.init(args, domain_id=domain_id)
    install_signal_handlers(
        SignalHandlerOptions.ALL if signal_handler_options is None else signal_handler_options
    )


def shutdown(*, context=None, uninstall_handlers=None):
    """rclpy.shutdown: the default context is replaced by a fresh one (init may follow)."""
    (get_default_context(shutting_down=True) if context is None else context).shutdown()


def try_shutdown(*, context=None, uninstall_handlers=None):
    if context is None:
        try_shutdown_default()
    else:
        context.try_shutdown()


def ok(*, context=None):
    context = get_default_context() if context is None else context
    return context.ok()


def create_node(
    node_name,
    *,
    context=None,
    cli_args=None,
    namespace=None,
    use_global_arguments=True,
    enable_rosout=True,
    start_parameter_services=True,
    parameter_overrides=None,
    allow_undeclared_parameters=False,
    automatically_declare_parameters_from_overrides=False,
    enable_logger_service=False,
):
    return Node(
        node_name,
        context=context,
        cli_args=cli_args,
        namespace=namespace,
        use_global_arguments=use_global_arguments,
        enable_rosout=enable_rosout,
        start_parameter_services=start_parameter_services,
        parameter_overrides=parameter_overrides,
        allow_undeclared_parameters=allow_undeclared_parameters,
        automatically_declare_parameters_from_overrides=automatically_declare_parameters_from_overrides,  # noqa: E501 (rclpy's keyword, passed on)
        enable_logger_service=enable_logger_service,
    )


def spin_once(node, *, executor=None, timeout_sec=None):
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_once(timeout_sec=timeout_sec)
    finally:
        executor.remove_node(node)


def spin(node, executor=None):
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        while executor.context.ok():
            executor.spin_once()
    finally:
        executor.remove_node(node)


def spin_until_future_complete(node, future, executor=None, timeout_sec=None):
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec)
    finally:
        executor.remove_node(node)


# rclpy's module-level API (and its exceptions) as this package exports it
__all__ = [
    'Clock',
    'clock',
    'ClockType',
    'context',
    'Context',
    'create_node',
    'Duration',
    'duration',
    'executors',
    'ExternalShutdownException',
    'FloatingPointRange',
    'Future',
    'get_default_context',
    'get_global_executor',
    'graph',
    'init',
    'IntegerRange',
    'InvalidNamespaceException',
    'InvalidNodeNameException',
    'InvalidParameterException',
    'InvalidParameterTypeException',
    'InvalidParameterValueException',
    'InvalidTopicNameException',
    'logging',
    'NameValidationException',
    'Node',
    'NotInitializedException',
    'NoTypeSupportImportedException',
    'ok',
    'parameter',
    'Parameter',
    'ParameterAlreadyDeclaredException',
    'ParameterDescriptor',
    'ParameterException',
    'ParameterImmutableException',
    'ParameterNotDeclaredException',
    'ParameterType',
    'ParameterUninitializedException',
    'ParameterValue',
    'qos',
    'RCLError',
    'ROSClock',
    'ROSInterruptException',
    'SetParametersResult',
    'shutdown',
    'spin',
    'spin_once',
    'spin_until_future_complete',
    'task',
    'Time',
    'time',
    'try_shutdown',
    'UnknownROSArgsError',
]
