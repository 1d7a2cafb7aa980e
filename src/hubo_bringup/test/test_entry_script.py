"""hubo-bringup end to end with stand-in nodes: status line, duration, restart, SIGINT, bag."""

import os
import re
import signal
import subprocess
import sys
import time

from hubo_bringup.bag import bag_summary, flushed_log_times, read_messages
from hubo_bringup.main import (bag_path_for, build_parser, build_specs, dashboard_url, main,
                               standby_spec)
from hubo_bringup.single_process import node_factory
from hubo_bringup.suite import NODES
from hubo_bringup.testing import EntryScriptRun
from hubo_common.testing import wait_for
from hubo_description import registry
import psutil
import pytest

STANDINS = [arg for key in NODES for arg in ('--module', f'{key}=standin_node')]


def Run(*args):  # noqa: N802 - stands for the runner class, as in the system tests
    """``python -m hubo_bringup.main`` with every node a stand-in, plus ``args``."""
    return EntryScriptRun(*STANDINS, *args)


def test_duration_run_records_and_stops_by_itself(tmp_path):
    bag = tmp_path / 'bag'
    run = Run('--duration', '3', '--record', str(bag))
    try:
        assert run.wait_line('ready in', 40.0), run.text
        code = run.wait(timeout=30.0)
    finally:
        run.stop()
    assert code == 0, run.text
    status = next(line for line in run.lines if 'ready in' in line)
    for name in ('hubo_kinematics (pid', 'hubo_trajectory (pid', 'hubo_dynamics (pid',
                 'hubo_vibration (pid', 'hubo_recorder (pid', f'recording to {bag}',
                 'playing walk (looping) for 3 s'):
        assert name in status, status
    assert '[hubo_trajectory] ' in run.text and '[hubo_recorder] bag ' in run.text
    assert 'done playing' in run.text
    topics, storage, version = bag_summary(bag)
    assert (storage, version) == ('mcap', 9)
    for topic in (registry.JOINT_STATES, registry.JOINT_TORQUES, registry.VIBRATION_STATE,
                  registry.VIBRATION_OPEN_LOOP, registry.TRAJECTORY, registry.BRINGUP_MOTION):
        assert topics.get(topic, (None, 0))[1] > 0, topics
    events = [m.data for t, _, m in read_messages(bag, topics={registry.BRINGUP_MOTION})]
    assert events == ['walk']


def test_sigkill_of_a_node_restarts_it_and_sigint_stops_cleanly(tmp_path):
    bag = tmp_path / 'bag'
    run = Run('--record', str(bag))
    try:
        assert run.wait_line('playing walk:', 40.0), run.text
        # The first motion waits for both warm standbys to join (a joining participant stalls
        # the others' sends once; docs/benchmarks.md, "Faults").
        assert run.text[:run.text.index('playing walk:')].count('standby waiting') == 2, run.text
        time.sleep(1.0)                       # some of the walk recorded before the kill
        victim = run.child('hubo_trajectory')
        assert victim is not None
        t_kill = time.time()
        victim.send_signal(signal.SIGKILL)
        assert run.wait_line(f'hubo_trajectory (pid {victim.pid}) killed by SIGKILL', 10.0)
        assert run.wait_line('restarting hubo_trajectory (restart 1) in the warm standby',
                             10.0), run.text
        # The standby process became the node: it carries the node's command line now.
        standby_pid = int(re.search(r'hubo_trajectory \(restart 1\) in the warm standby '
                                    r'\(pid (\d+)\)', run.text).group(1))
        new = run.child('hubo_trajectory', 10.0, not_pid=victim.pid)
        assert new is not None and new.pid == standby_pid, run.text
        t_again = run.wait_for(re.escape('playing walk again'), 10.0)
        assert t_again is not None, run.text
        # The motion is requested again once the new trajectory node is up.
        assert run.wait_for('playing walk:', 30.0, after=t_again) is not None, run.text
        assert run.text.count('playing walk:') == 2, run.text
        # The stream came back (checked below): wait until the bag on disk holds it.
        assert wait_for(lambda: sum(1 for t in flushed_log_times(bag, registry.JOINT_STATES)
                                    if t > t_kill + 0.5) > 50, 30.0, period=0.25), run.text
        children = psutil.Process(run.proc.pid).children(recursive=True)
        t_int = time.monotonic()
        run.proc.send_signal(signal.SIGINT)
        code = run.wait(timeout=20.0)
        took = time.monotonic() - t_int
    finally:
        run.stop()
    assert code == 0, run.text
    assert took < 8.0
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]
    stamps = [t * 1e-9 for _, t, _ in read_messages(bag, topics={registry.JOINT_STATES})]
    assert stamps[0] < t_kill < stamps[-1]
    assert sum(1 for t in stamps if t > t_kill + 0.5) > 50   # the stream came back
    events = [m.data for _, _, m in read_messages(bag, topics={registry.BRINGUP_MOTION})]
    assert events == ['walk', 'walk']


