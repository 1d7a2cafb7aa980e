"""
``hubo-bringup``: start the suite, wait until it is up, play motions, record, stop cleanly.

What ``ros2 launch`` would do, as one Python entry script (launch is not available here)::

    hubo-bringup                              # all nodes, walk looping until Ctrl-C
    hubo-bringup --motion all --once --record /tmp/hubo_bag --report
    hubo-bringup --only kinematics            # just the IK/FK services
    hubo-bringup --single-process --duration 10

Every node runs as its own process (``python -m hubo_<pkg>.node --ros-args -r __node:=NAME
--params-file FILE``), supervised by :class:`hubo_bringup.supervisor.Supervisor`: output
prefixed with the node name, restarts with backoff, SIGINT/SIGTERM forwarded, exit code 1 when a
node failed for good (or the suite never became ready, or a motion was refused).
DDS stays on loopback: every process runs on the suite's Fast DDS profile
(:mod:`hubo_common.dds`; ``--static-peers`` adds the named machines).
"""

import argparse
from datetime import datetime
import json
import os
from pathlib import Path
import signal
import sys
import time

from hubo_common import dds
from hubo_description import registry

from .schedule import Playlist
from .suite import (child_environment, default_params_file, module_available, node_command, NODES,
                    parse_motions, RECORDER, select_nodes, SINGLE_PROCESS)
from .supervisor import ProcessSpec, RestartPolicy, Supervisor

READY_TIMEOUT_S = 60.0
# [s] The first motion waits at most this long, once the nodes are up, for the warm standbys
# to join, so that their start-up (CPU, discovery) falls before the walk. Under the stock
# LOCALHOST settings (HUBO_DDS=localhost) every participant that joins also stalls the others'
# sends for up to 0.37 s (Fast DDS's shared-memory port health check, docs/benchmarks.md).
STANDBY_JOIN_WAIT_S = 20.0
STANDBY_MODULE = 'hubo_bringup.standby'
PLAY_RETRY_S = 2.0
PLAY_ATTEMPTS = 5


def build_parser():
    """Build the command-line interface."""
    p = argparse.ArgumentParser(prog='hubo-bringup', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--only', default='', help='comma-separated nodes to start '
                   f'({", ".join(NODES)}); default all')
    p.add_argument('--without', default='', help='comma-separated nodes not to start')
    p.add_argument('--motion', default='walk',
                   help='motion(s) to play, comma-separated, or "all" (default walk); '
                        '"none" plays nothing')
    p.add_argument('--duration', type=float, default=None,
                   help='stop by itself after this many seconds of playing [s]')
    p.add_argument('--once', action='store_true',
                   help='play each motion once, then stop by itself')
    p.add_argument('--speed', type=float, default=1.0, help='playback speed factor (> 0)')
    p.add_argument('--domain-id', type=int, default=None, help='ROS_DOMAIN_ID for the suite')
    p.add_argument('--params-file', type=Path, default=None,
                   help='ROS 2 parameter YAML for all nodes (default: share/hubo_bringup/'
                        'config/hubo.yaml)')
    p.add_argument('--record', type=Path, default=None, metavar='DIR',
                   help='record a bag: DIR is the bag (when it does not exist) or the folder '
                        'that gets a new time-stamped bag')
    p.add_argument('--report', nargs='?', const='', default=None, metavar='OUT',
                   help='after a recorded run, write the report (default BAG/report)')
    p.add_argument('--single-process', action='store_true',
                   help='run all nodes in one process on a MultiThreadedExecutor')
    p.add_argument('--max-restarts', type=int, default=5,
                   help='restarts in a row before a node has failed for good')
    p.add_argument('--standbys', type=int, default=2, metavar='N',
                   help='warm standby processes kept (default 2): a crashed node restarts in one '
                        '(imports done, DDS participant discovered already) in about 0.3 s')
    p.add_argument('--no-standby', action='store_true',
                   help='restart crashed nodes cold, as new processes (--standbys 0)')
    p.add_argument('--module', action='append', default=[], metavar='NODE=MODULE',
                   help='run MODULE instead of hubo_<pkg>.node for NODE (tests, alternatives)')
    p.add_argument('--static-peers', default='', metavar='ADDR[,ADDR]',
                   help='for a suite split over machines: addresses of the other machines '
                        '(discovery stays unicast: localhost plus these peers)')
    p.add_argument('--disturbance', type=float, default=0.0, metavar='RAD',
                   help='at the start of each motion, displace both swing-leg hip axes of the '
                        'vibration plant by RAD [rad] so that the damping shows (0: off)')
    p.add_argument('--ready-timeout', type=float, default=READY_TIMEOUT_S,
                   help='seconds to wait for every node and service [s]')
    return p


