"""
System tests of the suite's DDS configuration (``hubo_common.dds``, its loopback profile).

- No DDS packet leaves loopback: the whole suite records a walk inside a network namespace made
  by this test that also has a veth link (to a second namespace of the test, with IPv6 off so
  the kernel itself sends nothing on it). Both veth ends' packet counters must not move during
  the run, while a stock ROS 2 client (LOCALHOST, no profile) in the same namespace uses the
  suite. A control shows that the counters see DDS: a stock ``SUBNET`` participant (multicast
  discovery) in that namespace makes them move.
- Stock clients still work: a client with plain ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and
  no profile (what a user's ``ros2`` CLI has) discovers the suite, calls its services and
  receives its streams.
"""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from hubo_bringup.bag import bag_summary
from hubo_bringup.testing import EntryScriptRun
from hubo_common import dds
from hubo_common.testing import child_env
from hubo_description import registry
from netns import Namespaces, Process, skip_reason
import pytest
from suite_run import domain, missing_nodes

DOMAIN_LOOPBACK, DOMAIN_STOCK_CLIENT = 22, 23
HERE = Path(__file__).resolve().parent
ADDRESS_A, ADDRESS_B, PREFIX = '10.231.1.1', '10.231.1.2', 30
COUNTERS = ('tx_packets', 'rx_packets')
WALK_TIMEOUT_S = 120.0       # bound on the whole recorded walk (it stops by itself)
PROBE_TIMEOUT_S = 20.0       # bound on the control's wait for its first packet on the veth


def _stock_env(discovery_range, domain_id):
    """ROS 2's stock settings (no profile), ``discovery_range``, on ``domain_id``."""
    env = child_env('hubo_common.testing')
    for key in dds.VARIABLES:
        env.pop(key, None)
    env.update({'ROS_AUTOMATIC_DISCOVERY_RANGE': discovery_range,
                'ROS_DOMAIN_ID': str(domain_id), 'RMW_IMPLEMENTATION': dds.FASTRTPS})
    return env


def _client(ns, env, host=None, listen=3.0):
    """Run netns_client.py (no motion of its own) in ``ns``; return (RESULT dict, output)."""
    cmd = [str(HERE / 'netns_client.py'), '--play', '', '--listen', str(listen)]
    if ns is None:
        proc = subprocess.run([sys.executable, *cmd], env=env, capture_output=True, text=True,
                              timeout=120)
        code, text = proc.returncode, proc.stdout + proc.stderr
    else:
        code, text = Process(ns, cmd, env, host=host).wait_done(120.0)
    lines = [line for line in text.splitlines() if line.startswith('RESULT ')]
    assert code == 0 and lines, text
    return json.loads(lines[-1][len('RESULT '):]), text


def _assert_client_used_the_suite(result, logs):
    assert result['solve_ik_found_s'] is not None, logs
    assert result['ik_success'], logs
    assert result['fk_success'] and result['fk_distance'] < 1e-5, logs
    assert result['joint_states'] > 100, (result, logs)
    assert result['torques'] > 100, (result, logs)
    assert result['torques_matched'] > 100, result


@pytest.fixture(scope='module')
def namespaces():
    """Namespace A (``lo`` and a veth, IPv6 off) and its veth peer B."""
    reason = skip_reason()
    if reason:
        pytest.skip(reason)
    spaces = Namespaces(f'{os.getpid()}_lo', ADDRESS_A, ADDRESS_B, PREFIX, 'hubo_la', 'hubo_lb')
    try:
        failure = spaces.create(ipv6=False)
        if failure:
            pytest.skip(failure)
        yield spaces
    finally:
        spaces.delete()


def _counters(spaces):
    return (spaces.counters(spaces.a, spaces.veth_a, COUNTERS)
            + spaces.counters(spaces.b, spaces.veth_b, COUNTERS))


def test_a_recorded_walk_sends_nothing_outside_loopback(namespaces, tmp_path, capsys):
    if missing_nodes():
        pytest.skip(f'node modules missing: {missing_nodes()}')
    domain_id = domain(DOMAIN_LOOPBACK)
    env = dict(dds.environment(child_env('hubo_bringup.main')), ROS_DOMAIN_ID=str(domain_id))
    bag = tmp_path / 'bag'
    before = _counters(namespaces)
    # The walk loops until the client is done (a stock client's discovery takes 0.5-2.5 s here:
    # a single pass could end before it has listened), then SIGINT stops the suite.
    suite = Process(namespaces.a, ['-m', 'hubo_bringup.main', '--motion', 'walk',
                                   '--record', str(bag), '--disturbance', '0.05'], env)
    try:
        suite.wait_line('playing walk:', 60.0)
        # A stock ROS 2 client joins the suite during the walk, in the same namespace.
        result, text = _client(namespaces.a, _stock_env('LOCALHOST', domain_id), host=suite)
        suite.proc.send_signal(signal.SIGINT)
        code, output = suite.wait_done(WALK_TIMEOUT_S)
    finally:
        suite.stop()
    after = _counters(namespaces)
    assert code == 0, suite.tail(40)
    assert 'stopped in' in output, suite.tail(40)
    _assert_client_used_the_suite(result, text)
    assert after == before, f'veth packets (tx, rx of A, tx, rx of B): {before} -> {after}'
    topics, _, _ = bag_summary(bag)
    # The streams were recorded: a second of each at least. (How many more depends on how long
    # the client took, not on the suite: a count of 500 failed once at 440 vibration states.)
    for topic in (registry.JOINT_STATES, registry.JOINT_TORQUES, registry.VIBRATION_STATE):
        assert topics.get(topic, (None, 0))[1] > 100, topics
    with capsys.disabled():
        print(f'\nloopback only: veth packet counters {before} -> {after} during a recorded '
              f'walk ({topics["/joint_states"][1]} /joint_states messages recorded); a stock '
              f'LOCALHOST client found /hubo/solve_ik after {result["solve_ik_found_s"]} s and '
              f'got {result["joint_states"]} joint states, {result["torques"]} torques')


def test_the_veth_counters_see_dds_that_leaves(namespaces):
    """
    Control: stock SUBNET discovery (multicast) from namespace A shows on the veth.

    It runs after the walk: the kernel repeats a closed multicast socket's IGMP leave report
    for a while, which would count against a run that followed.
    """
    before = _counters(namespaces)
    probe = Process(namespaces.a, ['-c', 'import rclpy, time; rclpy.init(); '
                                   'n = rclpy.create_node("subnet_probe"); time.sleep(60)'],
                    _stock_env('SUBNET', domain(DOMAIN_LOOPBACK)))
    try:
        deadline = time.monotonic() + PROBE_TIMEOUT_S
        while _counters(namespaces) == before and time.monotonic() < deadline:
            assert probe.proc.poll() is None, probe.tail()
            time.sleep(0.1)
        after = _counters(namespaces)
    finally:
        probe.stop()
    assert after[0] > before[0] and after[3] > before[3], (before, after)   # A sent, B got


def test_a_stock_localhost_client_uses_the_suite():
    if missing_nodes():
        pytest.skip(f'node modules missing: {missing_nodes()}')
    domain_id = domain(DOMAIN_STOCK_CLIENT)
    run = EntryScriptRun('--motion', 'walk', '--domain-id', str(domain_id), '--standbys', '0')
    try:
        assert run.wait_line('playing walk:', 60.0), run.text
        env = _stock_env('LOCALHOST', domain_id)
        assert 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env
        result, text = _client(None, env)
        assert run.proc.poll() is None, run.text
    finally:
        run.stop()
    _assert_client_used_the_suite(result, text)
