"""rclpy.parameter.Parameter and the rcl_interfaces.msg types the parameter API uses
(ParameterDescriptor, SetParametersResult, ParameterType, FloatingPointRange, IntegerRange,
ParameterValue). These are plain classes: the embedded runtime has no parameter services."""
import array
from enum import Enum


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


class _Plain:
    _defaults = {}

    def __init__(self, **kwargs):
        unknown = set(kwargs) - set(self._defaults)
        assert not unknown, 'Invalid arguments passed to constructor: %s' % ', '.join(sorted(unknown))
        for k, d in self._defaults.items():
            setattr(self, k, kwargs[k] if k in kwargs else (d() if callable(d) else d))

    def __setattr__(self, name, value):
        if name not in self._defaults:
            raise AttributeError(f"'{type(self).__name__}' object has no attribute '{name}'")
        object.__setattr__(self, name, value)

    def __eq__(self, other):
        return type(self) is type(other) and self.__dict__ == other.__dict__

    def __repr__(self):
        return '%s(%s)' % (type(self).__name__, ', '.join(f'{k}={v!r}' for k, v in self.__dict__.items()))


class FloatingPointRange(_Plain):
    _defaults = {'from_value': 0.0, 'to_value': 0.0, 'step': 0.0}


class IntegerRange(_Plain):
    _defaults = {'from_value': 0, 'to_value': 0, 'step': 0}


class ParameterDescriptor(_Plain):
    _defaults = {'name': '', 'type': 0, 'description': '', 'additional_constraints': '',
                 'read_only': False, 'dynamic_typing': False,
                 'floating_point_range': list, 'integer_range': list}


class SetParametersResult(_Plain):
    _defaults = {'successful': False, 'reason': ''}


class ParameterValue(_Plain):
    _defaults = {'type': 0, 'bool_value': False, 'integer_value': 0, 'double_value': 0.0,
                 'string_value': '', 'byte_array_value': list, 'bool_array_value': list,
                 'integer_array_value': list, 'double_array_value': list, 'string_array_value': list}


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
                    f'The given value is not a list of one of the allowed types "{parameter_value}".')
            raise TypeError(f'The given value is not one of the allowed types "{parameter_value}".')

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
                return seq and all(isinstance(v, int) and not isinstance(v, bool) for v in parameter_value)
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
        return cls(param_msg.name, value=param_msg.value)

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
        T = Parameter.Type
        attr = {T.BOOL: 'bool_value', T.INTEGER: 'integer_value', T.DOUBLE: 'double_value',
                T.STRING: 'string_value', T.BYTE_ARRAY: 'byte_array_value', T.BOOL_ARRAY: 'bool_array_value',
                T.INTEGER_ARRAY: 'integer_array_value', T.DOUBLE_ARRAY: 'double_array_value',
                T.STRING_ARRAY: 'string_array_value'}.get(self.type_)
        if attr:
            setattr(pv, attr, self.value)
        return pv

    def __repr__(self):
        return f'Parameter(name={self._name!r}, type_={self._type_}, value={self._value!r})'

    def __eq__(self, other):
        return (isinstance(other, Parameter) and self._name == other._name and
                self._type_ == other._type_ and self._value == other._value)
