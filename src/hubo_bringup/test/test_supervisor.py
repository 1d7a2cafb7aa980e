"""Supervisor core: restart with backoff and limit, output prefixes, signal forwarding, stages."""

import io
from pathlib import Path
import re
import signal
import subprocess
import sys
import textwrap
import time

from hubo_bringup.supervisor import describe_returncode, ProcessSpec, RestartPolicy, \
    Supervisor
import pytest

PY = sys.executable
TEST_ROOT = Path(__file__).resolve().parents[1]
CRASH = [PY, '-c', 'import sys, time; print("up", flush=True); time.sleep({t}); sys.exit(3)']
# A child that reports the signal it got (and when: time.monotonic(), the same clock in every
# process) and exits 0 (like a node's clean shutdown).
TRAP = textwrap.dedent("""
    import signal, sys, time
    def bye(signum, frame):
        print('got', signal.Signals(signum).name, time.monotonic(), flush=True)
        sys.exit(0)
    signal.signal(signal.SIGINT, bye)
    signal.signal(signal.SIGTERM, bye)
    print('ready', flush=True)
    while True:
        time.sleep(0.01)
""")
# A child that ignores SIGINT and SIGTERM: only SIGKILL stops it.
STUBBORN = textwrap.dedent("""
    import signal, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    print('ready', flush=True)
    while True:
        time.sleep(0.01)
""")


# A child that exits with code 3 once the file named by its argument exists (the test's cue).
GATED_EXIT = textwrap.dedent("""
    import os, sys, time
    print('up', flush=True)
    while not os.path.exists(sys.argv[1]):
        time.sleep(0.01)
    sys.exit(3)
""")


def crash_spec(name='crasher', after=0.0):
    cmd = list(CRASH)
    cmd[2] = cmd[2].format(t=after)
    return ProcessSpec(name, cmd)


