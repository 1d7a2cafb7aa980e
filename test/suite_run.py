"""Helpers of the system tests: run ``hubo-bringup`` as a process and watch its output."""

import os
import subprocess
import sys
import threading
import time

from hubo_kinematics.testing import find_child, stop_process_tree

NODE_MODULES = ('hubo_kinematics.node', 'hubo_trajectory.node', 'hubo_dynamics.node',
                'hubo_vibration.node')


def domain(base):
    """ROS domain id ``base`` shifted by HUBO_TEST_DOMAIN_OFFSET (as isolate_ros_domain does)."""
    return base + int(os.environ.get('HUBO_TEST_DOMAIN_OFFSET', '0'))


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


class Run:
    """``python -m hubo_bringup.main ARGS`` with its output collected by a thread."""

    def __init__(self, *args):
        self.proc = subprocess.Popen([sys.executable, '-m', 'hubo_bringup.main', *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, env=dict(os.environ))
        self.lines = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip('\n'))

    @property
    def text(self):
        """Everything printed so far."""
        return '\n'.join(self.lines)

    def wait_line(self, text, timeout):
        """Wait up to ``timeout`` [s] for a line containing ``text``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in list(self.lines)):
                return True
            if self.proc.poll() is not None:
                time.sleep(0.2)
                return any(text in line for line in list(self.lines))
            time.sleep(0.05)
        return False

    def child(self, node_name, timeout=5.0, not_pid=None):
        """Find the psutil process of the child started as ``node_name`` (None if none)."""
        return find_child(self.proc.pid, node_name, timeout, not_pid)

    def wait(self, timeout):
        """Wait for the exit (stopping it after ``timeout`` [s]); return the exit code."""
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            raise
        finally:
            self.reader.join(timeout=2.0)

    def stop(self, grace=15.0):
        """Teardown: SIGINT, then SIGKILL of the entry script and every process it started."""
        if self.proc.poll() is not None:
            return self.proc.returncode
        return stop_process_tree(self.proc, grace)
