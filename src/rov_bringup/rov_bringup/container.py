"""
Node container: several nodes of the graph in one process, on one executor.

    rov_container --node detector_node --ros-args --params-file fdd.yaml -p mode:=lockstep \
                  --node supervisor_node --ros-args --params-file fdd.yaml ...

Each `--node EXECUTABLE` names a node of rov_bringup.graph.NODES; the arguments up to the next
`--node` are that node's own command line (`--ros-args ...`, exactly what its console script
gets), so each node keeps its own name, parameters and topics, as in an rclcpp component
container (rclpy has none: `launch_ros` ComposableNodeContainer loads rclcpp components only).
No global ROS arguments: one node's `-p` never reaches another. The nodes talk to each other
through the runtime's in-process delivery (rclpy_cyclonedds.intraprocess) and to other processes
through DDS. The container spins until interrupted, or, with a simulator inside, until the
scenario is complete (then for its `exit_linger_s`), like the simulator's own console script.
Start-up errors are one line on stderr and exit status 2 (rov_msgs_py.node_main).
"""

from __future__ import annotations

import sys
import time

from rov_bringup.graph import node, NODES

USAGE = 'usage: rov_container --node EXECUTABLE [--ros-args ...] [--node EXECUTABLE ...]'


def parse_command_line(argv: list[str]) -> list[tuple[str, list[str]]]:
    """Return [(executable, its arguments)] in command-line order; ValueError if malformed."""
    if not argv or argv[0] != '--node':
        raise ValueError(USAGE)
    known = {n.executable for n in NODES}
    out: list[tuple[str, list[str]]] = []
    i = 0
    while i < len(argv):
        if argv[i] != '--node' or i + 1 >= len(argv):
            raise ValueError(USAGE)
        executable = argv[i + 1]
        if executable not in known:
            raise ValueError(
                f'unknown node {executable!r} (expected one of {", ".join(sorted(known))})'
            )
        if any(e == executable for e, _ in out):
            raise ValueError(f'node {executable!r} given twice')
        j = i + 2
        while j < len(argv) and argv[j] != '--node':
            j += 1
        out.append((executable, list(argv[i + 2:j])))
        i = j
    return out


def load_nodes(spec: list[tuple[str, list[str]]]) -> list:
    """Instantiate each node's class (GraphNode.node_class) with its arguments."""
    nodes = []
    try:
        for executable, args in spec:
            nodes.append(node(executable).load_class()(cli_args=args))
    except BaseException:
        for n in nodes:
            n.destroy_node()
        raise
    return nodes


def spin_nodes(executor, nodes: list) -> None:
    """
    Spin until interrupted, or until a node reports `finished`.

    A finished node (the simulator at the end of its scenario) is spun for its `exit_linger_s`
    more, so its last messages go out.
    """
    from rov_msgs_py import ros

    finishing = [n for n in nodes if hasattr(n, 'finished')]
    while ros.ok() and not any(n.finished for n in finishing):
        executor.spin_once(timeout_sec=0.1)
    done = [n for n in finishing if n.finished]
    deadline = time.monotonic() + max((getattr(n, 'exit_linger_s', 0.0) for n in done), default=0)
    while done and ros.ok() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)


def main(argv=None) -> int:
    """Console script `rov_container`."""
    from rov_msgs_py import ros
    from rov_msgs_py.node_main import shut_down, USER_ERRORS

    try:
        spec = parse_command_line(sys.argv[1:] if argv is None else list(argv))
    except ValueError as exc:
        print(f'rov_container: {exc}', file=sys.stderr, flush=True)
        return 2
    try:
        ros.init(args=[])
    except USER_ERRORS as exc:
        print(f'rov_container: {exc}', file=sys.stderr, flush=True)
        return 2
    nodes: list = []
    executor = None
    code = 0
    try:
        nodes = load_nodes(spec)
        executor = ros.executors.SingleThreadedExecutor()
        for n in nodes:
            executor.add_node(n)
        spin_nodes(executor, nodes)
    except (KeyboardInterrupt, ros.executors.ExternalShutdownException):
        pass
    except USER_ERRORS as exc:
        print(f'rov_container: {exc}', file=sys.stderr, flush=True)
        code = 2
    finally:
        shut_down(executor, nodes)
    return code


if __name__ == '__main__':
    sys.exit(main())
