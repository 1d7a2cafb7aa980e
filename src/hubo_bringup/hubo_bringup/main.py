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
from dataclasses import dataclass
from datetime import datetime
import os
from pathlib import Path
import signal
import sys
import time

from hubo_common import dds
from hubo_description import registry

from .schedule import Playlist
from .suite import (child_environment, DASHBOARD, default_params_file, module_available,
                    node_command, NODES, parse_motions, RECORDER, select_nodes, SINGLE_PROCESS)
from .supervisor import ProcessSpec, RestartPolicy, Supervisor

READY_TIMEOUT_S = 60.0
# [s] The first motion waits at most this long, once the nodes are up, for the warm standbys
# to join, so that their start-up (CPU, discovery) falls before the walk. Under the stock
# LOCALHOST settings (HUBO_DDS=localhost) every participant that joins also stalls the others'
# sends for up to 0.37 s (Fast DDS's shared-memory port health check, docs/benchmarks.md).
STANDBY_JOIN_WAIT_S = 20.0
STANDBY_MODULE = 'hubo_bringup.standby'


def build_parser():
    """Build the command-line interface."""
    p = argparse.ArgumentParser(prog='hubo-bringup', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--only', default='', help='comma-separated nodes to start '
                   f'({", ".join(NODES)}); default all')
    p.add_argument('--without', default='', help='comma-separated nodes not to start')
    p.add_argument('--motion', default=registry.MOTION_WALK,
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
    p.add_argument('--dashboard', action='store_true',
                   help='also serve the web dashboard (hubo_dashboard; its URL is printed)')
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


def build_specs(keys, params_file, single_process, bag, modules=None, dashboard=False):
    """Process specs of the suite (nodes first, the recorder last; the dashboard if asked)."""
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
    if dashboard:
        specs.append(ProcessSpec(DASHBOARD.name, node_command(DASHBOARD.module, DASHBOARD.name,
                                                              params_file)))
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


@dataclass
class Suite:
    """What one run starts: node keys, their modules, the parameter file, the bag, the motions."""

    keys: list              # of NODES, in start order
    modules: dict           # {key: Python module run as the node}
    params_file: Path
    bag: Path               # None: not recording
    env: dict               # the children's environment
    playlist: Playlist      # None: no motion to play


def resolve_suite(args):
    """
    Resolve the suite that ``args`` ask for; None (the reason printed) when it cannot start.

    Applies ``--domain-id`` and the DDS profile to this process too (its own node).
    """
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
        return None
    params_file = Path(args.params_file or default_params_file()).resolve()
    if not params_file.is_file():
        print(f'[bringup] parameter file {params_file} not found', file=sys.stderr)
        return None
    bag = bag_path_for(args.record) if args.record else None
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    peers = [a.strip() for a in args.static_peers.split(',') if a.strip()]
    env = child_environment(static_peers=peers)
    dds.apply(peers)           # this process's own node (readiness, play_motion) too
    playlist = Playlist(motions, args.duration, args.once, args.speed) if motions else None
    return Suite(keys, modules, params_file, bag, env, playlist)


def make_supervisor(args, suite, restarted):
    """Build the suite's Supervisor (stopped by SIGINT/SIGTERM); restarts go to ``restarted``."""
    specs = build_specs(suite.keys, suite.params_file, args.single_process, suite.bag,
                        suite.modules, args.dashboard)
    # Preloading imports a module, i.e. runs its top level: only the suite's own node modules.
    standby = None if args.no_standby or args.standbys <= 0 else standby_spec(
        specs, [suite.modules[k] for k in suite.keys if suite.modules[k] == NODES[k].module],
        [s.name for s in specs])
    sup = Supervisor(specs, RestartPolicy(max_restarts=args.max_restarts), base_env=suite.env,
                     on_start=lambda name, n: restarted.append(name) if n > 1 else None,
                     standby=standby, standby_count=max(0, args.standbys))
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda s, f: sup.request_stop(s))
    return sup


