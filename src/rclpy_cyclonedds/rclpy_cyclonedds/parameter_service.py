"""
rclpy.parameter_service.ParameterService for the embedded runtime.

The six services ``<node>/describe_parameters``, ``get_parameter_types``, ``get_parameters``,
``list_parameters``, ``set_parameters`` and ``set_parameters_atomically`` (rcl_interfaces/srv, QoS
qos_profile_parameters), answered from the node's parameter API as rclpy (Jazzy) answers them, so
``ros2 param list|get|set|dump|describe`` work on embedded nodes.

The services are idle DDS readers: they cost the executor nothing until a request arrives
(their read conditions sit in the wait set like a subscription's).
"""

import weakref

from .exceptions import ParameterNotDeclaredException, ParameterUninitializedException
from .msgs import SRV_PACKAGES
from .parameter import ListParametersResult, Parameter, SetParametersResult
from .qos import qos_profile_parameters

_srv = SRV_PACKAGES['rcl_interfaces']


class ParameterService:
    def __init__(self, node):
        self._node_weak_ref = weakref.ref(node)
        name = node.get_name()
        for srv_type, service, callback in (
            (_srv.DescribeParameters, 'describe_parameters', self._describe_parameters_callback),
            (_srv.GetParameters, 'get_parameters', self._get_parameters_callback),
            (_srv.GetParameterTypes, 'get_parameter_types', self._get_parameter_types_callback),
            (_srv.ListParameters, 'list_parameters', self._list_parameters_callback),
            (_srv.SetParameters, 'set_parameters', self._set_parameters_callback),
            (
                _srv.SetParametersAtomically,
                'set_parameters_atomically',
                self._set_parameters_atomically_callback,
            ),
        ):
            node.create_service(
                srv_type, f'{name}/{service}', callback, qos_profile=qos_profile_parameters
            )

    def _describe_parameters_callback(self, request, response):
        node = self._get_node()
        for name in request.names:
            try:
                descriptor = node.describe_parameter(name)
            except ParameterNotDeclaredException:
                response.descriptors = node.describe_parameters([])
                return response
            response.descriptors.append(descriptor)
        return response

    def _get_parameters_callback(self, request, response):
        node = self._get_node()
        for name in request.names:
            try:
                param = node.get_parameter(name)
            except (ParameterNotDeclaredException, ParameterUninitializedException):
                response.values = node.get_parameters([])
                return response
            response.values.append(param.get_parameter_value())
        return response

    def _get_parameter_types_callback(self, request, response):
        node = self._get_node()
        for name in request.names:
            try:
                value = node.get_parameter_type(name)
            except ParameterNotDeclaredException:
                response.types = []
                return response
            response.types.append(value)
        return response

    def _list_parameters_callback(self, request, response):
        node = self._get_node()
        try:
            response.result = node.list_parameters(list(request.prefixes), request.depth)
        except (TypeError, ValueError):
            response.result = ListParametersResult()
        return response

    def _set_parameters_callback(self, request, response):
        node = self._get_node()
        for p in request.parameters:
            try:
                result = node.set_parameters_atomically([Parameter.from_parameter_msg(p)])
            except ParameterNotDeclaredException as e:
                result = SetParametersResult(successful=False, reason=str(e))
            response.results.append(result)
        return response

    def _set_parameters_atomically_callback(self, request, response):
        node = self._get_node()
        try:
            response.result = node.set_parameters_atomically(
                [Parameter.from_parameter_msg(p) for p in request.parameters]
            )
        except ParameterNotDeclaredException as e:
            response.result = SetParametersResult(successful=False, reason=str(e))
        return response

    def _get_node(self):
        node = self._node_weak_ref()
        if node is None:
            raise ReferenceError('Expected valid node weak reference')
        return node
