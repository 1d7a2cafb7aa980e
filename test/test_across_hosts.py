"""
System test: the suite split over two hosts, emulated by two network namespaces.

Two namespaces made by this test (``hubo_a_<pid>``, ``hubo_b_<pid>``) are joined by a veth pair
with the private addresses 10.231.0.1/30 (A) and 10.231.0.2/30 (B); each holds only ``lo`` and
its end of the veth, so no packet can leave them. Namespace A runs the kinematics and dynamics
nodes, namespace B the trajectory node and a client (``test/netns_client.py``). Discovery is
limited to the peer: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (Fast DDS: no multicast, unicast
discovery to 127.0.0.1 only) plus ``ROS_STATIC_PEERS=<the other namespace's address>``; the
SUBNET variant (multicast, confined to the veth) runs too, and so does the suite's own DDS
configuration (``profile``: host A through ``hubo-bringup --static-peers``, host B's processes
with ``python -m hubo_common.dds --static-peers``; under its ``SYSTEM_DEFAULT`` range rmw
ignores ROS_STATIC_PEERS, so the peer goes into a derived profile). Checked: the client in B finds
``/hubo/solve_ik`` and ``/hubo/compute_fk`` served in A and gets a correct answer (FK of the IK
answer equals the target); the dynamics node in A receives B's ``/joint_states`` and its
``/hubo/joint_torques`` reach the client in B (same stamps and positions as the samples); the
veth byte counters show that the data crossed the link (not shared memory); every node exits 0
on SIGTERM. Without the link (veth down) nothing is discovered.

Each emulated host also has its own hostname and ``/dev/shm`` (``unshare --uts --mount``; the
second process of a host joins with ``nsenter``), so Fast DDS shared memory works inside a host
but not between them, as on two machines. Host A is started first (see ``START_GAP_S``).

Needs root, ``ip`` (iproute2), ``unshare`` and ``nsenter`` (util-linux) and network namespaces;
skipped with the reason otherwise.
The namespaces are deleted in ``finally`` (deleting A removes the veth pair).
"""

import json
import os
from pathlib import Path
import shlex
import subprocess
import sys
import time

from netns import Namespaces, Process, skip_reason
import pytest

DOMAIN = 28
ADDRESS_A, ADDRESS_B, PREFIX = '10.231.0.1', '10.231.0.2', 30
LISTEN_S = 6.0             # [s] the client listens to the torque stream this long
CLIENT_TIMEOUT_S = 120.0   # [s] bound on the whole client run
MIN_TORQUES = 200          # 200 Hz /joint_states for 6 s gives about 1200
MIN_BYTES_PER_TORQUE = 300  # [B] a 12-joint JointState with effort is about 600 B on the wire
HERE = Path(__file__).resolve().parent
STARTUP_TIMEOUT_S = 30.0
# [s] host A's participants exist this long before host B's start. Measured here: when the
# client in B started while A's nodes were still starting, LOCALHOST + ROS_STATIC_PEERS
# discovery did not happen at all in 21 of 26 tries (12 s waits); A up first: 0 of 8 failed.
START_GAP_S = 1.0


def _env(peer, discovery_range, ns=None):
    """
    Environment of a process in namespace ``ns``: domain 28, discovery to ``peer`` only.

    ``discovery_range`` 'LOCALHOST' or 'SUBNET': ROS 2's stock settings with
    ``ROS_STATIC_PEERS``. 'profile': the suite's loopback profile with the peer added, as a user
    on that host gets it (``python -m hubo_common.dds --static-peers PEER`` run inside
    ``ns``, so the local address facing the peer is the namespace's own).
    """
    from hubo_common import dds
    from hubo_common.testing import child_env
    env = child_env('hubo_common.testing')
    for key in dds.VARIABLES:
        env.pop(key, None)
    env.update({'ROS_DOMAIN_ID': os.environ['ROS_DOMAIN_ID'],
                'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'})
    if discovery_range != 'profile':
        env.update({'ROS_AUTOMATIC_DISCOVERY_RANGE': discovery_range, 'ROS_STATIC_PEERS': peer})
        return env
    out = subprocess.run(['ip', 'netns', 'exec', ns, sys.executable, '-m', 'hubo_common.dds',
                          '--static-peers', peer], env=env, capture_output=True, text=True,
                         timeout=30, check=True).stdout
    for line in out.splitlines():
        key, _, value = line.removeprefix('export ').partition('=')
        env[key] = shlex.split(value)[0]
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT', out
    return env


@pytest.fixture(scope='module')
def domain():
    """Domain 28 for the processes in the namespaces; the environment is restored after."""
    from hubo_common.testing import private_ros_domain
    reason = skip_reason()
    if reason:
        pytest.skip(reason)
    with private_ros_domain(DOMAIN) as domain_id:
        yield domain_id


def _client(ns, env, host=None, listen=LISTEN_S, timeout=30.0):
    """Run netns_client.py in ``ns`` (on ``host``'s /dev/shm); return (RESULT dict, output)."""
    client = Process(ns, [str(HERE / 'netns_client.py'), '--listen', str(listen), '--timeout',
                          str(timeout)], env, host=host)
    code, text = client.wait_done(CLIENT_TIMEOUT_S)
    lines = [line for line in text.splitlines() if line.startswith('RESULT ')]
    assert code == 0 and lines, text
    return json.loads(lines[-1][len('RESULT '):]), text


