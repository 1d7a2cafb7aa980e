"""
System test: the suite split over two hosts, emulated by two network namespaces.

Two namespaces made by this test (``hubo_a_<pid>``, ``hubo_b_<pid>``) are joined by a veth pair
with the private addresses 10.231.0.1/30 (A) and 10.231.0.2/30 (B); each holds only ``lo`` and
its end of the veth, so no packet can leave them. Namespace A runs the kinematics and dynamics
nodes, namespace B the trajectory node and a client (``test/netns_client.py``). Discovery is
limited to the peer: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (Fast DDS: no multicast, unicast
discovery to 127.0.0.1 only) plus ``ROS_STATIC_PEERS=<the other namespace's address>``; the
SUBNET variant (multicast, confined to the veth) runs too. Checked: the client in B finds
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

import contextlib
import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest

DOMAIN = 28
ADDRESS_A, ADDRESS_B, PREFIX = '10.231.0.1', '10.231.0.2', 30
VETH_A, VETH_B = 'hubo_va', 'hubo_vb'
LISTEN_S = 6.0             # [s] the client listens to the torque stream this long
CLIENT_TIMEOUT_S = 120.0   # [s] bound on the whole client run
STOP_TIMEOUT_S = 10.0
MIN_TORQUES = 200          # 200 Hz /joint_states for 6 s gives about 1200
MIN_BYTES_PER_TORQUE = 300  # [B] a 12-joint JointState with effort is about 600 B on the wire
HERE = Path(__file__).resolve().parent
PRIVATE_HOSTS = True       # own /dev/shm and hostname per emulated host
STARTUP_TIMEOUT_S = 30.0
# [s] host A's participants exist this long before host B's start. Measured here: when the
# client in B started while A's nodes were still starting, LOCALHOST + ROS_STATIC_PEERS
# discovery did not happen at all in 21 of 26 tries (12 s waits); A up first: 0 of 8 failed.
START_GAP_S = 1.0


def _ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, timeout=30,
                          check=check)


def _skip_reason():
    if os.name != 'posix' or os.geteuid() != 0:
        return 'needs root to create network namespaces (ip netns)'
    for tool, package in (('ip', 'iproute2'), ('unshare', 'util-linux'),
                          ('nsenter', 'util-linux')):
        if shutil.which(tool) is None:
            return f'needs {tool} ({package}) for the emulated hosts'
    return None


class Namespaces:
    """Two namespaces joined by a veth pair; ``up`` brings addresses and links up."""

    def __init__(self, tag):
        self.a, self.b = f'hubo_a_{tag}', f'hubo_b_{tag}'
        self.made = []

    def create(self, link_up=True):
        for ns in (self.a, self.b):
            result = _ip('netns', 'add', ns, check=False)
            if result.returncode != 0:
                return f'ip netns add {ns} failed: {result.stderr.strip()}'
            self.made.append(ns)
        # The veth is created inside A with its peer inside B: it never exists in the root
        # namespace, and its addresses are set inside the namespaces only.
        _ip('-n', self.a, 'link', 'add', VETH_A, 'type', 'veth', 'peer', 'name', VETH_B,
            'netns', self.b)
        _ip('-n', self.a, 'addr', 'add', f'{ADDRESS_A}/{PREFIX}', 'dev', VETH_A)
        _ip('-n', self.b, 'addr', 'add', f'{ADDRESS_B}/{PREFIX}', 'dev', VETH_B)
        for ns, dev in ((self.a, VETH_A), (self.b, VETH_B)):
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            if link_up:
                _ip('-n', ns, 'link', 'set', dev, 'up')
        return None

    def links(self, ns):
        """Interface names in ``ns``."""
        lines = _ip('-n', ns, '-o', 'link', 'show').stdout.splitlines()
        return sorted(line.split(':')[1].strip().split('@')[0] for line in lines)

    def counters(self, ns, dev):
        """(rx_bytes, tx_bytes) of ``dev`` in ``ns``."""
        out = []
        for kind in ('rx_bytes', 'tx_bytes'):
            result = subprocess.run(['ip', 'netns', 'exec', ns, 'cat',
                                     f'/sys/class/net/{dev}/statistics/{kind}'],
                                    capture_output=True, text=True, timeout=30, check=True)
            out.append(int(result.stdout))
        return tuple(out)

    def delete(self):
        for ns in reversed(self.made):
            _ip('netns', 'del', ns, check=False)
        self.made = []


def _env(peer, discovery_range):
    """Environment of a process in a namespace: domain 28, discovery to ``peer`` only."""
    from hubo_kinematics.testing import child_env
    env = child_env('hubo_kinematics.testing')
    env.update({'ROS_DOMAIN_ID': os.environ['ROS_DOMAIN_ID'],
                'ROS_AUTOMATIC_DISCOVERY_RANGE': discovery_range,
                'ROS_STATIC_PEERS': peer, 'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'})
    env.pop('ROS_LOCALHOST_ONLY', None)
    env.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)
    env.pop('FASTDDS_DEFAULT_PROFILES_FILE', None)
    return env


class Process:
    """
    A program in namespace ``ns`` with its own /dev/shm (one per emulated host); output drained.

    ``host=None``: ``ip netns exec NS unshare --mount sh -c 'mount tmpfs /dev/shm; exec ...'``,
    the first process of a host: a private mount namespace with a fresh /dev/shm, so Fast DDS
    shared memory works inside the host but never between the two hosts (as on two machines;
    a shared /dev/shm would let the two hosts' participants of equal id open the same
    shared-memory ports). ``host=<Process>``: ``nsenter`` into that process's network and mount
    namespaces. Every step execs, so the pid is python's and SIGTERM reaches the node.
    """

    def __init__(self, ns, args, env, host=None, capture=True):
        self.name = f'{args[1] if args[0] == "-m" else Path(args[0]).name} in {ns}'
        if not PRIVATE_HOSTS:
            cmd = ['ip', 'netns', 'exec', ns, sys.executable, *args]
        elif host is None:
            cmd = ['ip', 'netns', 'exec', ns, 'unshare', '--mount', '--uts', '--propagation',
                   'private', 'sh', '-c',
                   f'hostname {ns.replace("_", "-")} && mount -t tmpfs -o size=256m '
                   'hubo_shm /dev/shm && exec "$0" "$@"', sys.executable, *args]
        else:
            host.wait_exec()                 # nsenter needs the host's namespaces in place
            cmd = ['nsenter', '-t', str(host.proc.pid), '-m', '-u', '-n', sys.executable, *args]
        self.proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.lines = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def wait_exec(self, timeout=10.0):
        """Wait until the process is python (namespaces entered, /dev/shm mounted)."""
        python = os.path.realpath(sys.executable)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with contextlib.suppress(OSError):
                if os.path.realpath(f'/proc/{self.proc.pid}/exe') == python:
                    return
            assert self.proc.poll() is None, self.tail()
            time.sleep(0.02)
        raise AssertionError(f'{self.name} did not start within {timeout} s')

    def wait_line(self, text, timeout):
        """Wait until a line of the output contains ``text``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in list(self.lines)):
                return
            assert self.proc.poll() is None, self.tail()
            time.sleep(0.05)
        raise AssertionError(f'{self.name}: no {text!r} within {timeout} s\n{self.tail()}')

    def wait_done(self, timeout):
        """Wait for a program that ends by itself; return (exit code, output)."""
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            code = self.stop()
        self.reader.join(timeout=5.0)
        return code, '\n'.join(self.lines)

    def _read(self):
        with contextlib.suppress(ValueError, OSError):
            for line in self.proc.stdout:
                self.lines.append(line.rstrip('\n')[:100_000])

    def stop(self):
        """SIGTERM (``ip netns exec`` execs the program: the pid is python's), else SIGKILL."""
        code = self.proc.poll()
        if code is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                code = self.proc.wait(timeout=STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                code = 'killed after SIGTERM timeout'
        self.reader.join(timeout=5.0)
        return code

    def tail(self, n=15):
        return f'--- {self.name} ---\n' + '\n'.join(self.lines[-n:])


@pytest.fixture(scope='module')
def domain():
    """Domain 28 for the processes in the namespaces; the environment is restored after."""
    from hubo_kinematics.testing import private_ros_domain
    reason = _skip_reason()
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


@pytest.mark.parametrize('discovery_range', ['LOCALHOST', 'SUBNET'])
def test_services_and_torques_cross_the_link(domain, discovery_range, capsys):
    spaces = Namespaces(f'{os.getpid()}_{discovery_range[0].lower()}')
    procs = []
    try:
        failure = spaces.create()
        if failure:
            pytest.skip(failure)
        assert spaces.links(spaces.a) == sorted(['lo', VETH_A])
        assert spaces.links(spaces.b) == sorted(['lo', VETH_B])
        env_a = _env(ADDRESS_B, discovery_range)
        env_b = _env(ADDRESS_A, discovery_range)
        procs.append(Process(spaces.a, ['-m', 'hubo_kinematics.node'], env_a))
        procs.append(Process(spaces.a, ['-m', 'hubo_dynamics.node'], env_a, host=procs[0]))
        # Host A up before host B starts (see START_GAP_S).
        procs[0].wait_line('serving /hubo/compute_fk', STARTUP_TIMEOUT_S)
        time.sleep(START_GAP_S)
        procs.append(Process(spaces.b, ['-m', 'hubo_trajectory.node', '--ros-args', '-p',
                                        'initial_motion:=stand'], env_b))
        before = spaces.counters(spaces.a, VETH_A)
        result, text = _client(spaces.b, env_b, host=procs[2])
        after = spaces.counters(spaces.a, VETH_A)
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
        codes = {p.name: p.stop() for p in procs}
        assert all(code == 0 for code in codes.values()), (codes, logs)
        with capsys.disabled():
            print(f'\nacross hosts ({discovery_range} + ROS_STATIC_PEERS): services found '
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
    spaces = Namespaces(f'{os.getpid()}_down')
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
