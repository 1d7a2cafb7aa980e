"""
A warm standby stops as cleanly as a node: waiting, and after it became a streaming node.

The standby (``python -m hubo_bringup.standby``) installs the suite's stop handlers itself and
initialises rclpy before it becomes a node (``run_node``'s ``placeholder`` hook), so it must
behave as a node started cold: SIGINT or SIGTERM give exit code 0 and no output line with
'FATAL', 'Traceback' or 'Exception in' (hubo_common.shutdown.UNCLEAN_MARKS). Here it
becomes the vibration node streaming its state at 1 kHz (a timer callback that publishes, as
in the stop that was seen unclean), and gets the signal while it streams; each signal REPEATS
times (the unclean stop was intermittent).
"""

import json
import signal
import subprocess
import sys
import time

from hubo_common.ros import STREAM_QOS
from hubo_common.shutdown import unclean_lines
from hubo_common.testing import child_env, client_node, wait_for
from hubo_description import registry
import pytest
from sensor_msgs.msg import JointState

REPEATS = 3
STOP_TIMEOUT_S = 15.0
NODE_CMD = [sys.executable, '-m', 'hubo_vibration.node', '--ros-args', '-r',
            '__node:=hubo_vibration', '-p', 'publish_rate:=1000.0']
SIGNALS = pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM],
                                  ids=['SIGINT', 'SIGTERM'])


@pytest.fixture(scope='module')
def ros():
    with client_node('standby_shutdown_probe') as (node, executor):
        yield node, executor


def start_standby():
    return subprocess.Popen(
        [sys.executable, '-m', 'hubo_bringup.standby', '--preload', 'hubo_vibration.node',
         '--expect', ''], env=child_env('hubo_bringup.standby'), stdin=subprocess.PIPE,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish(proc, signum, busy):
    """Send ``signum``; call ``busy()`` until ``proc`` exits; return (exit code, output)."""
    proc.send_signal(signum)
    deadline = time.monotonic() + STOP_TIMEOUT_S
    while proc.poll() is None and time.monotonic() < deadline:
        busy()
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    return proc.returncode, proc.stdout.read()


@pytest.mark.parametrize('repeat', range(REPEATS))
@SIGNALS
def test_a_standby_that_became_a_streaming_node_stops_cleanly(ros, signum, repeat):
    node, executor = ros
    got = []
    sub = node.create_subscription(JointState, registry.VIBRATION_STATE, got.append,
                                   STREAM_QOS)
    spin = lambda: executor.spin_once(timeout_sec=0.01)  # noqa: E731
    proc = start_standby()
    try:
        first = proc.stdout.readline()
        assert first.startswith('standby waiting'), first
        proc.stdin.write(json.dumps({'cmd': NODE_CMD}) + '\n')
        proc.stdin.close()
        assert wait_for(lambda: len(got) > 200, 30.0, spin), 'no /hubo/vibration/state'
        wait_for(lambda: False, 0.1 * repeat, spin)           # stop at different moments
        code, out = finish(proc, signum, spin)
    finally:
        node.destroy_subscription(sub)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    out = first + out
    assert code == 0, out
    assert unclean_lines(out) == [], out
    assert 'loop stats: steps=' in out, out     # destroyed as a node, on the clean path


@SIGNALS
def test_a_waiting_standby_stops_cleanly(signum):
    proc = start_standby()
    try:
        first = proc.stdout.readline()
        assert first.startswith('standby waiting'), first
        code, out = finish(proc, signum, lambda: time.sleep(0.01))
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert code == 0, first + out
    assert unclean_lines(first + out) == [], first + out


@SIGNALS
def test_a_standby_stopped_while_it_imports_exits_at_once(tmp_path, signum):
    """A stop during the preload (seconds on a slow VM) exits at once: code 0, nothing said."""
    (tmp_path / 'slow_import_probe.py').write_text(
        'import sys, time\nprint("importing", flush=True)\ntime.sleep(30.0)\n')
    env = child_env('hubo_bringup.standby')
    env['PYTHONPATH'] = f'{tmp_path}:{env["PYTHONPATH"]}'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'hubo_bringup.standby', '--preload', 'slow_import_probe'],
        env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True)
    try:
        assert proc.stdout.readline().strip() == 'importing'
        t_signal = time.monotonic()
        proc.send_signal(signum)
        code = proc.wait(timeout=STOP_TIMEOUT_S)
        took = time.monotonic() - t_signal
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    rest = proc.stdout.read()
    assert code == 0 and rest == '', (code, rest)
    assert took < 2.0, took      # the supervisor's kill timeout; the import had 30 s left
