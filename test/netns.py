"""
Emulated hosts for the system tests: network namespaces joined by a veth pair, processes in them.

The namespaces and their links are made by the test itself (``ip netns``), inside this machine:
each holds only ``lo`` and its end of the veth, so no packet can leave them. Needs root, ``ip``
(iproute2), ``unshare`` and ``nsenter`` (util-linux); :func:`skip_reason` says what is missing.
"""

import contextlib
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import threading
import time

STOP_TIMEOUT_S = 10.0
PRIVATE_HOSTS = True       # own /dev/shm and hostname per emulated host


def ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, timeout=30,
                          check=check)


def skip_reason():
    if os.name != 'posix' or os.geteuid() != 0:
        return 'needs root to create network namespaces (ip netns)'
    for tool, package in (('ip', 'iproute2'), ('unshare', 'util-linux'),
                          ('nsenter', 'util-linux')):
        if shutil.which(tool) is None:
            return f'needs {tool} ({package}) for the emulated hosts'
    return None


class Namespaces:
    """Two namespaces joined by a veth pair; ``up`` brings addresses and links up."""

    def __init__(self, tag, address_a='10.231.0.1', address_b='10.231.0.2', prefix=30,
                 veth_a='hubo_va', veth_b='hubo_vb'):
        self.a, self.b = f'hubo_a_{tag}', f'hubo_b_{tag}'
        self.address_a, self.address_b, self.prefix = address_a, address_b, prefix
        self.veth_a, self.veth_b = veth_a, veth_b
        self.made = []

    def create(self, link_up=True, ipv6=True):
        """
        Make both namespaces and the veth pair; None, or why it failed.

        ``ipv6=False`` switches IPv6 off on the veth before it comes up: the kernel then sends
        nothing of its own on it (no router solicitation, no duplicate address detection), so
        its packet counters count only what programs send.
        """
        for ns in (self.a, self.b):
            result = ip('netns', 'add', ns, check=False)
            if result.returncode != 0:
                return f'ip netns add {ns} failed: {result.stderr.strip()}'
            self.made.append(ns)
        # The veth is created inside A with its peer inside B: it never exists in the root
        # namespace, and its addresses are set inside the namespaces only.
        ip('-n', self.a, 'link', 'add', self.veth_a, 'type', 'veth', 'peer', 'name',
           self.veth_b, 'netns', self.b)
        ip('-n', self.a, 'addr', 'add', f'{self.address_a}/{self.prefix}', 'dev', self.veth_a)
        ip('-n', self.b, 'addr', 'add', f'{self.address_b}/{self.prefix}', 'dev', self.veth_b)
        for ns, dev in ((self.a, self.veth_a), (self.b, self.veth_b)):
            if not ipv6:
                subprocess.run(['ip', 'netns', 'exec', ns, 'sysctl', '-q', '-w',
                                f'net.ipv6.conf.{dev}.disable_ipv6=1'], capture_output=True,
                               text=True, timeout=30, check=True)
            ip('-n', ns, 'link', 'set', 'lo', 'up')
            if link_up:
                ip('-n', ns, 'link', 'set', dev, 'up')
        return None

    def links(self, ns):
        """Interface names in ``ns``."""
        lines = ip('-n', ns, '-o', 'link', 'show').stdout.splitlines()
        return sorted(line.split(':')[1].strip().split('@')[0] for line in lines)

    def counters(self, ns, dev, kinds=('rx_bytes', 'tx_bytes')):
        """Statistics ``kinds`` of ``dev`` in ``ns`` (default (rx_bytes, tx_bytes))."""
        out = []
        for kind in kinds:
            result = subprocess.run(['ip', 'netns', 'exec', ns, 'cat',
                                     f'/sys/class/net/{dev}/statistics/{kind}'],
                                    capture_output=True, text=True, timeout=30, check=True)
            out.append(int(result.stdout))
        return tuple(out)

    def delete(self):
        for ns in reversed(self.made):
            ip('netns', 'del', ns, check=False)
        self.made = []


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
