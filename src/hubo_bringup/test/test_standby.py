"""The warm standby over DDS: it becomes the kinematics node, with that node's ROS arguments."""

import json
import signal
import subprocess
import sys
import time

from hubo_bringup.standby import parse_command
from hubo_common.ros import SERVICE_QOS
from hubo_common.testing import child_env, client_node, wait_for
from hubo_description import registry
from hubo_interfaces.srv import ComputeFK
import psutil
import pytest
from rclpy.parameter_client import AsyncParameterClient

NODE_CMD = [sys.executable, '-m', 'hubo_kinematics.node', '--ros-args', '-r',
            '__node:=hubo_kinematics', '-p', 'paper_steps:=123']


@pytest.fixture
def ros():
    with client_node('standby_test') as (node, executor):
        yield node, executor


def start_standby(expect='standby_test'):
    return subprocess.Popen(
        [sys.executable, '-m', 'hubo_bringup.standby', '--preload', 'hubo_kinematics.node',
         '--expect', expect], env=child_env('hubo_bringup.standby'), stdin=subprocess.PIPE,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def read_until(proc, text, timeout):
    """Lines of ``proc`` up to the first containing ``text`` (a thread-free, blocking read)."""
    lines, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError(f'no {text!r} in {lines}')


def test_parse_command():
    assert parse_command(json.dumps({'cmd': NODE_CMD})) == (
        'hubo_kinematics.node', ['hubo_kinematics.node'] + NODE_CMD[3:])
    assert parse_command('{"cmd": ["/bin/echo", "x"]}') == (None, ['/bin/echo', 'x'])


def test_standby_becomes_the_node_it_is_told(ros):
    node, executor = ros
    spin = lambda: executor.spin_once(timeout_sec=0.05)  # noqa: E731
    proc = start_standby()
    try:
        ready = read_until(proc, 'standby waiting', 30.0)[-1]
        assert f'pid {proc.pid}' in ready and 'not seen' not in ready, ready
        names = lambda: {n for n, _ in node.get_node_names_and_namespaces()}  # noqa: E731
        placeholder = f'_hubo_standby_{proc.pid}'
        assert wait_for(lambda: placeholder in names(), 10.0, spin), names()
        client = node.create_client(ComputeFK, registry.COMPUTE_FK, qos_profile=SERVICE_QOS)
        proc.stdin.write(json.dumps({'cmd': NODE_CMD}) + '\n')
        proc.stdin.close()
        t_sent = time.monotonic()
        assert wait_for(client.service_is_ready, 20.0, spin)
        future = client.call_async(ComputeFK.Request(leg='left', joint_positions=[0.0] * 6))
        assert wait_for(future.done, 10.0, spin)
        answered = time.monotonic() - t_sent
        assert future.result().success, future.result().message
        # Same process, now titled as the node; the placeholder node is gone.
        assert '__node:=hubo_kinematics' in psutil.Process(proc.pid).cmdline()
        assert proc.poll() is None
        assert wait_for(lambda: placeholder not in names(), 10.0, spin), names()
        assert 'hubo_kinematics' in names()
        # The node got its command line's ROS arguments (-p paper_steps:=123).
        params = AsyncParameterClient(node, 'hubo_kinematics')
        assert wait_for(lambda: params.services_are_ready(), 10.0, spin)
        got = params.get_parameters(['paper_steps'])
        assert wait_for(got.done, 10.0, spin)
        assert got.result().values[0].integer_value == 123
        print(f'standby: FK answered {answered * 1e3:.0f} ms after the promotion line')
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=15.0) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize('how', ['eof', 'sigint', 'sigterm'])
def test_a_waiting_standby_exits_cleanly(how):
    proc = start_standby(expect='')
    try:
        read_until(proc, 'standby waiting', 30.0)
        if how == 'eof':
            proc.stdin.close()
        else:
            proc.send_signal(signal.SIGINT if how == 'sigint' else signal.SIGTERM)
        assert proc.wait(timeout=10.0) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
