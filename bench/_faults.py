"""
Fault runs of the suite, shared by ``bench/faults`` and ``test/test_fault_tolerance.py``.

Two runs of ``python -m hubo_bringup.main --motion walk --record BAG`` (the supervising entry
script, every node its own process), each on its own private DDS domain (localhost discovery),
watched by a separate subscriber (:class:`Watcher`: its own rclpy Context in this process, raw
subscriptions on every stream, a /hubo/compute_fk probe at 20 Hz):

- :func:`kill_nodes_run`: SIGKILL kinematics, trajectory, dynamics, vibration in turn, a few
  seconds apart; per node the time from the kill to the supervisor's report, to the respawn and
  to the node's first output again (FK answer, /joint_states, /hubo/joint_torques,
  /hubo/vibration/state); then SIGINT; the bag's longest gap per topic (receive times, i.e. the
  bag's log times) and the bag against the watcher (every message, matched by header stamp).
- :func:`recorder_kill_run`: SIGKILL the recorder during the walk; the unclosed bag read back
  with :func:`hubo_bringup.bag.recover_bag`; messages the watcher received before the kill that
  the recovered bag lacks (lost), and the time between the last flushed message and the kill.

Times are wall-clock ``time.time()`` [s] (the recorder's log times and the watcher's receive
times are on the same clock). Every process started here is stopped in ``finally`` by its PID.
"""

from dataclasses import dataclass, field
from pathlib import Path
import re
import signal
import struct
import threading
import time

from hubo_bringup.main import build_parser
from hubo_bringup.supervisor import STANDBY_READY
from hubo_bringup.testing import EntryScriptRun
from hubo_description import registry

STREAMS = (registry.JOINT_STATES, registry.JOINT_TORQUES, registry.VIBRATION_STATE,
           registry.VIBRATION_OPEN_LOOP)
# The stream that shows a node working again after its restart (kinematics: an FK answer).
NODE_OUTPUT = {'hubo_kinematics': registry.COMPUTE_FK, 'hubo_trajectory': registry.JOINT_STATES,
               'hubo_dynamics': registry.JOINT_TORQUES, 'hubo_vibration': registry.VIBRATION_STATE}
# Streams a node's death interrupts (the trajectory node feeds the dynamics node).
INTERRUPTS = {'hubo_kinematics': (),
              'hubo_trajectory': (registry.JOINT_STATES, registry.JOINT_TORQUES),
              'hubo_dynamics': (registry.JOINT_TORQUES,),
              'hubo_vibration': (registry.VIBRATION_STATE, registry.VIBRATION_OPEN_LOOP)}
VICTIMS = tuple(NODE_OUTPUT)
RESTART_GOAL_S = 2.0
STALL_GAP_S = 0.1      # [s] a longer gap in a 100-200 Hz stream is reported
FK_PERIOD_S = 0.05
FK_TIMEOUT_S = 1.0
# [s] A restart window opens this long before the kill: a writer SIGKILLed during publish()
# may have handed its last sample to one reader and not to the other (once in 100 kills of a
# bare 200 Hz publisher read by two subscribers; in the suite once, in a CI run). Over UDP (the
# suite's loopback profile) a datagram can also be dropped into a busy reader's full socket; the
# writer repairs it after its next heartbeat, which a writer killed first cannot do: a CI run on
# a loaded machine (system tests 8.8 min instead of 5.5) had 0.26-0.3 s of vibration samples
# before the vibration node's kill in the separate subscriber only.
IN_FLIGHT_S = 0.5
# [s] The killed node may still publish this long after the harness took the kill time (a
# message stamped 17 ms after it was seen); its successor starts after the supervisor's first
# back-off (0.1 s), so output stamped later than this is the successor's.
KILL_TAKES_S = 0.05


def header_stamp_ns(raw):
    """
    ``header.stamp`` [ns] of a serialised (CDR, 4-byte encapsulation header) stamped message.

    >>> header_stamp_ns(bytes([0, 1, 0, 0]) + struct.pack('<iI', 2, 5))
    2000000005
    """
    from hubo_common.cdr import header_stamp
    sec, nsec = header_stamp(raw)
    return sec * 1_000_000_000 + nsec


