"""Helpers of the system tests: domains, node modules present, node output drained, stop.

The entry-script runner is :class:`hubo_common.testing.EntryScriptRun`.
"""

import contextlib
import os
import signal
import subprocess
import threading

NODE_MODULES = ('hubo_kinematics.node', 'hubo_trajectory.node', 'hubo_dynamics.node',
                'hubo_vibration.node')


def domain(base):
    """ROS domain id ``base`` shifted by HUBO_TEST_DOMAIN_OFFSET (as isolate_ros_domain does)."""
    return base + int(os.environ.get('HUBO_TEST_DOMAIN_OFFSET', '0'))


def drain(proc):
    """Read the merged output of ``proc`` in a thread (a full pipe would block the node)."""
    proc.lines = []

    def read():
        with contextlib.suppress(ValueError, OSError):
            for line in proc.stdout:
                proc.lines.append(line[:500])
    proc.reader = threading.Thread(target=read, daemon=True)
    proc.reader.start()
    return proc


def stop(proc, timeout=10.0):
    """SIGTERM, wait ``timeout`` [s], else SIGKILL; return the exit code (None: had to kill)."""
    code = proc.poll()
    if code is None:
        proc.send_signal(signal.SIGTERM)
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    proc.reader.join(timeout=5.0)
    return code


def missing_nodes():
    """Node modules of the suite that cannot be imported (empty when all exist)."""
    import importlib.util
    out = []
    for module in NODE_MODULES:
        try:
            if importlib.util.find_spec(module) is None:
                out.append(module)
        except ImportError:
            out.append(module)
    return out
