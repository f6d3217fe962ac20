"""
rclpy.parameter.Parameter and the rcl_interfaces.msg types the parameter API uses.

rclpy.parameter.Parameter and the rcl_interfaces.msg types the parameter API uses
(ParameterDescriptor, SetParametersResult, FloatingPointRange, IntegerRange, ParameterValue,
ParameterEvent, ListParametersResult: the embedded message classes, which the parameter services
send on the wire; ParameterType: its constants).
"""

import array
from enum import Enum

from .msgs import rcl_interfaces


class ParameterType:
    PARAMETER_NOT_SET = 0
    PARAMETER_BOOL = 1
    PARAMETER_INTEGER = 2
    PARAMETER_DOUBLE = 3
    PARAMETER_STRING = 4
    PARAMETER_BYTE_ARRAY = 5
    PARAMETER_BOOL_ARRAY = 6
    PARAMETER_INTEGER_ARRAY = 7
    PARAMETER_DOUBLE_ARRAY = 8
    PARAMETER_STRING_ARRAY = 9


FloatingPointRange = rcl_interfaces.FloatingPointRange
IntegerRange = rcl_interfaces.IntegerRange
ParameterDescriptor = rcl_interfaces.ParameterDescriptor
SetParametersResult = rcl_interfaces.SetParametersResult
ParameterValue = rcl_interfaces.ParameterValue
ParameterEvent = rcl_interfaces.ParameterEvent
ListParametersResult = rcl_interfaces.ListParametersResult


def parameter_value_to_python(parameter_value):
    """rclpy.parameter.parameter_value_to_python: the Python value of a ParameterValue message."""
    attr = _VALUE_FIELD.get(parameter_value.type)
    if parameter_value.type == ParameterType.PARAMETER_NOT_SET:
        return None
    if attr is None:
        raise RuntimeError(f'unexpected parameter type {parameter_value.type}')
    value = getattr(parameter_value, attr)
    return list(value) if parameter_value.type >= ParameterType.PARAMETER_BYTE_ARRAY else value


_VALUE_FIELD = {
    ParameterType.PARAMETER_BOOL: 'bool_value',
    ParameterType.PARAMETER_INTEGER: 'integer_value',
    ParameterType.PARAMETER_DOUBLE: 'double_value',
    ParameterType.PARAMETER_STRING: 'string_value',
    ParameterType.PARAMETER_BYTE_ARRAY: 'byte_array_value',
    ParameterType.PARAMETER_BOOL_ARRAY: 'bool_array_value',
    ParameterType.PARAMETER_INTEGER_ARRAY: 'integer_array_value',
    ParameterType.PARAMETER_DOUBLE_ARRAY: 'double_array_value',
    ParameterType.PARAMETER_STRING_ARRAY: 'string_array_value',
}


class Parameter:
    """rclpy.parameter.Parameter."""

    class Type(Enum):
        NOT_SET = ParameterType.PARAMETER_NOT_SET
        BOOL = ParameterType.PARAMETER_BOOL
        INTEGER = ParameterType.PARAMETER_INTEGER
        DOUBLE = ParameterType.PARAMETER_DOUBLE
        STRING = ParameterType.PARAMETER_STRING
        BYTE_ARRAY = ParameterType.PARAMETER_BYTE_ARRAY
        BOOL_ARRAY = ParameterType.PARAMETER_BOOL_ARRAY
        INTEGER_ARRAY = ParameterType.PARAMETER_INTEGER_ARRAY
        DOUBLE_ARRAY = ParameterType.PARAMETER_DOUBLE_ARRAY
        STRING_ARRAY = ParameterType.PARAMETER_STRING_ARRAY

        @classmethod
        def from_parameter_value(cls, parameter_value):
            if parameter_value is None:
                return Parameter.Type.NOT_SET
            if isinstance(parameter_value, bool):
                return Parameter.Type.BOOL
            if isinstance(parameter_value, int):
                return Parameter.Type.INTEGER
            if isinstance(parameter_value, float):
                return Parameter.Type.DOUBLE
            if isinstance(parameter_value, str):
                return Parameter.Type.STRING
            if isinstance(parameter_value, (list, tuple, array.array)):
                if all(isinstance(v, bytes) for v in parameter_value):
                    return Parameter.Type.BYTE_ARRAY
                if all(isinstance(v, bool) for v in parameter_value):
                    return Parameter.Type.BOOL_ARRAY
                if all(isinstance(v, int) for v in parameter_value):
                    return Parameter.Type.INTEGER_ARRAY
                if all(isinstance(v, float) for v in parameter_value):
                    return Parameter.Type.DOUBLE_ARRAY
                if all(isinstance(v, str) for v in parameter_value):
                    return Parameter.Type.STRING_ARRAY
                raise TypeError(
                    'The given value is not a list of one of the allowed types '
                    f'"{parameter_value}".'
                )
            raise TypeError(
                f'The given value is not one of the allowed types "{parameter_value}".'
            )

        def check(self, parameter_value):
            T = Parameter.Type
            if T.NOT_SET == self:
                return parameter_value is None
            if T.BOOL == self:
                return isinstance(parameter_value, bool)
            if T.INTEGER == self:
                return isinstance(parameter_value, int) and not isinstance(parameter_value, bool)
            if T.DOUBLE == self:
                return isinstance(parameter_value, float)
            if T.STRING == self:
                return isinstance(parameter_value, str)
            seq = isinstance(parameter_value, (list, tuple, array.array))
            if T.BYTE_ARRAY == self:
                return seq and all(isinstance(v, bytes) and len(v) == 1 for v in parameter_value)
            if T.BOOL_ARRAY == self:
                return seq and all(isinstance(v, bool) for v in parameter_value)
            if T.INTEGER_ARRAY == self:
                return seq and all(
                    isinstance(v, int) and not isinstance(v, bool) for v in parameter_value
                )
            if T.DOUBLE_ARRAY == self:
                return seq and all(isinstance(v, float) for v in parameter_value)
            if T.STRING_ARRAY == self:
                return seq and all(isinstance(v, str) for v in parameter_value)
            return False

    def __init__(self, name, type_=None, value=None):
        if type_ is None:
            type_ = Parameter.Type.from_parameter_value(value)
        if not isinstance(type_, Parameter.Type):
            raise TypeError("type must be an instance of '{}'".format(repr(Parameter.Type)))
        if not type_.check(value):
            raise ValueError(f"Type '{type_}' and value '{value}' do not agree")
        self._type_ = type_
        self._name = name
        self._value = value

    @classmethod
    def from_parameter_msg(cls, param_msg):
        """rclpy: the parameter of an rcl_interfaces/msg/Parameter (arrays as in the message)."""
        type_ = Parameter.Type(value=param_msg.value.type)
        attr = _VALUE_FIELD.get(type_.value)
        return cls(param_msg.name, type_, getattr(param_msg.value, attr) if attr else None)

    def to_parameter_msg(self):
        return rcl_interfaces.Parameter(name=self.name, value=self.get_parameter_value())

    @property
    def name(self):
        return self._name

    @property
    def type_(self):
        return self._type_

    @property
    def value(self):
        return self._value

    def get_parameter_value(self):
        pv = ParameterValue(type=self.type_.value)
        attr = _VALUE_FIELD.get(self.type_.value)
        if attr:
            setattr(pv, attr, self.value)
        return pv

    def __repr__(self):
        return f'Parameter(name={self._name!r}, type_={self._type_}, value={self._value!r})'

    def __eq__(self, other):
        return (
            isinstance(other, Parameter)
            and self._name == other._name
            and self._type_ == other._type_
            and self._value == other._value
        )