class Watcher:
    """
    The separate subscriber: every stream message's (receive time [ns], stamp [ns]), FK probe.

    Own Context on ``domain_id`` (this process's default context and environment untouched),
    EventsExecutor spun in a thread; the same QoS as the recorder (reliable, depth 1000).
    """

    def __init__(self, domain_id, topics=STREAMS, fk=True):
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import JointState
        self.rclpy = rclpy
        self.context = Context()
        rclpy.init(args=[], context=self.context, domain_id=int(domain_id))
        self.node = rclpy.create_node('hubo_fault_watcher', context=self.context)
        self.received = {t: [] for t in topics}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic in topics:
            self.node.create_subscription(JointState, topic, self._cb(self.received[topic]),
                                          qos, raw=True)
        self.fk_answers = []        # receive times [ns] of successful FK answers
        self._fk_pending = []       # (future, monotonic send time [s])
        if fk:
            from hubo_common.ros import SERVICE_QOS
            from hubo_interfaces.srv import ComputeFK
            self._fk_req = ComputeFK.Request(leg='left', joint_positions=[0.0] * 6)
            self._fk = self.node.create_client(ComputeFK, registry.COMPUTE_FK,
                                               qos_profile=SERVICE_QOS)
            self.node.create_timer(FK_PERIOD_S, self._probe_fk)
        from rclpy.experimental import EventsExecutor
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True, name='fault-watcher')
        self.thread.start()

    @staticmethod
    def _cb(store):
        def on_message(raw):
            store.append((time.time_ns(), header_stamp_ns(raw)))
        return on_message

    def _probe_fk(self):
        # A request every FK_PERIOD_S whatever became of the earlier ones: a request sent to
        # the killed server is never answered, and must not delay the first answer of the new
        # one by more than one period. Unanswered requests are dropped after FK_TIMEOUT_S.
        now = time.monotonic()
        pending = []
        for fut, sent in self._fk_pending:
            if fut.done():
                continue                       # counted by _on_fk_answer
            if now - sent > FK_TIMEOUT_S:
                fut.cancel()
                self._fk.remove_pending_request(fut)
            else:
                pending.append((fut, sent))
        self._fk_pending = pending
        if self._fk.service_is_ready():
            fut = self._fk.call_async(self._fk_req)
            fut.add_done_callback(self._on_fk_answer)
            self._fk_pending.append((fut, now))

    def _on_fk_answer(self, fut):
        res = fut.result() if not fut.cancelled() else None
        if res is not None and res.success:
            self.fk_answers.append(time.time_ns())

    def _spin(self):
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.1)

    def times(self, topic):
        """Receive times [s] of ``topic`` (a stream, or '/hubo/compute_fk' for FK answers)."""
        if topic == registry.COMPUTE_FK:
            return [t * 1e-9 for t in list(self.fk_answers)]
        return [r * 1e-9 for r, _ in list(self.received[topic])]

    def close(self):
        """Stop the thread, destroy the node, shut the context down."""
        self._stop.set()
        self.thread.join(timeout=5.0)
        try:
            self.executor.remove_node(self.node)
            self.node.destroy_node()
        finally:
            self.rclpy.try_shutdown(context=self.context)


def read_bag_streams(bag, topics=STREAMS):
    """``{topic: [(log time [ns], header stamp [ns]), ...]}`` of a bag (raw, no deserialising)."""
    from rosbags.rosbag2 import Reader
    out = {t: [] for t in topics}
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic in out]
        for conn, log_ns, raw in reader.messages(connections=conns):
            out[conn.topic].append((log_ns, header_stamp_ns(raw)))
    return out


def mcap_chunks(mcap_file):
    """
    ``[(message_start_time, message_end_time) [s], ...]`` of the whole chunks of an MCAP file.

    Reads the Chunk records (opcode 0x06) that reached the disk, closed file or not: the
    recorder writes one chunk per flush, so these show the flush intervals actually achieved.
    """
    buf = Path(mcap_file).read_bytes()
    out, pos = [], 8
    while pos + 9 <= len(buf):
        opcode, length = buf[pos], struct.unpack_from('<Q', buf, pos + 1)[0]
        if pos + 9 + length > len(buf):
            break
        if opcode == 0x06:
            start, end = struct.unpack_from('<QQ', buf, pos + 9)
            out.append((start * 1e-9, end * 1e-9))
        pos += 9 + length
    return out


