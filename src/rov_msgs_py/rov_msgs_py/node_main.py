"""The console-script `main` every node of the graph shares (the rclpy idiom, written once).

Start-up errors a user can cause (a malformed --ros-args, a parameter of the wrong type or out
of range, a bad parameter file) are one line on stderr and exit status 2, never a traceback;
Ctrl-C and an external shutdown end the node cleanly with status 0.
"""
import sys
from typing import Callable, Optional

from . import ros
from .param_file import ParamFileError

USER_ERRORS = (ValueError, ParamFileError, ros.InvalidParameterTypeException,
               ros.InvalidParameterValueException, ros.RCLError, ros.UnknownROSArgsError)


def run_node(node_factory: Callable[[], 'ros.Node'], executable: str, args=None,
             until: Optional[Callable[['ros.Node'], bool]] = None) -> int:
    """init, build the node, spin until interrupted (or until `until(node)` is true), clean up."""
    try:
        ros.init(args=args)
    except USER_ERRORS as exc:
        print(f'{executable}: {exc}', file=sys.stderr, flush=True)
        return 2
    node = None
    code = 0
    try:
        node = node_factory()
        if until is None:
            ros.spin(node)
        else:
            while ros.ok() and not until(node):
                ros.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ros.executors.ExternalShutdownException):
        pass
    except USER_ERRORS as exc:
        print(f'{executable}: {exc}', file=sys.stderr, flush=True)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        ros.try_shutdown()
    return code
