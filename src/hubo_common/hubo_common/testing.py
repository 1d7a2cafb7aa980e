"""
Helpers for the suite's ROS integration tests: isolated DDS domains and node subprocesses.

Every test run keeps DDS on loopback (the suite's profile, :mod:`hubo_common.dds`) and uses its
own ROS_DOMAIN_ID, so parallel test runs never see each other.
"""

import contextlib
import importlib
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from . import dds


def isolate_ros_domain(domain_id):
    """
    Set the environment of this process (and its children) to a private DDS domain on loopback.

    The suite's DDS settings (:func:`hubo_common.dds.apply`: its loopback profile, or the
    stock LOCALHOST settings with ``HUBO_DDS=localhost``) and the domain ``domain_id``.

    Call before ``rclpy.init``. An externally set ``HUBO_TEST_DOMAIN_OFFSET`` shifts every id, so
    two whole test runs on one machine can be kept apart too.
    """
    offset = int(os.environ.get('HUBO_TEST_DOMAIN_OFFSET', '0'))
    os.environ['ROS_DOMAIN_ID'] = str(int(domain_id) + offset)
    dds.apply()
    return int(os.environ['ROS_DOMAIN_ID'])


DDS_ENVIRONMENT = ('ROS_DOMAIN_ID',) + dds.VARIABLES


@contextlib.contextmanager
def private_ros_domain(domain_id):
    """
    Run the ``with`` block on :func:`isolate_ros_domain` ``(domain_id)``; yield the id in use.

    The DDS variables of the environment (:data:`DDS_ENVIRONMENT`) are restored afterwards, so
    a test module with its own domain leaves the next module the domain it had.
    """
    saved = {key: os.environ.get(key) for key in DDS_ENVIRONMENT}
    try:
        yield isolate_ros_domain(domain_id)
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextlib.contextmanager
def client_node(name):
    """
    Run the ``with`` block with rclpy initialised and a node ``name`` on its own executor.

    Yields ``(node, executor)`` (a SingleThreadedExecutor on the default context); destroys the
    node and shuts rclpy down afterwards. Call after :func:`isolate_ros_domain`.
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    rclpy.init()
    node = rclpy.create_node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()


def child_env(module, extra_env=None):
    """
    Environment for a subprocess running ``module``: the same code as the test imports.

    Prepends the directory that holds the module's top-level package to PYTHONPATH, so a test
    run from the source tree starts the source version of the node, not a stale installed one.
    """
    env = dict(os.environ)
    top = Path(importlib.import_module(module.split('.')[0]).__file__).resolve()
    # A package's directory holds its __init__.py; a top-level module is a file of its own.
    root = str(top.parents[1] if top.name == '__init__.py' else top.parent)
    env['PYTHONPATH'] = os.pathsep.join(p for p in (root, env.get('PYTHONPATH', '')) if p)
    env['PYTHONUNBUFFERED'] = '1'
    env.update(extra_env or {})
    return env


@contextlib.contextmanager
def node_process(module, ros_args=(), extra_env=None, stop_timeout=10.0, args=()):
    """
    Run ``python -m module ARGS --ros-args ...`` for the duration of the ``with`` block.

    Yields the Popen object (stdout and stderr merged, text). On exit sends SIGTERM, waits
    ``stop_timeout`` seconds, then SIGKILL. The output is available as ``proc.output`` afterwards.
    """
    cmd = [sys.executable, '-m', module, *args]
    if ros_args:
        cmd += ['--ros-args', *ros_args]
    proc = subprocess.Popen(cmd, env=child_env(module, extra_env), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
        try:
            out, _ = proc.communicate(timeout=stop_timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, _ = proc.communicate()
        proc.output = out


def signal_while_running(module, signum, step, ready, ros_args=(), delay=0.0,
                         ready_timeout=30.0, stop_timeout=15.0):
    """
    Send ``signum`` to ``python -m module`` while it works; return the Popen once it exited.

    ``step()`` drives the test's side (spin, feed, call) throughout: until ``ready()`` (at most
    ``ready_timeout`` [s]; AssertionError otherwise), ``delay`` [s] more (to stop at different
    moments), and after the signal until the process exits (at most ``stop_timeout`` [s]). The
    result's ``stopped_code`` is its exit code (None: it did not exit in time), ``output`` what
    it printed.
    """
    with node_process(module, ros_args=ros_args) as proc:
        assert wait_for(ready, ready_timeout, step), f'{module} never got ready'
        wait_for(lambda: False, delay, step)
        proc.send_signal(signum)
        deadline = time.monotonic() + stop_timeout
        while proc.poll() is None and time.monotonic() < deadline:
            step()                        # the node's inputs and outputs go on meanwhile
        proc.stopped_code = proc.poll()
    return proc


def wait_for(predicate, timeout, spin=None, period=0.05):
    """Poll ``predicate`` (after ``spin()``, if given) until true or ``timeout`` [s] passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if spin is not None:
            spin()
        if predicate():
            return True
        if spin is None:
            time.sleep(period)
    return bool(predicate())


def find_child(parent_pid, node_name, timeout=5.0, not_pid=None):
    """
    Return the psutil process below ``parent_pid`` started as ROS node ``node_name``, or None.

    Matches ``__node:=NAME`` in the command line (how hubo-bringup starts its children); skips
    ``not_pid`` (the one that was just killed). Waits up to ``timeout`` [s]: a child just forked
    shows its command line only after exec.
    """
    import psutil
    deadline = time.monotonic() + timeout
    while True:
        try:
            for child in psutil.Process(parent_pid).children(recursive=True):
                try:
                    # Split again: a process title set with setproctitle (a promoted warm
                    # standby) reads back as one NUL-padded string.
                    words = ' '.join(child.cmdline()).split()
                    if f'__node:={node_name}' in words and child.pid != not_pid:
                        return child
                except psutil.Error:
                    pass
        except psutil.NoSuchProcess:
            return None
        if time.monotonic() > deadline:
            return None
        time.sleep(0.05)


def stop_process_tree(proc, grace=15.0):
    """
    Teardown of ``proc`` (a Popen) and of every process it started, by PID; return its exit code.

    Sends SIGINT if it still runs, waits ``grace`` [s], then SIGKILL; finally SIGKILLs every
    descendant that was alive before, so a failed test leaves no node behind.
    """
    import psutil
    try:
        tree = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        tree = []
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for child in tree:
        try:
            child.kill()
        except psutil.NoSuchProcess:
            pass
    return proc.returncode