def test_no_standby_restarts_cold():
    run = Run('--only', 'dynamics', '--motion', 'none', '--no-standby')
    try:
        assert run.wait_line('ready in', 40.0), run.text
        assert 'standby' not in run.text
        # "ready" means the node is in the ROS graph, which it joins before it logs its "up"
        # line: the first process must have printed that line before it is killed.
        assert run.wait_line('standin dynamics up', 20.0), run.text
        victim = run.child('hubo_dynamics')
        assert victim is not None, run.text
        victim.send_signal(signal.SIGKILL)
        t_restart = run.wait_for(re.escape('restarting hubo_dynamics (restart 1)'), 10.0)
        assert t_restart is not None, run.text
        new = run.child('hubo_dynamics', 10.0, not_pid=victim.pid)
        assert new is not None and new.cmdline()[1:3] == ['-m', 'standin_node']
        assert 'warm standby' not in run.text
        # The new process up before the SIGINT: its own "up" line, after the restart line.
        assert run.wait_for('standin dynamics up', 20.0, after=t_restart) is not None, run.text
        assert run.text.count('standin dynamics up') == 2, run.text
        run.proc.send_signal(signal.SIGINT)
        assert run.wait(timeout=20.0) == 0, run.text
    finally:
        run.stop()


def test_a_node_that_never_starts_fails_for_good(tmp_path):
    proc = subprocess.run(
        [sys.executable, '-m', 'hubo_bringup.main', '--only', 'dynamics', '--module',
         'dynamics=standin_node_missing_role', '--max-restarts', '1', '--ready-timeout', '30'],
        capture_output=True, text=True, timeout=60.0)
    assert proc.returncode == 2
    assert 'standin_node_missing_role not found' in proc.stderr


def test_crashing_node_gives_exit_code_1(tmp_path, monkeypatch):
    script = tmp_path / 'crashing_node.py'
    script.write_text('import sys\nprint("crashing", flush=True)\nsys.exit(4)\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv('PYTHONPATH', f'{tmp_path}{os.pathsep}{os.environ["PYTHONPATH"]}')
    proc = subprocess.run(
        [sys.executable, '-m', 'hubo_bringup.main', '--only', 'dynamics', '--module',
         'dynamics=crashing_node', '--max-restarts', '1', '--motion', 'none'],
        capture_output=True, text=True, timeout=60.0)
    assert proc.returncode == 1, proc.stdout
    assert '[hubo_dynamics] crashing' in proc.stdout
    assert 'hubo_dynamics exit code 4: failed for good after 1 restarts in a row' in proc.stdout


def test_bad_options_exit_2():
    assert main(['--only', 'nonsense']) == 2
    assert main(['--motion', 'dance']) == 2


def test_specs_command_lines(tmp_path):
    params = tmp_path / 'p.yaml'
    specs = build_specs(['kinematics', 'dynamics'], params, False, tmp_path / 'b')
    assert [s.name for s in specs] == ['hubo_kinematics', 'hubo_dynamics', 'hubo_recorder']
    assert specs[0].cmd[1:] == ['-m', 'hubo_kinematics.node', '--ros-args', '-r',
                                '__node:=hubo_kinematics', '--params-file', str(params)]
    assert specs[2].cmd[-2:] == ['-p', f'bag_path:={tmp_path / "b"}'] and specs[2].stage == 1
    single = build_specs(['kinematics', 'dynamics'], params, True, None)
    assert len(single) == 1 and single[0].cmd[1:5] == [
        '-m', 'hubo_bringup.single_process', '--nodes', 'kinematics,dynamics']
    # Nodes may restart in the warm standby; the recorder and the single process do not.
    assert [s.warm for s in specs] == [True, True, False] and not single[0].warm
    standby = standby_spec(specs, ['hubo_kinematics.node'], ['hubo_kinematics', 'hubo_recorder'])
    assert standby.cmd[1:] == ['-m', 'hubo_bringup.standby', '--preload', 'hubo_kinematics.node',
                               '--expect', 'hubo_kinematics,hubo_recorder']
    assert standby.restart and not standby.essential
    assert standby_spec(single, [], []) is None


def test_the_dashboard_is_started_on_request_and_its_address_read_from_the_params(tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text('hubo_dashboard:\n  ros__parameters:\n    port: 8123\n')
    specs = build_specs(['kinematics'], params, False, None, dashboard=True)
    assert [s.name for s in specs] == ['hubo_kinematics', 'hubo_dashboard']
    assert specs[1].cmd[1:3] == ['-m', 'hubo_dashboard.node'] and not specs[1].warm
    assert [s.name for s in build_specs(['kinematics'], params, False, None)] == \
        ['hubo_kinematics']
    assert dashboard_url(params) == 'http://127.0.0.1:8123/'
    params.write_text('hubo_kinematics:\n  ros__parameters: {}\n')
    assert dashboard_url(params) == 'http://127.0.0.1:8080/'
    assert build_parser().parse_args(['--dashboard']).dashboard


def test_bag_path_for_existing_dir_gets_a_new_bag(tmp_path):
    assert bag_path_for(tmp_path / 'new') == (tmp_path / 'new').resolve()
    inside = bag_path_for(tmp_path)
    assert inside.parent == tmp_path.resolve() and inside.name.startswith('hubo_')
    (tmp_path / 'old').mkdir()
    (tmp_path / 'old' / 'metadata.yaml').write_text('x')
    with pytest.raises(ValueError):
        bag_path_for(tmp_path / 'old')


def test_parser_defaults():
    args = build_parser().parse_args([])
    assert (args.motion, args.duration, args.record, args.single_process) == \
        ('walk', None, None, False)


def test_single_process_finds_each_node_class():
    for key, info in NODES.items():
        try:
            factory = node_factory(info.module)
        except ModuleNotFoundError:
            pytest.skip(f'{info.module} not available')
        assert callable(factory), key
