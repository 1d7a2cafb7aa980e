"""
Process supervision for the suite: start, prefix output, restart with backoff, stop cleanly.

Pure Python (no rclpy): what ``ros2 launch`` does for a list of processes, reduced to what the
suite needs. Each child runs in its own session (process group), so a Ctrl-C on the terminal
reaches only the supervisor, which forwards it; every child is stopped in stages:

1. the forwarded signal (SIGINT or SIGTERM), then ``stop_timeout`` [s] of grace;
2. SIGTERM, then ``kill_timeout`` [s];
3. SIGKILL.

A child that exits while the suite runs is restarted after a backoff that doubles with every
consecutive failure (``backoff_initial`` .. ``backoff_max`` [s]); a child that ran for at least
``stable_after`` [s] counts as healthy again (its backoff and failure count reset). After
``max_restarts`` consecutive failures the child has failed for good: the supervisor stops the
suite and :meth:`Supervisor.exit_code` is 1. On Linux every child gets SIGTERM should the
supervisor itself die (``prctl(PR_SET_PDEATHSIG)``), so no node outlives it.

With a ``standby`` spec the supervisor also keeps ``standby_count`` warm standby processes
(:mod:`hubo_bringup.standby`): a child whose spec is ``warm`` is restarted by handing its command
line to a standby (one JSON line on its stdin) instead of spawning it cold, which saves the
imports and, above all, the DDS discovery of a new participant (0.3-2.5 s here even on an idle
machine). The standby used is one that has reported ready (:data:`STANDBY_READY`: it sees the
suite), the oldest first; a fresh one is spawned ``standby_respawn`` [s] later. Two standbys cover
two nodes dying within the seconds a fresh standby needs to be discovered. Without a live
standby the restart is cold, as before; a standby that keeps failing only turns warm restarts
off (it is not ``essential``).

Example (a child that exits at once is restarted twice, then given up)::

    >>> import sys
    >>> spec = ProcessSpec('quitter', [sys.executable, '-c', 'raise SystemExit(3)'])
    >>> sup = Supervisor([spec], RestartPolicy(max_restarts=2, backoff_initial=0.01),
    ...                  out=open('/dev/null', 'w'))
    >>> sup.run(timeout=10.0)
    1
    >>> sup.children['quitter'].restarts
    2
"""

from dataclasses import dataclass, field
import json
import os
import signal
import subprocess
import sys
import threading
import time

BRINGUP_NAME = 'bringup'
# First words of the line a warm standby prints once it has joined the suite's DDS graph.
STANDBY_READY = 'standby waiting'
PR_SET_PDEATHSIG = 1    # linux/prctl.h


@dataclass(frozen=True)
class RestartPolicy:
    """
    When and how often a child that died is started again.

    Times in seconds. ``max_restarts`` counts consecutive failures (a stable run resets it);
    0 disables restarts.
    """

    max_restarts: int = 5
    # A first restart after 0.1 s: a crashed node is back as soon as Python and DDS allow
    # (bench/faults); repeated failures back off to 0.3, 0.9, 2.7 and 8 s.
    backoff_initial: float = 0.1
    backoff_factor: float = 3.0
    backoff_max: float = 8.0
    stable_after: float = 10.0

    def backoff(self, failures):
        """
        Delay [s] before restart number ``failures`` (1-based) of a run of failures.

        >>> RestartPolicy(backoff_initial=0.5, backoff_factor=2.0, backoff_max=3.0).backoff(3)
        2.0
        >>> RestartPolicy(backoff_initial=0.5, backoff_factor=2.0, backoff_max=3.0).backoff(5)
        3.0
        """
        delay = self.backoff_initial * self.backoff_factor ** max(0, failures - 1)
        return float(min(delay, self.backoff_max))