class RunLoop:
    """
    One run's supervision loop: wait until the suite is up, then play the motions.

    Each step returns None to go on, or the exit code of a run that is over (0 done, 1 failed).
    """

    def __init__(self, args, suite, sup, conductor, restarted, t0):
        self.args, self.suite, self.sup, self.conductor = args, suite, sup, conductor
        self.playlist = suite.playlist
        self.restarted = restarted
        self.t0 = t0            # when the suite was started [s, monotonic]
        self.ready = False
        self.t_up = None        # when the nodes were first all up [s, monotonic]

    def run(self):
        """Step until the supervisor stops or a step ends the run; return the exit code."""
        while self.sup.poll():
            self.conductor.spin(0.05)
            now = time.monotonic()
            code = self.play(now) if self.ready else self.wait_until_ready(now)
            if code is not None:
                return code
        return 0

    def wait_until_ready(self, now):
        """Note the suite up (status line, first motion) or give up after --ready-timeout."""
        sup, playlist = self.sup, self.playlist
        missing = self.conductor.missing()
        first = playlist is not None and playlist.t_start is None
        if not missing and first and sup.standbys_pending():
            if self.t_up is None:
                self.t_up = now
                sup.say(f'nodes up; waiting for {sup.standbys_pending()} warm '
                        'standby(s) to join before the first motion')
            if now - self.t_up < STANDBY_JOIN_WAIT_S:
                return None
        if not missing:
            self.ready = True
            if playlist is None or playlist.t_start is None:
                sup.say(status_line(sup, now - self.t0, self.suite.bag, self.suite.params_file,
                                    playlist, self.args))
                if playlist is not None:
                    playlist.start(now)
            else:
                sup.say(f'up again: {sup.status()}')
        elif now - self.t0 > self.args.ready_timeout:
            sup.say(f'not ready after {self.args.ready_timeout:g} s, missing: '
                    f'{", ".join(missing)}; stopping')
            return 1
        return None

    def play(self, now):
        """Request the motion due, follow its answer; after a node restart, wait for it again."""
        sup, playlist = self.sup, self.playlist
        if playlist is None:
            duration = self.args.duration
            return 0 if duration is not None and now - self.t0 >= duration else None
        if self.restarted:
            if NODES['trajectory'].name in self.restarted or \
                    SINGLE_PROCESS.name in self.restarted:
                self.ready = False
                playlist.replay(now)
                sup.say(f'trajectory node restarted: playing {playlist.current} again once '
                        'it is up')
            self.restarted.clear()
            return None
        if playlist.finished(now):
            sup.say('done playing')
            return 0
        request = playlist.due(now)
        if request is not None:
            self.conductor.request(request[0], request[1], playlist.speed)
            self.conductor.disturb(self.args.disturbance)
        done, res = self.conductor.response()
        if not done:
            return None
        if res is None or not res.success:
            why = 'no answer' if res is None else res.message
            sup.say(f'play_motion {playlist.current} failed: {why}; stopping')
            return 1
        sup.say(f'playing {playlist.current}: {res.message} ({res.duration:.2f} s per pass)')
        playlist.played(time.monotonic(), res.duration)
        return None


def write_report_if_asked(args, bag, say):
    """After a recorded run with ``--report``: write the report of ``bag``."""
    if bag is None or args.report is None or not bag.exists():
        return
    from . import report        # the plotting stack only for a run that writes the report
    out = Path(args.report) if args.report else bag / 'report'
    say(f'report: {report.write_report(bag, out)}')


def run(args):
    """Start, supervise and stop the suite as ``args`` say; return the exit code."""
    suite = resolve_suite(args)
    if suite is None:
        return 2
    restarted = []
    sup = make_supervisor(args, suite, restarted)
    # rclpy comes in only once the options are good and this process's DDS settings applied.
    from .conductor import Conductor
    page = dashboard_url(suite.params_file) if args.dashboard else None
    conductor = Conductor(suite.keys, suite.bag is not None,
                          None if page is None or page.endswith(':0/') else page)
    t0 = time.monotonic()
    sup.start()
    try:
        code = RunLoop(args, suite, sup, conductor, restarted, t0).run()
    finally:
        sup.request_stop(signal.SIGINT)
        took = sup.shutdown()
        conductor.close()
    code = max(code, sup.exit_code())
    sup.say(f'stopped in {took:.1f} s; exit code {code}'
            + (f'; bag: {suite.bag}' if suite.bag is not None else ''))
    write_report_if_asked(args, suite.bag, sup.say)
    return code


def dashboard_url(params_file):
    """Return the dashboard's address for the parameters of ``params_file``."""
    from hubo_dashboard.settings import page_url
    import yaml
    with open(params_file, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream) or {}
    return page_url(raw.get(registry.NODE_DASHBOARD, {}).get('ros__parameters', {}))


def status_line(sup, took, bag, params_file, playlist, args):
    """Compose the one readable line printed when the suite is up."""
    domain = os.environ.get('ROS_DOMAIN_ID', '0')
    parts = [f'ready in {took:.1f} s: {sup.status()}',
             f'domain {domain}' + (' (single process)' if args.single_process else ''),
             playlist.describe() if playlist else 'no motion',
             f'recording to {bag}' if bag else 'not recording',
             f'params {params_file}']
    if args.dashboard:
        parts.append(f'dashboard {dashboard_url(params_file)}')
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