def bag_path_for(record):
    """Choose the bag of ``--record DIR`` (a new bag inside an existing dir)."""
    record = Path(record).expanduser().resolve()
    if record.exists():
        if (record / 'metadata.yaml').exists() or not record.is_dir():
            raise ValueError(f'{record} is already a bag or a file; give a new path')
        return record / datetime.now().strftime('hubo_%Y%m%d_%H%M%S')
    return record


def module_overrides(items):
    """
    ``{key: module}`` from ``--module key=module`` items.

    >>> module_overrides(['dynamics=my_pkg.node'])
    {'dynamics': 'my_pkg.node'}
    """
    out = {}
    for item in items:
        key, sep, module = item.partition('=')
        if not sep or key not in NODES or not module:
            raise ValueError(f'--module wants NODE=MODULE with NODE in {", ".join(NODES)}: '
                             f'{item!r}')
        out[key] = module
    return out


def build_specs(keys, params_file, single_process, bag, modules=None):
    """Process specs of the suite (nodes first, the recorder last)."""
    modules = modules or {}
    specs = []
    if single_process:
        cmd = [sys.executable, '-m', SINGLE_PROCESS.module, '--nodes', ','.join(keys),
               '--ros-args', '--params-file', str(params_file)]
        specs.append(ProcessSpec(SINGLE_PROCESS.name, cmd))
    else:
        for key in keys:
            info = NODES[key]
            module = modules.get(key, info.module)
            specs.append(ProcessSpec(info.name, node_command(module, info.name, params_file),
                                     warm=True))
    if bag is not None:
        specs.append(ProcessSpec(RECORDER.name, node_command(
            RECORDER.module, RECORDER.name, params_file, ['-p', f'bag_path:={bag}']), stage=1))
    return specs


def standby_spec(specs, modules, expect):
    """
    Build the warm standby's spec (``python -m hubo_bringup.standby``); None if none is due.

    It preloads ``modules`` and reports ready once the nodes named in ``expect`` are visible.
    """
    if not any(s.warm for s in specs):
        return None
    cmd = [sys.executable, '-m', STANDBY_MODULE, '--preload', ','.join(modules),
           '--expect', ','.join(expect)]
    return ProcessSpec('standby', cmd, restart=True, essential=False)


