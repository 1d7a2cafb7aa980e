"""
The node as a process stops cleanly on SIGINT and on SIGTERM while it answers calls.

This test keeps /hubo/compute_fk and /hubo/solve_ik calls in flight, and keeps sending them
after the signal. Clean: exit code 0 and no output line with 'FATAL', 'Traceback' or
'Exception in' (hubo_kinematics.shutdown.UNCLEAN_MARKS). A stop used to be intermittently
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
from hubo_interfaces.srv import ComputeFK, SolveIK
from hubo_kinematics.ros_common import SERVICE_QOS
from hubo_kinematics.shutdown import unclean_lines
from hubo_kinematics.testing import child_env, client_node, node_process, wait_for
import pytest

REPEATS = 3
STOP_TIMEOUT_S = 15.0
IN_FLIGHT = 4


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
    clients = (node.create_client(ComputeFK, '/hubo/compute_fk', qos_profile=SERVICE_QOS),
               node.create_client(SolveIK, '/hubo/solve_ik', qos_profile=SERVICE_QOS))
    reqs = requests()
    pending, answered = [], []

    def call():
        for future in [f for f in pending if f.done()]:
            pending.remove(future)
            answered.append(future.result().success)
        while len(pending) < IN_FLIGHT:
            pending.append(clients[len(answered) % 2].call_async(reqs[len(answered) % 2]))
        executor.spin_once(timeout_sec=0.005)

    try:
        with node_process('hubo_kinematics.node') as proc:
            assert wait_for(lambda: all(c.service_is_ready() for c in clients), 30.0,
                            lambda: executor.spin_once(timeout_sec=0.05))
            assert wait_for(lambda: len(answered) > 100, 30.0, call), 'no answers'
            wait_for(lambda: False, 0.05 * repeat, call)       # stop at different moments
            proc.send_signal(signum)
            deadline = time.monotonic() + STOP_TIMEOUT_S
            while proc.poll() is None and time.monotonic() < deadline:
                call()
            code = proc.poll()
    finally:
        for client in clients:
            for future in pending:
                client.remove_pending_request(future)
            node.destroy_client(client)
    assert all(answered)
    assert code == 0, proc.output
    assert unclean_lines(proc.output) == [], proc.output


STOP_SCRIPT = textwrap.dedent("""
    import os, signal, threading, time
    from hubo_kinematics import shutdown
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
                          env=child_env('hubo_kinematics.shutdown'), capture_output=True,
                          text=True, timeout=30.0)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith('requested True True in '), proc.stdout
    assert unclean_lines(proc.stdout + proc.stderr) == []