def longest_gap(times):
    """``(gap [s], start of the gap [s])`` of a sorted list of times [s]; (0, None) if < 2."""
    if len(times) < 2:
        return 0.0, None
    gaps = [(b - a, a) for a, b in zip(times[:-1], times[1:])]
    return max(gaps)


def first_after(times, t):
    """First time in ``times`` after ``t`` (None if none)."""
    return next((x for x in times if x > t), None)


def first_stamped_after(msgs, t):
    """
    Receive time [s] of the first of ``msgs`` stamped after ``t`` [s] (None if none).

    ``msgs``: (receive time [ns], header stamp [ns]). A restarted node stamps its output from
    its own start on, so after a kill (``t`` = kill time + KILL_TAKES_S) these are its
    messages, not the killed node's last ones delivered late (up to 0.11 s after the kill).

    >>> first_stamped_after([(5_000_000_000, 1), (7_000_000_000, 4_000_000_000),
    ...                      (6_000_000_000, 3_000_000_000)], 2.0)
    6.0
    """
    cut = t * 1e9
    first = min((r for r, s in msgs if s > cut), default=None)
    return None if first is None else first * 1e-9


@dataclass
class Kill:
    """One SIGKILL of a node and what followed (wall times [s]; None: not seen)."""

    node: str
    pid: int
    t_kill: float
    t_reported: float = None     # supervisor: "... killed by SIGKILL; restarting in ..."
    t_respawn: float = None      # supervisor: "restarting NAME (restart n)"
    new_pid: int = None
    t_output: float = None       # first output of the new node seen by the watcher
    t_output_bag: float = None   # first output of the new node in the bag (kinematics: None)
    backoff: float = None        # the delay the supervisor printed [s]
    standby_pid: int = None      # the warm standby that became the node (None: a cold start)

    @property
    def restart_s(self):
        """
        Seconds from the kill to the node's first output again (None if never).

        The first message of its stream in the bag (the recorder's receive time), for the
        kinematics node (no stream) the first FK answer the watcher got.
        """
        t = self.t_output_bag if self.t_output_bag is not None else self.t_output
        return None if t is None else t - self.t_kill

    @property
    def watcher_restart_s(self):
        """Seconds from the kill to the node's first output seen by the watcher."""
        return None if self.t_output is None else self.t_output - self.t_kill


@dataclass
class KillNodesResult:
    """Figures of :func:`kill_nodes_run`."""

    kills: list = field(default_factory=list)
    gaps: dict = field(default_factory=dict)           # topic: (gap [s], at [s]) in the bag
    gaps_watcher: dict = field(default_factory=dict)   # the same seen by the watcher
    counts_bag: dict = field(default_factory=dict)
    counts_watcher: dict = field(default_factory=dict)
    # topic: receive times [s] of messages the watcher got but the bag lacks, outside the
    # restart windows (a loss of the recorder) and inside them (the recorder matched the
    # restarted publisher later than the watcher did)
    missing_in_bag: dict = field(default_factory=dict)
    lost_at_rediscovery: dict = field(default_factory=dict)
    windows: dict = field(default_factory=dict)  # topic: [(kill - IN_FLIGHT_S, message again)]
    # topic: per kill of a node feeding it, (kill [s], the bag's gap that the restarted node's
    # first message ends [s], that message's receive time in the bag [s from the kill], the
    # same in the separate subscriber)
    restart_gaps: dict = field(default_factory=dict)
    t_back: float = None            # 0.5 s after the last restart window closed [s]
    tail_counts: dict = field(default_factory=dict)  # topic: (bag, watcher) stamped after t_back
    missing_in_watcher: dict = field(default_factory=dict)
    # topic: (gap [s], start [s]) > STALL_GAP_S in the bag outside the topic's restart windows
    gaps_elsewhere: dict = field(default_factory=dict)
    exit_code: int = None
    stop_s: float = None
    text: str = ''
    timed_lines: list = field(default_factory=list)    # [(wall time [s], line)] of the run

    def around(self, t, before=3.0, after=3.0):
        """
        What happened near wall time ``t`` [s], as text for a failed assertion.

        The kills (seconds relative to ``t``) and the entry script's lines within
        [t - before, t + after] (supervisor, standbys and nodes), each with its time from ``t``.
        """
        kills = ', '.join(f'{k.node} {k.t_kill - t:+.2f} s' for k in self.kills)
        lines = [f'{tl - t:+7.2f} {line}' for tl, line in self.timed_lines
                 if t - before <= tl <= t + after]
        return f'kills: {kills}\n' + '\n'.join(lines)