@dataclass
class ProcessSpec:
    """
    One supervised process: its name (output prefix), command line and extra environment.

    ``stage`` orders the shutdown: lower stages are stopped first (the recorder goes last, so it
    still records the nodes' final messages).
    """

    name: str
    cmd: list
    env: dict = field(default_factory=dict)
    stage: int = 0
    restart: bool = True
    # May be restarted in the warm standby (``cmd`` is ``python -m module ...``, no extra env).
    warm: bool = False
    # Failing for good stops the suite (the standby is not essential).
    essential: bool = True


@dataclass
class ChildState:
    """Run-time state of one child (for the status line and the tests)."""

    spec: ProcessSpec
    proc: subprocess.Popen = None
    started_at: float = 0.0
    starts: int = 0
    restarts: int = 0
    failures: int = 0
    restart_at: float = None
    failed: bool = False
    last_returncode: int = None
    reader: threading.Thread = None

    @property
    def pid(self):
        """Process id of the running child, or None."""
        return self.proc.pid if self.proc is not None else None

    @property
    def running(self):
        """Tell whether the child process exists and has not exited."""
        return self.proc is not None and self.proc.poll() is None


def describe_returncode(code):
    """
    Human-readable exit status of a Popen return code.

    >>> describe_returncode(-9)
    'killed by SIGKILL'
    >>> describe_returncode(3)
    'exit code 3'
    """
    if code is None:
        return 'still running'
    if code < 0:
        try:
            return 'killed by ' + signal.Signals(-code).name
        except ValueError:
            return f'killed by signal {-code}'
    return f'exit code {code}'