class SuiteClient:
    """The entry script's own small ROS node: readiness checks and /hubo/play_motion calls."""

    def __init__(self, keys, record, say):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        self.rclpy = rclpy
        self.node = rclpy.create_node('hubo_bringup')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.say = say
        self.expected = [NODES[k].name for k in keys] + ([RECORDER.name] if record else [])
        self.services = [s for k in keys for s in NODES[k].services]
        self.clients = {}
        from hubo_common.ros import SERVICE_QOS
        from hubo_interfaces.srv import PlayMotion
        self.PlayMotion = PlayMotion
        if 'trajectory' in keys:
            self.play_client = self.node.create_client(PlayMotion, registry.PLAY_MOTION,
                                                       qos_profile=SERVICE_QOS)
        else:
            self.play_client = None
        from hubo_interfaces.srv import InjectDisturbance
        self.InjectDisturbance = InjectDisturbance
        self.disturb_client = self.node.create_client(
            InjectDisturbance, registry.INJECT_DISTURBANCE, qos_profile=SERVICE_QOS) \
            if 'vibration' in keys else None
        self._future = None
        self._future_t = None
        self.recorder_counts = {}
        # With the trajectory node running every node streams: the first motion waits until
        # the recorder receives each stream (its DDS discovery of each publisher is done).
        self.recorded_streams = [t for k in keys for t in NODES[k].streams] \
            if record and 'trajectory' in keys else []
        from rclpy.qos import DurabilityPolicy, QoSProfile
        from std_msgs.msg import String
        self.String = String
        self.motion_pub = self.node.create_publisher(String, registry.BRINGUP_MOTION, QoSProfile(
            depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        if record:
            self.node.create_subscription(String, registry.RECORDER_STATUS, self._on_status, 10)

    def _on_status(self, msg):
        try:
            self.recorder_counts = dict(json.loads(msg.data).get('counts', {}))
        except (ValueError, AttributeError):
            pass

    def spin(self, timeout=0.05):
        """Process callbacks for at most ``timeout`` [s]."""
        self.executor.spin_once(timeout_sec=timeout)

    def missing(self):
        """Nodes and services not yet visible (empty when everything is up)."""
        names = {n for n, _ in self.node.get_node_names_and_namespaces()}
        services = {n for n, _ in self.node.get_service_names_and_types()}
        missing = [n for n in self.expected if n not in names]
        missing += [s for s in self.services if s not in services]
        missing += [f'recorder receiving {t}' for t in self.recorded_streams
                    if not self.recorder_counts.get(t)]
        if self.play_client is not None and not self.play_client.service_is_ready():
            missing.append('/hubo/play_motion (client)')
        return missing

    def request(self, motion, loop, speed):
        """Ask for ``motion`` with /hubo/play_motion (asynchronously; resent if unanswered)."""
        self._request = self.PlayMotion.Request(motion=motion, loop=bool(loop),
                                                speed=float(speed))
        self._attempts = 0
        self.motion_pub.publish(self.String(data=motion))
        self._send()

    def disturb(self, angle):
        """Displace both hip axes of the vibration plant by ``angle`` [rad] (fire and forget)."""
        if self.disturb_client is not None and angle and self.disturb_client.service_is_ready():
            self.disturb_client.call_async(self.InjectDisturbance.Request(
                axis='', kind='angle', magnitude=float(angle)))

    def _send(self):
        self._future = self.play_client.call_async(self._request)
        self._future_t = time.monotonic()
        self._attempts += 1

    def response(self):
        """
        ``(done, response_or_None)``; None when PLAY_ATTEMPTS tries went unanswered.

        A request to a trajectory node that was just restarted can go to the dead process
        (DDS still lists it until its lease expires): an unanswered request is sent again
        after PLAY_RETRY_S seconds.
        """
        if self._future is None:
            return False, None
        if self._future.done():
            fut, self._future = self._future, None
            return True, fut.result()
        if time.monotonic() - self._future_t > PLAY_RETRY_S:
            self.node.get_logger().debug('play_motion unanswered, sending again')
            self._future.cancel()
            if self._attempts >= PLAY_ATTEMPTS:
                self._future = None
                return True, None
            self._send()
        return False, None

    def close(self):
        """Destroy the node, shut rclpy down."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def run(args):
    """Start, supervise and stop the suite as ``args`` say; return the exit code."""
    keys = select_nodes([s for s in args.only.split(',') if s],
                        [s for s in args.without.split(',') if s])
    motions = [] if args.motion == 'none' or 'trajectory' not in keys else \
        parse_motions(args.motion)
    modules = {k: NODES[k].module for k in keys}
    modules.update(module_overrides(args.module))
    missing = [modules[k] for k in keys if not module_available(modules[k])]
    if missing:
        print(f'[bringup] cannot start: module(s) {", ".join(missing)} not found '
              '(is the workspace built and sourced?)', file=sys.stderr)
        return 2
    params_file = Path(args.params_file or default_params_file()).resolve()
    if not params_file.is_file():
        print(f'[bringup] parameter file {params_file} not found', file=sys.stderr)
        return 2
    bag = bag_path_for(args.record) if args.record else None
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    peers = [a.strip() for a in args.static_peers.split(',') if a.strip()]
    env = child_environment(static_peers=peers)
    dds.apply(peers)           # this process's own node (readiness, play_motion) too
    playlist = Playlist(motions, args.duration, args.once, args.speed) if motions else None

    restarted = []
    specs = build_specs(keys, params_file, args.single_process, bag, modules)
    # Preloading imports a module, i.e. runs its top level: only the suite's own node modules.
    standby = None if args.no_standby or args.standbys <= 0 else standby_spec(
        specs, [modules[k] for k in keys if modules[k] == NODES[k].module],
        [s.name for s in specs])
    sup = Supervisor(specs, RestartPolicy(max_restarts=args.max_restarts), base_env=env,
                     on_start=lambda name, n: restarted.append(name) if n > 1 else None,
                     standby=standby, standby_count=max(0, args.standbys))
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda s, f: sup.request_stop(s))

    client = SuiteClient(keys, bag is not None, sup.say)
    code = 0
    t0 = time.monotonic()
    sup.start()
    ready = False
    t_up = None       # when the nodes were first all up [s, monotonic]
    try:
        while sup.poll():
            client.spin(0.05)
            now = time.monotonic()
            if not ready:
                missing = client.missing()
                first = playlist is not None and playlist.t_start is None
                if not missing and first and sup.standbys_pending():
                    if t_up is None:
                        t_up = now
                        sup.say(f'nodes up; waiting for {sup.standbys_pending()} warm '
                                'standby(s) to join before the first motion')
                    if now - t_up < STANDBY_JOIN_WAIT_S:
                        continue
                if not missing:
                    ready = True
                    if playlist is None or playlist.t_start is None:
                        sup.say(status_line(sup, now - t0, bag, params_file, playlist, args))
                        if playlist is not None:
                            playlist.start(now)
                    else:
                        sup.say(f'up again: {sup.status()}')
                elif now - t0 > args.ready_timeout:
                    sup.say(f'not ready after {args.ready_timeout:g} s, missing: '
                            f'{", ".join(missing)}; stopping')
                    code = 1
                    break
                continue
            if playlist is None:
                if args.duration is not None and now - t0 >= args.duration:
                    break
                continue
            if restarted:
                if NODES['trajectory'].name in restarted or SINGLE_PROCESS.name in restarted:
                    ready = False
                    playlist.replay(now)
                    sup.say('trajectory node restarted: playing '
                            f'{playlist.current} again once it is up')
                restarted.clear()
                continue
            if playlist.finished(now):
                sup.say('done playing')
                break
            request = playlist.due(now)
            if request is not None:
                client.request(request[0], request[1], playlist.speed)
                client.disturb(args.disturbance)
            done, res = client.response()
            if done:
                if res is None or not res.success:
                    why = 'no answer' if res is None else res.message
                    sup.say(f'play_motion {playlist.current} failed: {why}; stopping')
                    code = 1
                    break
                sup.say(f'playing {playlist.current}: {res.message} '
                        f'({res.duration:.2f} s per pass)')
                playlist.played(time.monotonic(), res.duration)
    finally:
        sup.request_stop(signal.SIGINT)
        took = sup.shutdown()
        client.close()
    code = max(code, sup.exit_code())
    sup.say(f'stopped in {took:.1f} s; exit code {code}'
            + (f'; bag: {bag}' if bag is not None else ''))
    if bag is not None and args.report is not None and bag.exists():
        from . import report
        out = Path(args.report) if args.report else bag / 'report'
        index = report.write_report(bag, out)
        sup.say(f'report: {index}')
    return code


def status_line(sup, took, bag, params_file, playlist, args):
    """Compose the one readable line printed when the suite is up."""
    domain = os.environ.get('ROS_DOMAIN_ID', '0')
    parts = [f'ready in {took:.1f} s: {sup.status()}',
             f'domain {domain}' + (' (single process)' if args.single_process else ''),
             playlist.describe() if playlist else 'no motion',
             f'recording to {bag}' if bag else 'not recording',
             f'params {params_file}']
    return ' | '.join(parts)


def main(argv=None):
    """Console script ``hubo-bringup``."""
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except ValueError as err:
        print(f'[bringup] {err}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