def _wait_output(watcher, topic, t_after, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        t = first_after(watcher.times(topic), t_after)
        if t is not None:
            return t
        time.sleep(0.02)
    return None


def _wait_standbys_ready(run, count, timeout):
    """Wait up to ``timeout`` [s] until ``count`` standbys have printed STANDBY_READY in all."""
    deadline = time.monotonic() + timeout
    while run.text.count(STANDBY_READY) < count:
        if time.monotonic() > deadline or run.proc.poll() is not None:
            return False
        time.sleep(0.05)
    return True


def kill_nodes_run(bag, domain_id, victims=VICTIMS, settle=2.0, tail=3.0, ready_timeout=60.0,
                   restart_timeout=10.0, log=None, bringup_args=()):
    """
    Walk with recording, SIGKILL each of ``victims`` in turn, then SIGINT; the figures.

    After each kill: wait (at most ``restart_timeout`` [s]) for the node's output, then
    ``settle`` [s] of running and until the warm standbys are all ready again (at most
    ``ready_timeout`` [s]) before the next kill; ``tail`` [s] more after the last one.
    ``bringup_args``: more arguments of the entry script (``--no-standby``: cold restarts).
    """
    log = log or (lambda text: None)
    res = KillNodesResult()
    watcher = Watcher(domain_id)
    run = None
    try:
        run = EntryScriptRun('--motion', 'walk', '--record', str(bag), '--domain-id',
                             str(domain_id), *bringup_args)
        if run.wait_for(r'playing walk:', ready_timeout) is None:
            raise RuntimeError(f'the suite never played the walk:\n{run.text}')
        if _wait_output(watcher, registry.COMPUTE_FK, time.time() - 1.0, 10.0) is None:
            raise RuntimeError('no FK answer before the kills')
        time.sleep(settle)
        options = build_parser().parse_args(list(bringup_args))
        standbys = 0 if options.no_standby else max(0, options.standbys)
        for done, name in enumerate(victims):
            # Each kill meets a ready warm standby, as a single failure would: the one used by
            # the previous kill is replaced by a fresh one, whose start-up (imports, discovery)
            # takes 1-5 s here, longer than the settle time on a slow VM.
            if standbys and not _wait_standbys_ready(run, standbys + done, ready_timeout):
                log(f'{name}: fewer than {standbys} warm standbys ready; killing anyway')
            victim = run.child(name)
            if victim is None:
                raise RuntimeError(f'no process for {name}:\n{run.text}')
            k = Kill(name, victim.pid, time.time())
            victim.send_signal(signal.SIGKILL)
            k.t_reported = run.wait_for(rf'{name} \(pid {victim.pid}\) killed by SIGKILL',
                                        restart_timeout, k.t_kill - 0.5)
            k.t_respawn = run.wait_for(rf'restarting {name} \(restart', restart_timeout,
                                       k.t_kill - 0.5)
            m = re.search(rf'{name} \(pid {victim.pid}\) killed by SIGKILL; restarting in '
                          r'([\d.]+) s', run.text)
            k.backoff = float(m.group(1)) if m else None
            m = re.search(rf'restarting {name} \(restart \d+\) in the warm standby '
                          r'\(pid (\d+)\)', run.text[run.text.rfind(f'pid {victim.pid}'):])
            k.standby_pid = int(m.group(1)) if m else None
            new = run.child(name, not_pid=victim.pid)
            k.new_pid = new.pid if new is not None else None
            # (For a stream, compare() replaces this receive time by the first message stamped
            # after the kill; waiting for it here only paces the kills.)
            k.t_output = _wait_output(watcher, NODE_OUTPUT[name], k.t_kill + KILL_TAKES_S,
                                      restart_timeout)
            res.kills.append(k)
            log(f'killed {name}: restart {k.restart_s}')
            if name == 'hubo_trajectory':        # the bringup plays the walk again
                run.wait_for(r'playing walk:', restart_timeout, k.t_kill)
            time.sleep(settle)
        time.sleep(tail)
        res.exit_code, res.stop_s = run.interrupt()
        time.sleep(1.0)            # the watcher's last messages
    finally:
        if run is not None:
            run.stop()
            res.text, res.timed_lines = run.text, run.timed_lines()
        watcher.close()
    compare(res, read_bag_streams(bag), watcher.received)
    return res


def compare(res, streams, received):
    """
    Fill ``res`` (its ``kills`` given) from the bag's and the separate subscriber's messages.

    ``streams`` and ``received``: topic -> [(receive time [ns], header stamp [ns])] of the bag
    and of the separate subscriber.
    """
    for k in res.kills:
        topic = NODE_OUTPUT[k.node]
        if topic in streams:
            k.t_output_bag = first_stamped_after(streams[topic], k.t_kill + KILL_TAKES_S)
            k.t_output = first_stamped_after(received[topic], k.t_kill + KILL_TAKES_S)
    t_back = 0.0
    for topic in STREAMS:
        in_bag = streams[topic]
        got = list(received[topic])
        times = sorted(t * 1e-9 for t, _ in in_bag)
        res.counts_bag[topic] = len(in_bag)
        res.counts_watcher[topic] = len(got)
        res.gaps[topic] = longest_gap(times)
        res.gaps_watcher[topic] = longest_gap(sorted(t * 1e-9 for t, _ in got))
        # Restart windows of the topic: from just before a kill of a node feeding it (its last
        # sample may be half delivered, IN_FLIGHT_S) until both the bag and the watcher have
        # the restarted node's messages; in header stamps, until the bag's first message of
        # the restarted node (from there on the recorder is matched, reliable and in order).
        kills = [k.t_kill for k in res.kills if topic in INTERRUPTS[k.node]]
        windows, stamp_windows, res.restart_gaps[topic] = [], [], []
        for t in kills:
            bag_after = first_stamped_after(in_bag, t + KILL_TAKES_S)
            w_after = first_stamped_after(got, t + KILL_TAKES_S)
            windows.append((t - IN_FLIGHT_S,
                            max(bag_after or float('inf'), w_after or float('inf'))))
            cut = int((t + KILL_TAKES_S) * 1e9)
            stamp_windows.append((int((t - IN_FLIGHT_S) * 1e9),
                                  min((s for _, s in in_bag if s > cut), default=2 ** 63)))
            before = None if bag_after is None else \
                max((x for x in times if x < bag_after), default=None)
            res.restart_gaps[topic].append((
                t, None if before is None else bag_after - before,
                None if bag_after is None else bag_after - t,
                None if w_after is None else w_after - t))
        res.windows[topic] = windows
        t_back = max([t_back] + [end for _, end in windows])
        bag_stamps = {s for _, s in in_bag}
        w_stamps = {s for _, s in got}
        # Messages published before both subscribers were matched count for neither.
        start = max(min(bag_stamps, default=0), min(w_stamps, default=0))
        missing = [(r * 1e-9, s) for r, s in got if s >= start and s not in bag_stamps]
        in_window = [any(a <= s < b for a, b in stamp_windows) for _, s in missing]
        res.lost_at_rediscovery[topic] = sorted(r for (r, _), w in zip(missing, in_window) if w)
        res.missing_in_bag[topic] = sorted(r for (r, _), w in zip(missing, in_window) if not w)
        res.missing_in_watcher[topic] = sorted(
            r * 1e-9 for r, s in in_bag if s >= start and s not in w_stamps)
        res.gaps_elsewhere[topic] = [
            (round(b - a, 3), a) for a, b in zip(times[:-1], times[1:])
            if b - a > STALL_GAP_S and not any(a <= end and b >= t0 for t0, end in windows)]
    # After the last restart both subscribers are matched to every publisher: same messages.
    # (Counted by header stamp, so a message near the boundary counts for both or neither.)
    # (inf when a restarted node's output never came back: no tail, and the tests say why.)
    res.t_back = t_back + 0.5
    cut = res.t_back * 1e9
    for topic in STREAMS:
        res.tail_counts[topic] = (sum(1 for _, s in streams[topic] if s > cut),
                                  sum(1 for _, s in received[topic] if s > cut))


@dataclass
class RecorderKillResult:
    """Figures of :func:`recorder_kill_run`."""

    t_kill: float = None
    recovered: dict = field(default_factory=dict)        # topic: messages read back
    before_kill: dict = field(default_factory=dict)      # topic: watcher messages before the kill
    lost: dict = field(default_factory=dict)        # topic: of those, not in the recovered bag
    lost_times: dict = field(default_factory=dict)  # topic: watcher receive times [s] of those
    lost_window_s: float = None      # kill time - last log time in the recovered bag [s]
    mcap_bytes: int = 0
    chunks: list = field(default_factory=list)     # (first, last log time [s]) per chunk
    metadata_written: bool = None
    recorder_restarts: list = field(default_factory=list)   # supervisor lines after the kill
    suite_alive_s: float = None      # seconds the suite ran on after the kill before stopping
    exit_code: int = None
    text: str = ''


def recorder_kill_run(bag, recovered, domain_id, record_s=4.0, after_s=3.0,
                      ready_timeout=60.0, log=None):
    """
    Walk with recording, SIGKILL the recorder after ``record_s`` [s], recover the bag.

    The entry script runs on for ``after_s`` [s] after the kill (its recorder restarts are
    collected), then gets SIGINT.
    """
    from hubo_bringup.bag import recover_bag
    log = log or (lambda text: None)
    res = RecorderKillResult()
    watcher = Watcher(domain_id, fk=False)
    run = None
    try:
        run = EntryScriptRun('--motion', 'walk', '--record', str(bag), '--domain-id',
                             str(domain_id))
        if run.wait_for(r'playing walk:', ready_timeout) is None:
            raise RuntimeError(f'the suite never played the walk:\n{run.text}')
        time.sleep(record_s)
        victim = run.child('hubo_recorder')
        if victim is None:
            raise RuntimeError(f'no recorder process:\n{run.text}')
        res.t_kill = time.time()
        victim.send_signal(signal.SIGKILL)
        deadline = time.monotonic() + after_s
        while time.monotonic() < deadline and run.proc.poll() is None:
            time.sleep(0.05)
        res.suite_alive_s = time.time() - res.t_kill
        if run.proc.poll() is None:
            res.exit_code, _ = run.interrupt()
        else:
            res.exit_code = run.proc.returncode
    finally:
        if run is not None:
            run.stop()
            res.text = run.text
        watcher.close()
    res.recorder_restarts = [line for t, line in run.timed_lines()
                             if t > res.t_kill and 'recorder' in line and
                             ('restart' in line or 'exists' in line or 'failed' in line)]
    res.metadata_written = (Path(bag) / 'metadata.yaml').is_file()
    res.mcap_bytes = sum(p.stat().st_size for p in Path(bag).glob('*.mcap'))
    res.chunks = mcap_chunks(next(Path(bag).glob('*.mcap')))
    recover_bag(bag, recovered)
    streams = read_bag_streams(recovered)
    last = max((t for s in streams.values() for t, _ in s), default=None)
    res.lost_window_s = None if last is None else res.t_kill - last * 1e-9
    t_kill_ns = int(res.t_kill * 1e9)
    for topic in STREAMS:
        stamps = {s for _, s in streams[topic]}
        got = [(r, s) for r, s in watcher.received[topic] if r < t_kill_ns]
        start = min(stamps, default=None)
        if start is not None:
            got = [(r, s) for r, s in got if s >= start]
        res.recovered[topic] = len(streams[topic])
        res.before_kill[topic] = len(got)
        res.lost_times[topic] = sorted(r * 1e-9 for r, s in got if s not in stamps)
        res.lost[topic] = len(res.lost_times[topic])
    log(f'recorder killed: lost {res.lost}')
    return res
