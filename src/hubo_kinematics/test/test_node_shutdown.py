"""
The node as a process stops cleanly on SIGINT and on SIGTERM while it answers calls.

This test keeps /hubo/compute_fk and /hubo/solve_ik calls in flight, and keeps sending them
after the signal. Clean: exit code 0 and no output line with 'FATAL', 'Traceback' or
'Exception in' (hubo_common.shutdown.UNCLEAN_MARKS). A stop used to be intermittently
unclean (rclpy's signal handler shut the context down under running callbacks), so every signal
is tried REPEATS times. Also the stop request module on its own (a process of its own: the
handlers belong to the main thread of that process).
"""

import signal
import subprocess
import sys
import textwrap
import time

from geometry_msgs.msg import PointStamped
from hubo_common.ros import SERVICE_QOS
from hubo_common.shutdown import unclean_lines
from hubo_common.testing import child_env, client_node, signal_while_running
from hubo_description import registry
from hubo_interfaces.srv import ComputeFK, SolveIK
import pytest

REPEATS = 3
STOP_TIMEOUT_S = 15.0
IN_FLIGHT = 4
RESEND_S = 1.0        # [s] a request unanswered this long is withdrawn and sent again


@pytest.fixture(scope='module')
def ros():
    with client_node('kinematics_shutdown_probe') as (node, executor):
        yield node, executor


def requests():
    target = PointStamped()
    target.header.frame_id = 'base_link'
    target.point.x, target.point.y, target.point.z = 0.1, -0.15, -1.1
    return (ComputeFK.Request(leg='left', joint_positions=[0.0, 0.0, 0.0, 0.5, -0.5, 0.0]),
            SolveIK.Request(leg='right', target=target))


@pytest.mark.parametrize('repeat', range(REPEATS))
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_while_serving_stops_the_node_cleanly(ros, signum, repeat):
    node, executor = ros
    clients = (node.create_client(ComputeFK, registry.COMPUTE_FK, qos_profile=SERVICE_QOS),
               node.create_client(SolveIK, registry.SOLVE_IK, qos_profile=SERVICE_QOS))
    reqs = requests()
    pending, answered = [], []

    def call():
        if not all(c.service_is_ready() for c in clients):   # not before both are matched
            executor.spin_once(timeout_sec=0.05)
            return
        now = time.monotonic()
        for entry in list(pending):
            client, future, sent = entry
            if future.done():
                pending.remove(entry)
                answered.append(future.result().success)
            elif now - sent > RESEND_S:
                # "Ready" is this side's view: the first answers can be lost while the node's
                # reply writer has not matched this client yet. Asked again, not counted.
                client.remove_pending_request(future)
                pending.remove(entry)
        while len(pending) < IN_FLIGHT:
            k = len(answered) % 2
            pending.append((clients[k], clients[k].call_async(reqs[k]), now))
        executor.spin_once(timeout_sec=0.005)

    try:
        proc = signal_while_running('hubo_kinematics.node', signum, call,
                                    lambda: len(answered) > 100,
                                    delay=0.05 * repeat, stop_timeout=STOP_TIMEOUT_S)
    finally:
        for client, future, _ in pending:
            client.remove_pending_request(future)
        for client in clients:
            node.destroy_client(client)
    assert all(answered)
    assert proc.stopped_code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output


STOP_SCRIPT = textwrap.dedent("""
    import os, signal, threading, time
    from hubo_common import shutdown
    assert shutdown.install() and shutdown.install() and not shutdown.requested()
    woken = threading.Event()
    shutdown.add_wake_hook(woken.set)
    t0 = time.monotonic()
    os.kill(os.getpid(), signal.{name})
    # The hook runs in the wakeup thread, also while the main thread is busy in C code.
    assert woken.wait(5.0)
    print('requested', shutdown.requested(), shutdown.stop_signal() == signal.{name},
          'in %.3f s' % (time.monotonic() - t0), flush=True)
""")


@pytest.mark.parametrize('name', ['SIGINT', 'SIGTERM'])
def test_a_signal_only_requests_the_stop_and_wakes_the_hooks(name):
    proc = subprocess.run([sys.executable, '-c', STOP_SCRIPT.format(name=name)],
                          env=child_env('hubo_common.shutdown'), capture_output=True,
                          text=True, timeout=30.0)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith('requested True True in '), proc.stdout
    assert unclean_lines(proc.stdout + proc.stderr) == []
