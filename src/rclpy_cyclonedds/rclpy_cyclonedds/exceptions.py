"""rclpy.exceptions' names and messages (the subset the runtime raises)."""


class NotInitializedException(Exception):
    def __init__(self, *args):
        Exception.__init__(self, 'rclpy.init() has not been called', *args)


class NoTypeSupportImportedException(Exception):
    pass


class NameValidationException(Exception):
    def __init__(self, name_type, name, error_msg, invalid_index, *args):
        msg = "Invalid {name_type}: {error_msg}:\n  '{name}'\n   {indent}^".format(
            name_type=name_type, name=name, error_msg=error_msg, indent=' ' * invalid_index
        )
        Exception.__init__(self, msg)


class InvalidNamespaceException(NameValidationException):
    def __init__(self, name, error_msg, invalid_index, *args):
        NameValidationException.__init__(self, 'namespace', name, error_msg, invalid_index)


class InvalidNodeNameException(NameValidationException):
    def __init__(self, name, error_msg, invalid_index, *args):
        NameValidationException.__init__(self, 'node name', name, error_msg, invalid_index)


class InvalidTopicNameException(NameValidationException):
    def __init__(self, name, error_msg, invalid_index, *args):
        NameValidationException.__init__(self, 'topic name', name, error_msg, invalid_index)


class RCLError(RuntimeError):
    """rclpy._rclpy_pybind11.RCLError: an error reported by rcl (e.g. bad --ros-args)."""


class UnknownROSArgsError(Exception):
    """Raised when unknown ROS arguments are found."""

    def __init__(self, unknown_ros_args):
        self.unknown_ros_args = list(unknown_ros_args)
        Exception.__init__(self, 'Found unknown ROS arguments: {}'.format(self.unknown_ros_args))


class ParameterException(Exception):
    def __init__(self, error_msg, parameters, *args):
        Exception.__init__(self, f'{error_msg}: {parameters}', *args)


class ParameterNotDeclaredException(ParameterException):
    def __init__(self, parameters, *args):
        ParameterException.__init__(
            self, 'Invalid access to undeclared parameter(s)', parameters, *args
        )


class ParameterAlreadyDeclaredException(ParameterException):
    def __init__(self, parameters, *args):
        ParameterException.__init__(self, 'Parameter(s) already declared', parameters, *args)


class InvalidParameterException(ParameterException):
    def __init__(self, parameter, *args):
        ParameterException.__init__(self, 'Invalid parameter name', parameter, *args)


class InvalidParameterTypeException(ParameterException):
    """The value of a parameter has another type than the one it was declared with."""

    def __init__(self, desired_parameter, expected_type, *args):
        Exception.__init__(
            self,
            f"Trying to set parameter '{desired_parameter.name}' to '{desired_parameter.value}' "
            'of type '
            f"'{desired_parameter.type_.name}', expecting type '{expected_type}'",
            *args,
        )


class InvalidParameterValueException(ParameterException):
    def __init__(self, parameter, value, reason, *args):
        Exception.__init__(
            self,
            'Value {} for parameter {} is invalid, reason: {}'.format(value, parameter, reason),
            *args,
        )


class ParameterImmutableException(ParameterException):
    def __init__(self, parameter, *args):
        Exception.__init__(self, f'Attempted to modify read-only parameter: {parameter}', *args)


class ParameterUninitializedException(ParameterException):
    def __init__(self, parameter, *args):
        Exception.__init__(self, f"The parameter '{parameter}' is not initialized", *args)


class ROSInterruptException(Exception):
    def __init__(self, *args):
        Exception.__init__(self, 'rclpy.shutdown() has been called', *args)
