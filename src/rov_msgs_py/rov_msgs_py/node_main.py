"""The console-script `main` every node of the graph shares (the rclpy idiom, written once).

Start-up errors a user can cause (a malformed --ros-args, a parameter of the wrong type or out
of range, a bad parameter file) are one line on stderr and exit status 2, never a traceback;
Ctrl-C and an external shutdown end the node cleanly with status 0.
"""
import sys
import time
from typing import Callable, Optional

from . import ros
from ros_param_file import ParamFileError

USER_ERRORS = (ValueError, ParamFileError, ros.InvalidParameterTypeException,
               ros.InvalidParameterValueException, ros.RCLError, ros.UnknownROSArgsError)


def run_node(node_factory: Callable[[], 'ros.Node'], executable: str, args=None,
             until: Optional[Callable[['ros.Node'], bool]] = None,
             linger_s: Callable[['ros.Node'], float] = lambda node: 0.0) -> int:
    """init, build the node, spin until interrupted (or until `until(node)` is true, then for
    `linger_s(node)` more seconds so its last messages go out), clean up."""
    try:
        ros.init(args=args)
    except USER_ERRORS as exc:
        print(f'{executable}: {exc}', file=sys.stderr, flush=True)
        return 2
    node = None
    executor = None
    code = 0
    try:
        node = node_factory()
        if until is None:
            ros.spin(node)
        else:
            # one executor for the whole run: rclpy.spin_once(node) would add and remove the node
            # on every call (rclpy's global executor does the same), a cost per message
            executor = ros.executors.SingleThreadedExecutor()
            executor.add_node(node)
            while ros.ok() and not until(node):
                executor.spin_once(timeout_sec=0.1)
            deadline = time.monotonic() + linger_s(node)
            while ros.ok() and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
    except (KeyboardInterrupt, ros.executors.ExternalShutdownException):
        pass
    except USER_ERRORS as exc:
        print(f'{executable}: {exc}', file=sys.stderr, flush=True)
        code = 2
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
    return code


def declare_from_file(node: 'ros.Node', descriptions: dict, param_file) -> dict:
    """Declare read-only parameters `descriptions` ({name: text}) with their defaults from the
    package's bundled ROS parameter file; return {name: value} (arrays as lists).

    Overrides (`-p`, `--params-file`, launch `parameters=`) apply as in rclpy; a value of the
    wrong type is rclpy's InvalidParameterTypeException.
    """
    from ros_param_file import params_for_node
    defaults = params_for_node(param_file)
    values = {}
    for name, description in descriptions.items():
        if name not in defaults:
            raise ValueError(f'{param_file}: no default for parameter {name!r}')
        default = defaults[name]
        if isinstance(default, list) and default and all(isinstance(v, (int, float)) for v in default) \
                and any(isinstance(v, float) for v in default):
            default = [float(v) for v in default]
        node.declare_parameter(name, default, ros.ParameterDescriptor(description=description, read_only=True))
        value = node.get_parameter(name).value
        values[name] = list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else value
    return values