class Supervisor:
    """
    Start, watch, restart and stop a set of child processes; prefix their output.

    Drive it either with :meth:`run` (blocking) or, from a loop that does other work too, with
    :meth:`start`, then :meth:`poll` every few tens of milliseconds, and :meth:`shutdown`.
    :meth:`request_stop` is safe to call from a signal handler.
    """

    def __init__(self, specs, policy=None, out=None, base_env=None, stop_timeout=4.0,
                 kill_timeout=2.0, on_start=None, clock=time.monotonic, standby=None,
                 standby_count=2, standby_respawn=0.2):
        names = [s.name for s in specs] + ([standby.name] if standby is not None else [])
        if len(set(names)) != len(names):
            raise ValueError(f'process names must be unique: {names}')
        self.children = {s.name: ChildState(s) for s in specs}
        self.standbys = [ChildState(standby) for _ in range(standby_count if standby else 0)]
        self.standby_respawn = float(standby_respawn)
        self._ready_pids = set()   # standbys that printed STANDBY_READY
        self.warm_restarts = 0
        self._labels = {}     # pid: output prefix (a promoted standby speaks as its node)
        self.policy = policy or RestartPolicy()
        self.out = out if out is not None else sys.stdout
        self.base_env = dict(os.environ if base_env is None else base_env)
        self.stop_timeout = float(stop_timeout)
        self.kill_timeout = float(kill_timeout)
        self.on_start = on_start
        self.clock = clock
        self._lock = threading.Lock()
        self._stop_signal = None
        self._gave_up = []
        self._stopped = False

    # ---- output -------------------------------------------------------------------------
    def say(self, text, name=BRINGUP_NAME):
        """Write one line ``[name] text`` to the output (thread safe)."""
        with self._lock:
            try:
                self.out.write(f'[{name}] {text}\n')
                self.out.flush()
            except (ValueError, OSError):
                pass

    def _pump(self, pid, stream):
        for line in iter(stream.readline, ''):
            # Said before it counts as ready: whatever the main thread does once a standby is
            # ready (the first motion) comes after the "standby waiting" line.
            self.say(line.rstrip('\n'), self._labels.get(pid, '?'))
            if line.startswith(STANDBY_READY):
                self._ready_pids.add(pid)
        stream.close()

    # ---- life cycle ---------------------------------------------------------------------
    def _spawn(self, child):
        spec = child.spec
        env = dict(self.base_env)
        env.update(spec.env)
        env.setdefault('PYTHONUNBUFFERED', '1')
        child.proc = subprocess.Popen(
            spec.cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            bufsize=1, start_new_session=True, errors='replace',
            stdin=subprocess.PIPE if child in self.standbys else None,
            preexec_fn=_die_with_parent if sys.platform.startswith('linux') else None)
        self._labels[child.proc.pid] = spec.name
        child.started_at = self.clock()
        child.starts += 1
        child.restart_at = None
        child.reader = threading.Thread(target=self._pump,
                                        args=(child.proc.pid, child.proc.stdout),
                                        daemon=True, name=f'out-{spec.name}')
        child.reader.start()
        if self.on_start is not None and child not in self.standbys:
            self.on_start(spec.name, child.starts)

    def _promote(self, child):
        """Restart ``child`` in a warm standby; False when there is none to use."""
        waiting = [s for s in self.standbys if s.running and s.restart_at is None]
        if not waiting or not child.spec.warm or child.spec.env:
            return False
        # Ready ones first (they see the suite, so the suite sees them), the oldest first.
        standby = min(waiting, key=lambda s: (s.pid not in self._ready_pids, s.started_at))
        try:
            standby.proc.stdin.write(json.dumps({'cmd': child.spec.cmd}) + '\n')
            standby.proc.stdin.flush()
            standby.proc.stdin.close()
        except (OSError, ValueError):
            return False
        pid = standby.proc.pid
        self._labels[pid] = child.spec.name
        self.say(f'restarting {child.spec.name} (restart {child.restarts}) in the warm '
                 f'standby (pid {pid})')
        child.proc, child.reader = standby.proc, standby.reader
        child.started_at = self.clock()
        child.starts += 1
        child.restart_at = None
        self.warm_restarts += 1
        standby.proc, standby.reader = None, None
        standby.restart_at = self.clock() + self.standby_respawn
        if self.on_start is not None:
            self.on_start(child.spec.name, child.starts)
        return True

    def _start_due(self, child, now):
        """Reap ``child`` if it has exited; tell whether its (re)start is due at ``now``."""
        if child.failed:
            return False
        if child.proc is not None and child.restart_at is None:
            code = child.proc.poll()
            if code is None:
                return False
            self._on_exit(child, code, now)
        return child.restart_at is not None and now >= child.restart_at and not child.failed

    def start(self):
        """Start every child (in the order given), then the standbys (if any)."""
        for child in self.children.values():
            self._spawn(child)
        for standby in self.standbys:
            self._spawn(standby)

    def request_stop(self, signum=signal.SIGINT):
        """Ask for a shutdown; the signal is forwarded to the children. Signal-handler safe."""
        if self._stop_signal is None:
            self._stop_signal = signum

    @property
    def stop_requested(self):
        """Tell whether :meth:`request_stop` was called or a child failed for good."""
        return self._stop_signal is not None

    def poll(self):
        """Reap exited children, schedule and perform restarts. Return True while running."""
        if self.stop_requested:
            return False
        now = self.clock()
        for child in self.children.values():
            if self._start_due(child, now):
                child.restarts += 1
                if not self._promote(child):
                    self.say(f'restarting {child.spec.name} (restart {child.restarts})')
                    self._spawn(child)
        for standby in self.standbys:     # one died while waiting, or one was used
            if self._start_due(standby, now):
                self._spawn(standby)
        return not self.stop_requested

    def _on_exit(self, child, code, now):
        spec = child.spec
        child.last_returncode = code
        if child.reader is not None:
            child.reader.join(timeout=1.0)
        if now - child.started_at >= self.policy.stable_after:
            child.failures = 0
        child.failures += 1
        how = describe_returncode(code)
        gives_up = not spec.restart or child.failures > self.policy.max_restarts
        if gives_up and not spec.essential:
            child.failed = True
            self.say(f'{spec.name} {how}: failed for good; going on without it')
            return
        if gives_up:
            child.failed = True
            self._gave_up.append(spec.name)
            limit = '' if not spec.restart else \
                f' after {self.policy.max_restarts} restarts in a row'
            self.say(f'{spec.name} {how}: failed for good{limit}; stopping the suite')
            self.request_stop(signal.SIGINT)
            return
        delay = self.policy.backoff(child.failures)
        child.restart_at = now + delay
        self.say(f'{spec.name} (pid {child.proc.pid}) {how}; restarting in {delay:.2f} s '
                 f'(failure {child.failures} of at most {self.policy.max_restarts})')

    def shutdown(self):
        """Stop every child in stages (signal, SIGTERM, SIGKILL). Return the seconds it took."""
        if self._stopped:
            return 0.0
        self._stopped = True
        t0 = self.clock()
        signum = self._stop_signal or signal.SIGINT
        everyone = list(self.children.values()) + self.standbys
        for stage in sorted({c.spec.stage for c in everyone}):
            group = [c for c in everyone if c.spec.stage == stage and c.running]
            self._stop_group(group, signum)
        for child in everyone:
            if child.proc is not None and child.reader is not None:
                child.reader.join(timeout=1.0)
            if child.proc is not None and child.last_returncode is None:
                child.last_returncode = child.proc.returncode
        return self.clock() - t0

    def _stop_group(self, group, signum):
        steps = ((signum, self.stop_timeout), (signal.SIGTERM, self.kill_timeout),
                 (signal.SIGKILL, self.kill_timeout))
        for sig, timeout in steps:
            alive = [c for c in group if c.proc.poll() is None]
            if not alive:
                return
            if sig != signum:
                names = ', '.join(c.spec.name for c in alive)
                self.say(f'{names} still running: sending {signal.Signals(sig).name}')
            for child in alive:
                _send(child.proc, sig)
            deadline = self.clock() + timeout
            while self.clock() < deadline and any(c.proc.poll() is None for c in alive):
                time.sleep(0.02)
        for child in group:
            child.last_returncode = child.proc.poll()

    def run(self, timeout=None, period=0.05):
        """Start, supervise until a stop request (or ``timeout`` [s]), shut down; exit code."""
        self.start()
        deadline = None if timeout is None else self.clock() + timeout
        try:
            while self.poll():
                if deadline is not None and self.clock() >= deadline:
                    self.request_stop(signal.SIGINT)
                    break
                time.sleep(period)
        finally:
            self.shutdown()
        return self.exit_code()

    @property
    def gave_up(self):
        """Names of the children that failed for good."""
        return list(self._gave_up)

    def exit_code(self):
        """0 when no child failed for good, else 1."""
        return 1 if self._gave_up else 0

    def standbys_pending(self):
        """How many of the standbys kept have not reported ready (STANDBY_READY) yet."""
        return sum(1 for s in self.standbys if not (s.running and s.pid in self._ready_pids))

    def status(self):
        """Short text: every child with its pid (or state) and restart count."""
        parts = []
        for name, child in self.children.items():
            state = f'pid {child.pid}' if child.running else (
                'failed' if child.failed else 'stopped')
            extra = f', {child.restarts} restarts' if child.restarts else ''
            parts.append(f'{name} ({state}{extra})')
        standbys = [str(s.pid) for s in self.standbys if s.running]
        if standbys:
            parts.append(f'standby (pid {", ".join(standbys)})')
        return ', '.join(parts)


def _die_with_parent():
    """
    In the child, before exec: get SIGTERM when the supervisor dies (Linux prctl).

    So a supervisor killed with SIGKILL leaves no orphaned nodes behind.
    """
    import ctypes
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM))
    except (OSError, AttributeError):
        pass


def _send(proc, sig):
    """Send ``sig`` to a child; ignore a child that is already gone."""
    try:
        proc.send_signal(sig)
    except ProcessLookupError:
        pass