@pytest.mark.parametrize('discovery_range', ['LOCALHOST', 'SUBNET', 'profile'])
def test_services_and_torques_cross_the_link(domain, discovery_range, capsys):
    spaces = Namespaces(f'{os.getpid()}_{discovery_range[0].lower()}', ADDRESS_A, ADDRESS_B,
                        PREFIX)
    procs = []
    try:
        failure = spaces.create()
        if failure:
            pytest.skip(failure)
        assert spaces.links(spaces.a) == sorted(['lo', spaces.veth_a])
        assert spaces.links(spaces.b) == sorted(['lo', spaces.veth_b])
        env_a = _env(ADDRESS_B, discovery_range, spaces.a)
        env_b = _env(ADDRESS_A, discovery_range, spaces.b)
        if discovery_range == 'profile':
            # Host A through the entry script: --static-peers gives its nodes the derived
            # profile (the nodes' output is prefixed; the line is the same).
            procs.append(Process(spaces.a, ['-m', 'hubo_bringup.main', '--only',
                                            'kinematics,dynamics', '--motion', 'none',
                                            '--standbys', '0', '--static-peers', ADDRESS_B],
                                 env_a))
            procs.append(procs[0])
        else:
            procs.append(Process(spaces.a, ['-m', 'hubo_kinematics.node'], env_a))
            procs.append(Process(spaces.a, ['-m', 'hubo_dynamics.node'], env_a, host=procs[0]))
        # Host A up before host B starts (see START_GAP_S).
        procs[0].wait_line('serving /hubo/compute_fk', STARTUP_TIMEOUT_S)
        time.sleep(START_GAP_S)
        procs.append(Process(spaces.b, ['-m', 'hubo_trajectory.node', '--ros-args', '-p',
                                        'initial_motion:=stand'], env_b))
        before = spaces.counters(spaces.a, spaces.veth_a)
        result, text = _client(spaces.b, env_b, host=procs[2])
        after = spaces.counters(spaces.a, spaces.veth_a)
        rx, tx = after[0] - before[0], after[1] - before[1]
        logs = text + '\n' + '\n'.join(p.tail() for p in procs)

        assert result['solve_ik_found_s'] is not None, logs
        assert result['ik_success'], logs
        assert result['fk_success'] and result['fk_distance'] < 1e-5, logs
        assert result['play'] and result['play'].startswith('playing swing'), logs
        assert result['joint_states'] > 0, logs
        assert result['torques'] >= MIN_TORQUES, (result, logs)
        assert result['torque_bad'] == 0, result
        # Torques belong to B's samples: same stamps and the very same positions; every torque
        # stamped inside the span of samples the client saw is one of them.
        assert result['torques_matched'] == result['torques_in_state_window'], result
        assert result['torques_matched'] >= MIN_TORQUES, result
        assert result['torque_position_match'] == result['torques_matched'], result
        assert result['torque_max_abs'] > 1.0, result         # gravity torques [N m]
        # Both streams crossed the veth: B -> A joint states, A -> B torques.
        assert tx >= MIN_BYTES_PER_TORQUE * result['torques'], (tx, result['torques'])
        assert rx >= MIN_BYTES_PER_TORQUE * result['torques'], (rx, result['torques'])
        codes = {p.name: p.stop() for p in dict.fromkeys(procs)}
        assert all(code == 0 for code in codes.values()), (codes, logs)
        with capsys.disabled():
            how = ("the suite's profile with the peer" if discovery_range == 'profile'
                   else f'{discovery_range} + ROS_STATIC_PEERS')
            print(f'\nacross hosts ({how}): services found '
                  f'after {result["solve_ik_found_s"]} s, first torque after '
                  f'{result["first_torque_s"]} s, IK/FK round trip error '
                  f'{result["fk_distance"]:.1e} m, {result["torques"]} torque messages in '
                  f'{LISTEN_S:g} s ({result["torques_matched"]} matched to B\'s '
                  f'{result["joint_states"]} samples; torques span '
                  f'{result.get("torque_span_s", 0):.2f} s of '
                  f'{result.get("state_span_s", 0):.2f} s,'
                  f' largest gap {result.get("torque_max_gap_s", 0) * 1e3:.1f} ms), '
                  f'veth A: {tx} B sent, {rx} B received')
    finally:
        for p in procs:
            p.stop()
        spaces.delete()


def test_no_link_no_discovery(domain):
    """Control: with the veth down, the client in B finds no service of A."""
    spaces = Namespaces(f'{os.getpid()}_down', ADDRESS_A, ADDRESS_B, PREFIX)
    procs = []
    try:
        failure = spaces.create(link_up=False)
        if failure:
            pytest.skip(failure)
        procs.append(Process(spaces.a, ['-m', 'hubo_kinematics.node'],
                             _env(ADDRESS_B, 'LOCALHOST')))
        procs[0].wait_line('serving /hubo/compute_fk', STARTUP_TIMEOUT_S)
        time.sleep(START_GAP_S)
        result, text = _client(spaces.b, _env(ADDRESS_A, 'LOCALHOST'), listen=0.5,
                               timeout=5.0)
        assert result['solve_ik_found_s'] is None, text
        assert procs[0].proc.poll() is None, procs[0].tail()
    finally:
        for p in procs:
            p.stop()
        spaces.delete()
