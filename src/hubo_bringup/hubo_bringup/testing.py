"""
Test harness of the entry script, for the bringup tests, the system tests and the benches.

It lives with the entry script it runs; the generic helpers (domains, node processes, process
trees) are :mod:`hubo_common.testing`.
"""

import re
import signal
import subprocess
import sys
import threading
import time

from hubo_common import dds
from hubo_common.testing import find_child, stop_process_tree

ENTRY_MODULE = 'hubo_bringup.main'


class EntryScriptRun:
    """
    ``python -m hubo_bringup.main ARGS`` as a process, every output line kept with its wall time.

    The one runner of the entry script for the bringup tests, the system tests and
    ``bench/_faults.py``. ``lines`` holds the output lines (text), ``times`` their
    ``time.time()`` [s]. The environment is this process's (or ``env``) with the suite's DDS
    settings (:func:`hubo_common.dds.environment`) and unbuffered output; the caller has
    isolated the domain (or passes ``--domain-id``).
    """

    def __init__(self, *args, env=None):
        env = dict(dds.environment(env), PYTHONUNBUFFERED='1')
        self.proc = subprocess.Popen([sys.executable, '-m', ENTRY_MODULE, *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, env=env)
        self.lines, self.times = [], []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.times.append(time.time())
            self.lines.append(line.rstrip('\n'))

    def timed_lines(self):
        """``[(wall time [s], line), ...]`` printed so far."""
        return list(zip(list(self.times), list(self.lines)))

    @property
    def text(self):
        """Everything printed so far."""
        return '\n'.join(list(self.lines))

    def wait_line(self, text, timeout):
        """Wait up to ``timeout`` [s] for a line containing ``text``; True if one came."""
        return self.wait_for(re.escape(text), timeout) is not None

    def find(self, pattern, after=0.0):
        """Wall time [s] of the first line matching regex ``pattern`` at or after ``after``."""
        rx = re.compile(pattern)
        return next((t for t, line in self.timed_lines() if t >= after and rx.search(line)),
                    None)

    def wait_for(self, pattern, timeout, after=0.0):
        """Wait up to ``timeout`` [s] for a line matching ``pattern``; its time [s] or None."""
        deadline = time.monotonic() + timeout
        while True:
            t = self.find(pattern, after)
            if t is not None or time.monotonic() > deadline:
                return t
            if self.proc.poll() is not None:
                time.sleep(0.2)
                return self.find(pattern, after)
            time.sleep(0.02)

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

    def interrupt(self, timeout=30.0):
        """SIGINT the entry script; return (exit code or None, seconds it took to exit)."""
        t0 = time.monotonic()
        self.proc.send_signal(signal.SIGINT)
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            code = None
        took = time.monotonic() - t0
        self.reader.join(timeout=2.0)
        return code, took

    def stop(self, grace=15.0):
        """Teardown: SIGINT, then SIGKILL of the entry script and every process it started."""
        code = stop_process_tree(self.proc, grace)
        self.reader.join(timeout=2.0)
        return code