def wait_output(out, text, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if text in out.getvalue():
            return True
        time.sleep(0.02)
    return False


def test_backoff_doubles_and_saturates():
    policy = RestartPolicy(backoff_initial=0.25, backoff_factor=2.0, backoff_max=1.0)
    assert [policy.backoff(k) for k in range(1, 6)] == [0.25, 0.5, 1.0, 1.0, 1.0]


def test_describe_returncode():
    assert describe_returncode(-9) == 'killed by SIGKILL'
    assert describe_returncode(-15) == 'killed by SIGTERM'
    assert describe_returncode(0) == 'exit code 0'


def test_restart_limit_then_failed_for_good():
    out = io.StringIO()
    times = []
    sup = Supervisor([crash_spec()], RestartPolicy(max_restarts=3, backoff_initial=0.1,
                                                   backoff_factor=2.0, stable_after=60.0),
                     out=out, on_start=lambda name, n: times.append(time.monotonic()))
    assert sup.run(timeout=20.0) == 1
    child = sup.children['crasher']
    assert child.restarts == 3 and child.starts == 4 and child.failed
    assert sup.gave_up == ['crasher']
    gaps = [b - a for a, b in zip(times[:-1], times[1:])]
    # Backoffs 0.1, 0.2, 0.4 s (plus the child's own run time): each gap at least its backoff.
    for gap, backoff in zip(gaps, (0.1, 0.2, 0.4)):
        assert gap >= backoff
    text = out.getvalue()
    assert text.count('[crasher] up') == 4
    assert 'restarting in 0.10 s (failure 1 of at most 3)' in text
    assert 'restarting in 0.40 s (failure 3 of at most 3)' in text
    assert 'crasher exit code 3: failed for good after 3 restarts in a row' in text


def test_stable_run_resets_failure_count():
    out = io.StringIO()
    policy = RestartPolicy(max_restarts=1, backoff_initial=0.05, stable_after=0.2)
    sup = Supervisor([crash_spec(after=0.3)], policy, out=out)
    child = sup.children['crasher']
    sup.start()
    try:
        # Two restarts: with max_restarts=1 only the reset after each stable run allows them.
        assert poll_until(sup, lambda: child.restarts >= 2 or sup.stop_requested, 30.0), \
            out.getvalue()
    finally:
        sup.shutdown()
    assert sup.exit_code() == 0, out.getvalue()
    assert child.restarts >= 2, out.getvalue()
    assert not child.failed and child.failures == 1


def test_no_restart_spec_fails_at_once_and_stops_the_others(tmp_path):
    out = io.StringIO()
    gate = tmp_path / 'exit_now'
    # 'once' exits when told, after 'other' has reported its signal handlers installed.
    specs = [ProcessSpec('once', [PY, '-c', GATED_EXIT, str(gate)], restart=False),
             ProcessSpec('other', [PY, '-c', TRAP])]
    sup = Supervisor(specs, RestartPolicy(backoff_initial=0.05), out=out)
    sup.start()
    try:
        assert poll_until(sup, lambda: '[other] ready' in out.getvalue()), out.getvalue()
        gate.touch()
        t0 = time.monotonic()
        assert poll_until(sup, lambda: sup.stop_requested, 10.0), out.getvalue()
    finally:
        sup.shutdown()
    assert sup.exit_code() == 1
    assert time.monotonic() - t0 < 10.0
    assert sup.children['once'].restarts == 0
    assert '[other] got SIGINT' in out.getvalue()


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_stop_request_forwards_the_signal(signum):
    out = io.StringIO()
    specs = [ProcessSpec('a', [PY, '-c', TRAP]), ProcessSpec('b', [PY, '-c', TRAP])]
    sup = Supervisor(specs, out=out)
    sup.start()
    try:
        assert wait_output(out, '[a] ready') and wait_output(out, '[b] ready')
        assert sup.poll()
        sup.request_stop(signum)
        assert not sup.poll()
    finally:
        took = sup.shutdown()
    name = signal.Signals(signum).name
    assert f'[a] got {name}' in out.getvalue() and f'[b] got {name}' in out.getvalue()
    assert took < 2.0
    assert all(c.last_returncode == 0 for c in sup.children.values())
    assert sup.exit_code() == 0


def test_stubborn_child_is_killed_after_the_grace_times():
    out = io.StringIO()
    sup = Supervisor([ProcessSpec('stubborn', [PY, '-c', STUBBORN])], out=out,
                     stop_timeout=0.4, kill_timeout=0.4)
    sup.start()
    try:
        assert wait_output(out, '[stubborn] ready')
        sup.request_stop(signal.SIGINT)
    finally:
        took = sup.shutdown()
    assert 0.8 <= took < 3.0
    assert sup.children['stubborn'].last_returncode == -signal.SIGKILL
    assert 'sending SIGTERM' in out.getvalue() and 'sending SIGKILL' in out.getvalue()


def test_stages_stop_in_order():
    out = io.StringIO()
    specs = [ProcessSpec('late', [PY, '-c', TRAP], stage=1),
             ProcessSpec('early', [PY, '-c', TRAP], stage=0)]
    sup = Supervisor(specs, out=out)
    sup.start()
    try:
        assert wait_output(out, '[late] ready') and wait_output(out, '[early] ready')
        sup.request_stop()
    finally:
        sup.shutdown()
    # Compare when each child got the signal (its own clock), not the order of the output
    # lines: the two lines come through two reader threads.
    got = {name: float(t) for name, t in re.findall(r'\[(\w+)\] got SIGINT (\S+)',
                                                    out.getvalue())}
    assert set(got) == {'early', 'late'}, out.getvalue()
    assert got['early'] < got['late']


def test_killed_child_is_restarted_with_a_message():
    out = io.StringIO()
    sup = Supervisor([ProcessSpec('victim', [PY, '-c', TRAP])],
                     RestartPolicy(backoff_initial=0.05), out=out)
    sup.start()
    try:
        assert wait_output(out, '[victim] ready')
        pid = sup.children['victim'].pid
        sup.children['victim'].proc.send_signal(signal.SIGKILL)
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and sup.children['victim'].starts < 2:
            sup.poll()
            time.sleep(0.02)
        assert sup.children['victim'].starts == 2
        assert sup.children['victim'].pid != pid
        assert f'victim (pid {pid}) killed by SIGKILL; restarting in 0.05 s' in out.getvalue()
        assert 'restarting victim (restart 1)' in out.getvalue()
    finally:
        sup.shutdown()
    assert sup.exit_code() == 0


def test_unique_names_required():
    with pytest.raises(ValueError):
        Supervisor([ProcessSpec('x', [PY]), ProcessSpec('x', [PY])])


def test_children_die_with_a_killed_supervisor(tmp_path):
    import psutil
    script = tmp_path / 'sup.py'
    script.write_text('\n'.join([
        'import sys',
        f'sys.path.insert(0, {str(TEST_ROOT)!r})',
        'from hubo_bringup.supervisor import ProcessSpec, Supervisor',
        f"Supervisor([ProcessSpec('a', [sys.executable, '-c', {TRAP!r}])]).run()", '']))
    proc = subprocess.Popen([PY, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == '[a] ready'
        (child,) = psutil.Process(proc.pid).children()
        proc.kill()
        proc.wait(timeout=5.0)
        child.wait(timeout=5.0)       # SIGTERM from the parent's death (raises if still alive)
    finally:
        if proc.poll() is None:
            proc.kill()


# A fake warm standby: reports ready (unless told not to by an existing HOLD file), takes one
# JSON command line from stdin and "becomes" it (prints its last argument), then runs like TRAP;
# exits 0 at end of input or on a signal.
FAKE_STANDBY = textwrap.dedent("""
    import json, os, signal, sys, threading, time
    def bye(signum, frame):
        sys.exit(0)
    signal.signal(signal.SIGINT, bye)
    signal.signal(signal.SIGTERM, bye)
    gate = sys.argv[1] if len(sys.argv) > 1 else ''
    def report_ready():
        # Given a gate directory, a standby reports ready once the test creates <gate>/<pid>
        # (which standby is ready must not depend on which process the scheduler runs first).
        while gate and not os.path.exists(os.path.join(gate, str(os.getpid()))):
            time.sleep(0.01)
        print('standby waiting', os.getpid(), flush=True)
    threading.Thread(target=report_ready, daemon=True).start()
    line = sys.stdin.readline()
    if not line:
        sys.exit(0)
    print('became', json.loads(line)['cmd'][-1], flush=True)
    while True:
        time.sleep(0.01)
""")


def standby_spec(code=FAKE_STANDBY, *args):
    return ProcessSpec('standby', [PY, '-c', code, *args], essential=False)


def poll_until(sup, condition, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not condition():
        sup.poll()
        time.sleep(0.02)
    return condition()


def test_warm_restart_hands_the_command_line_to_the_standby_and_spawns_a_new_one():
    out = io.StringIO()
    spec = ProcessSpec('victim', [PY, '-c', TRAP, 'as-victim'], warm=True)
    sup = Supervisor([spec], RestartPolicy(backoff_initial=0.05), out=out,
                     standby=standby_spec(), standby_count=1, standby_respawn=0.05)
    sup.start()
    try:
        assert wait_output(out, '[victim] ready') and wait_output(out, '[standby] standby waiting')
        (slot,) = sup.standbys
        victim, standby_pid = sup.children['victim'].pid, slot.pid
        sup.children['victim'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['victim'].starts == 2)
        # The standby process is the node now; its output carries the node's name.
        assert sup.children['victim'].pid == standby_pid != victim
        assert wait_output(out, '[victim] became as-victim'), out.getvalue()
        assert (f'restarting victim (restart 1) in the warm standby (pid {standby_pid})'
                in out.getvalue())
        assert sup.warm_restarts == 1
        # A fresh standby replaces the one used.
        assert poll_until(sup, lambda: slot.running and slot.pid != standby_pid)
        assert slot.starts == 2 and slot.restarts == 0
        assert f'standby (pid {slot.pid})' in sup.status()
        # The restarted node is supervised like any child: killed again, it goes warm again.
        second = slot.pid
        sup.children['victim'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['victim'].starts == 3)
        assert sup.children['victim'].pid == second and sup.warm_restarts == 2
    finally:
        took = sup.shutdown()
    assert sup.exit_code() == 0 and took < 5.0
    assert not slot.running and not sup.children['victim'].running


def test_a_ready_standby_is_used_before_an_older_unready_one(tmp_path):
    out = io.StringIO()
    specs = [ProcessSpec(name, [PY, '-c', TRAP], warm=True) for name in ('a', 'b')]
    sup = Supervisor(specs, RestartPolicy(backoff_initial=0.02), out=out,
                     standby=standby_spec(FAKE_STANDBY, str(tmp_path)),
                     standby_count=2, standby_respawn=0.02)
    sup.start()
    try:
        assert wait_output(out, '[a] ready') and wait_output(out, '[b] ready')
        older, younger = sup.standbys            # spawned in this order: older stays unready
        unready, ready = older.pid, younger.pid
        (tmp_path / str(ready)).touch()
        assert wait_output(out, f'standby waiting {ready}')
        assert sup.standbys_pending() == 1       # the older one has not reported ready
        sup.children['a'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['a'].starts == 2)
        assert sup.children['a'].pid == ready and older.pid == unready
        # The replacement reports ready too: it is preferred to the older, unready one again.
        assert poll_until(sup, lambda: younger.running and younger.pid != ready)
        (tmp_path / str(younger.pid)).touch()
        assert wait_output(out, f'standby waiting {younger.pid}')
        replacement = younger.pid
        sup.children['b'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['b'].starts == 2)
        assert sup.children['b'].pid == replacement and older.pid == unready
        assert sup.warm_restarts == 2
    finally:
        sup.shutdown()
    assert sup.exit_code() == 0


def test_an_unready_standby_is_still_used_rather_than_a_cold_start(tmp_path):
    out = io.StringIO()
    sup = Supervisor([ProcessSpec('a', [PY, '-c', TRAP], warm=True)],
                     RestartPolicy(backoff_initial=0.02), out=out,
                     standby=standby_spec(FAKE_STANDBY, str(tmp_path)), standby_count=1)
    sup.start()
    try:
        assert wait_output(out, '[a] ready')
        assert poll_until(sup, lambda: sup.standbys[0].running)   # never reports ready
        unready = sup.standbys[0].pid
        sup.children['a'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['a'].starts == 2)
        assert sup.children['a'].pid == unready and sup.warm_restarts == 1
        assert 'standby waiting' not in out.getvalue()
        assert sup.standbys_pending() == 1       # used: its replacement is not ready either
    finally:
        sup.shutdown()


def test_restart_is_cold_without_a_live_standby_or_for_a_cold_spec():
    out = io.StringIO()
    specs = [ProcessSpec('warm', [PY, '-c', TRAP], warm=True),
             ProcessSpec('cold', [PY, '-c', TRAP])]
    # A standby that dies at once, every time: warm restarts are off after max_restarts.
    sup = Supervisor(specs, RestartPolicy(backoff_initial=0.02, max_restarts=2), out=out,
                     standby=standby_spec('raise SystemExit(5)'), standby_count=1)
    sup.start()
    try:
        assert poll_until(sup, lambda: sup.standbys[0].failed)
        assert 'standby exit code 5: failed for good; going on without it' in out.getvalue()
        assert not sup.stop_requested and sup.exit_code() == 0    # not essential
        assert wait_output(out, '[warm] ready') and wait_output(out, '[cold] ready')
        for name in ('warm', 'cold'):
            sup.children[name].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: all(c.starts == 2 for c in sup.children.values()))
        assert 'restarting warm (restart 1)\n' in out.getvalue()
        assert 'restarting cold (restart 1)\n' in out.getvalue()
        assert sup.warm_restarts == 0
    finally:
        sup.shutdown()
    assert sup.exit_code() == 0


def test_cold_spec_does_not_use_the_standby():
    out = io.StringIO()
    sup = Supervisor([ProcessSpec('cold', [PY, '-c', TRAP])], RestartPolicy(backoff_initial=0.02),
                     out=out, standby=standby_spec(), standby_count=1)
    sup.start()
    try:
        assert wait_output(out, '[cold] ready') and wait_output(out, '[standby] standby waiting')
        standby_pid = sup.standbys[0].pid
        sup.children['cold'].proc.send_signal(signal.SIGKILL)
        assert poll_until(sup, lambda: sup.children['cold'].starts == 2)
        assert sup.children['cold'].pid != standby_pid and sup.standbys[0].pid == standby_pid
    finally:
        sup.shutdown()
