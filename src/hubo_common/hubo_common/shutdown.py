"""
Clean stop on SIGINT and SIGTERM: the signal only asks; the spin loop stops between callbacks.

Why not rclpy's own handlers (installed by ``rclpy.init`` unless told otherwise): they shut the
context down from the signal, while a callback runs or is queued. Its next publish then fails
("publisher's context is invalid"), and the EventsExecutor logs that as ``[FATAL] ... Exception in
'timers' callback`` before the spin loop could treat it as the shutdown it is. Here:

1. :func:`install` (before ``rclpy.init(..., signal_handler_options=SignalHandlerOptions.NO)``)
   sets SIGINT and SIGTERM handlers that only set a flag (:func:`requested`);
2. the spin loop (:func:`hubo_common.ros.spin_until_shutdown`) checks the flag between
   callbacks and, once it is set, ends; the node is destroyed, then rclpy shut down, so every
   callback that ran had a valid context.

Python runs a signal handler in the main thread only, between two bytecodes, so not while the
main thread waits inside an executor (C++). The handlers therefore come with a wakeup fd
(``signal.set_wakeup_fd``): the interpreter's C-level handler writes the signal number to it at
once, and a daemon thread reading it runs the wake hooks (:func:`add_wake_hook`; the spin loop's
hook ends the executor's wait), so an idle node stops at once too. The Python-level handler takes
no lock (it may interrupt the main thread anywhere, even inside a lock it holds); the hooks run
in the reader thread only.

At exit Python resets the handlers to the default before it tears its modules down (rclpy, the
DDS participant: a fifth of a second here), so a second SIGTERM in that window (``kill`` twice,
a supervisor's or test's follow-up) would kill the exiting process, exit code -15. The handlers
therefore set both signals to "ignore" from the last ``atexit`` call on: an exiting process has
nothing left to stop (SIGKILL still ends it).

Pure Python (no rclpy), so a process can install the handlers before its slow imports.

>>> unclean_lines(['[INFO] ok', '[hubo_x] [FATAL] [1.0] [x]: Exception in callback', 'done'])
['[hubo_x] [FATAL] [1.0] [x]: Exception in callback']
"""

import atexit
import signal
import socket
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
# What an unclean stop prints: the EventsExecutor's FATAL log of a callback exception, a Python
# traceback, rclpy's "Exception in ... callback" (the tests assert none of these on a stop).
UNCLEAN_MARKS = ('FATAL', 'Traceback', 'Exception in')

_state = {'signal': None, 'installed': False}
_hooks = []


def requested():
    """Tell whether a stop was requested: a SIGINT or SIGTERM came, or a request call."""
    return _state['signal'] is not None


def stop_signal():
    """Return the signal that requested the stop (0: :func:`request`), or None."""
    return _state['signal']


def request(signum=0):
    """
    Request the stop and run the wake hooks (from any thread, but not from a signal handler).

    An error of a hook is ignored: it may wake an executor that is being torn down.
    """
    if _state['signal'] is None:
        _state['signal'] = signum
    for hook in list(_hooks):
        try:
            hook()
        except Exception:  # noqa: B902 - waking a half-destroyed executor must not matter
            pass


def add_wake_hook(hook):
    """Run ``hook()`` (no arguments) on a stop request; at once if one is pending already."""
    _hooks.append(hook)
    if requested():
        request()


def remove_wake_hook(hook):
    """Stop running ``hook`` on stop requests (no error when it is not registered)."""
    try:
        _hooks.remove(hook)
    except ValueError:
        pass


def _on_signal(signum, frame):
    # Only the flag: no lock, no I/O (see the module docstring). The reader thread wakes.
    if _state['signal'] is None:
        _state['signal'] = signum


def _read_wakeups(sock):
    while True:
        try:
            data = sock.recv(64)
        except InterruptedError:
            continue
        except OSError:
            return
        if not data:
            return
        if any(b in SIGNALS for b in data):
            request(next(b for b in data if b in SIGNALS))


def install():
    """
    Make SIGINT and SIGTERM request a stop instead of interrupting; True when installed.

    Idempotent. Only the main thread can set signal handlers: elsewhere nothing is changed and
    the result is False. Call it before ``rclpy.init`` and give that
    ``signal_handler_options=SignalHandlerOptions.NO``, else rclpy replaces these handlers.
    """
    if _state['installed']:
        return True
    if threading.current_thread() is not threading.main_thread():
        return False
    reader, writer = socket.socketpair()
    writer.setblocking(False)
    for signum in SIGNALS:
        signal.signal(signum, _on_signal)
    try:
        signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
    except ValueError:
        reader.close()
        writer.close()
    else:
        _state['wakeup'] = (reader, writer)   # kept open for the life of the process
        threading.Thread(target=_read_wakeups, args=(reader,), daemon=True,
                         name='hubo-stop-signal').start()
    atexit.register(_ignore_at_exit)           # the first registered runs last
    _state['installed'] = True
    return True


def _ignore_at_exit():
    for signum in SIGNALS:
        signal.signal(signum, signal.SIG_IGN)


def unclean_lines(lines):
    """
    Return the lines of a process's output that show an unclean stop (:data:`UNCLEAN_MARKS`).

    ``lines`` is an iterable of lines or one text.
    """
    if isinstance(lines, str):
        lines = lines.splitlines()
    return [line for line in lines if any(mark in line for mark in UNCLEAN_MARKS)]
