"""
Warm standby: a process that has paid for a node's start-up except becoming the node.

Why: a node restarted cold is back only after Python has imported numpy, scipy and rclpy (0.3-0.7 s
here) and, mostly, after DDS has discovered the new participant and matched its endpoints with
every running participant: 1-5 s on this 2-core machine during a 1 kHz walk (``bench/faults``, its
cold reference), 0.3-2.5 s for a bare subscriber even with the suite idle (Fast DDS simple
discovery with 7-9 participants). A participant that already exists and is known to the suite gets
a new node's publishers and subscriptions matched within about 10 ms.

So ``hubo-bringup`` keeps standby processes (``python -m hubo_bringup.standby``, two by default):
each imports the node modules of the suite, initialises rclpy and creates a hidden placeholder node
(which creates the process's DDS participant; rosout and parameter services off), reports ``standby
waiting`` once it sees the suite's nodes, and waits. When a node dies, the supervisor writes the
node's command line as one JSON line to the standby's stdin; the standby takes that command line as
its process title (``setproctitle``, so ``ps`` and the tests see the node), sets ``sys.argv`` to it
and calls the preloaded module's ``main()`` (any other module runs as ``python -m`` runs it). The
module's ``run_node`` builds the node on the existing context
(the ``placeholder`` hook of :func:`hubo_common.ros.run_node`). The supervisor starts a fresh
standby right
after. A module run so must start its node with ``run_node`` (every node of the suite does).

Protocol (stdin, one line): ``{"cmd": [python, "-m", module, arg, ...]}``. A command that is not
``python -m module ...`` is exec'ed instead (no warm start, but still no fork). End of input,
SIGINT or SIGTERM end the standby with exit code 0. SIGINT and SIGTERM only request the stop
(:mod:`hubo_common.shutdown`, installed first of all, and rclpy initialised without its own
handlers), as in a node started by ``run_node``: so the node a standby becomes stops exactly as a
cold-started one, and a signal that arrives while it becomes the node is kept, not lost.
"""

import argparse
import importlib
import inspect
import json
import os
import runpy
import select
import signal
import sys
import time

from .supervisor import STANDBY_READY

POLL_S = 0.1
READY_TIMEOUT_S = 15.0


def parse_command(line):
    """
    Split a JSON promotion line: ``(module, argv)`` for ``python -m module ...``, else (None, cmd).

    >>> parse_command('{"cmd": ["/usr/bin/python3", "-m", "pkg.node", "--ros-args"]}')
    ('pkg.node', ['pkg.node', '--ros-args'])
    >>> parse_command('{"cmd": ["/bin/true"]}')
    (None, ['/bin/true'])
    """
    cmd = [str(a) for a in json.loads(line)['cmd']]
    if len(cmd) >= 3 and cmd[1] == '-m':
        return cmd[2], [cmd[2]] + cmd[3:]
    return None, cmd


def preload(modules):
    """Import ``modules``; return the names that failed."""
    failed = []
    for name in modules:
        try:
            importlib.import_module(name)
        except (Exception, SystemExit):  # noqa: B902 - it fails again, visibly, as the node
            failed.append(name)
    return failed


def set_title(cmd):
    """Make ``/proc/PID/cmdline`` show ``cmd`` (when setproctitle is installed)."""
    try:
        import setproctitle
    except ImportError:
        return False
    setproctitle.setproctitle(' '.join(cmd))
    return True


def wait_for_line(stream, running, on_idle):
    """Return a line from ``stream`` (None at end of input or once ``running()`` is false)."""
    while running():
        ready, _, _ = select.select([stream], [], [], POLL_S)
        if ready:
            line = stream.readline()
            return line if line.strip() else None
        on_idle()
    return None


def _exit_at_once(signum, frame):
    os._exit(0)


def main(argv=None):
    """Entry point: preload, create the participant, wait for a node to become."""
    p = argparse.ArgumentParser(prog='hubo_bringup.standby', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--preload', default='', help='comma-separated modules to import now')
    p.add_argument('--expect', default='', help='comma-separated node names; "standby waiting" '
                   'is printed once all are visible (or after %g s)' % READY_TIMEOUT_S)
    args = p.parse_args(argv)
    t0 = time.monotonic()
    # While it imports, the standby holds nothing a stop must clean up, and the imports take
    # seconds on a slow VM (past the supervisor's kill timeout): a stop request exits at once.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, _exit_at_once)
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    failed = preload([m for m in args.preload.split(',') if m])
    # From here on as run_node does: a signal only requests the stop, so one that comes while
    # the standby becomes a node is not lost.
    from hubo_common import shutdown
    shutdown.install()
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    placeholder = rclpy.create_node(f'_hubo_standby_{os.getpid()}', enable_rosout=False,
                                    start_parameter_services=False)
    expected = {n for n in args.expect.split(',') if n}
    announced = []

    def announce_when_ready():
        if announced:
            return
        seen = {n for n, _ in placeholder.get_node_names_and_namespaces()}
        waited = time.monotonic() - t0
        if expected <= seen or waited > READY_TIMEOUT_S:
            announced.append(True)
            extra = f'; could not preload {", ".join(failed)}' if failed else ''
            missing = sorted(expected - seen)
            extra += f'; not seen: {", ".join(missing)}' if missing else ''
            print(f'{STANDBY_READY} (up in {waited:.2f} s, pid {os.getpid()}){extra}',
                  flush=True)

    line = wait_for_line(sys.stdin, lambda: rclpy.ok() and not shutdown.requested(),
                         announce_when_ready)
    if line is None:
        placeholder.destroy_node()
        rclpy.try_shutdown()
        return 0
    module, cmd = parse_command(line)
    if module is None:
        placeholder.destroy_node()
        rclpy.try_shutdown()
        os.execv(cmd[0], cmd)
    set_title([sys.executable, '-m'] + cmd)
    sys.argv = cmd
    # A preloaded module is imported already: its main() is the node, handed this process's
    # participant (hubo_common.ros.run_node's placeholder hook). Any other module runs as
    # ``python -m`` would run it (once, as __main__), in a participant of its own.
    entry = getattr(sys.modules.get(module), 'main', None)
    if callable(entry) and 'placeholder' in inspect.signature(entry).parameters:
        return entry(placeholder=placeholder)
    placeholder.destroy_node()
    rclpy.try_shutdown()
    if callable(entry):
        return entry()
    runpy.run_module(module, run_name='__main__', alter_sys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
