"""
All nodes of the suite in one process on a MultiThreadedExecutor (``--single-process``).

Usage: ``python -m hubo_bringup.single_process --nodes kinematics,dynamics --ros-args
--params-file FILE``. The parameter file applies per node name, as with separate processes.

How a node is built from its module ``hubo_<pkg>.node`` (the suite's convention):

1. ``make_node()`` if the module defines it (a factory returning the Node);
2. else the one ``rclpy.node.Node`` subclass defined in the module, called without arguments.
"""

import argparse
import importlib
import inspect
import signal
import sys
import threading
import time

from .suite import NODES


def node_factory(module_name):
    """Find the callable that creates the node of ``module_name`` (see the module docstring)."""
    from rclpy.node import Node
    module = importlib.import_module(module_name)
    factory = getattr(module, 'make_node', None)
    if callable(factory):
        return factory
    classes = [c for _, c in inspect.getmembers(module, inspect.isclass)
               if issubclass(c, Node) and c is not Node and c.__module__ == module.__name__]
    if len(classes) != 1:
        raise LookupError(f'{module_name}: expected make_node() or exactly one Node subclass, '
                          f'found {[c.__name__ for c in classes]}')
    return classes[0]


def main(argv=None):
    """Create the chosen nodes and spin them together until SIGINT/SIGTERM."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    own = argv[:len(argv) - len(ros_args)]
    parser = argparse.ArgumentParser(prog='hubo_bringup.single_process')
    parser.add_argument('--nodes', default=','.join(NODES))
    args = parser.parse_args(own)

    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda s, f: stop.append(s))
    rclpy.init(args=['single_process'] + ros_args,
               signal_handler_options=SignalHandlerOptions.NO)
    executor = MultiThreadedExecutor()
    nodes = []
    try:
        for key in [k for k in args.nodes.split(',') if k]:
            node = node_factory(NODES[key].module)()
            nodes.append(node)
            executor.add_node(node)
        print(f'single process: {", ".join(n.get_name() for n in nodes)}', flush=True)
        spinner = threading.Thread(target=executor.spin, daemon=True)
        spinner.start()
        while not stop and rclpy.ok() and spinner.is_alive():
            time.sleep(0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown(timeout_sec=2.0)
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
