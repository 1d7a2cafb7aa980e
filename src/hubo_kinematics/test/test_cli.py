"""The hubo CLI: argument parsing, the local workspace command, no-service exit status."""

import subprocess
import sys

from hubo_common.testing import child_env
from hubo_kinematics import cli


def test_parses_negative_numbers_and_options():
    args = cli.build_parser().parse_args(
        ['ik', 'right', '-0.1', '-0.1', '-1.1', '--frame', 'dh_base', '--method', 'paper',
         '--seed', '0', '0', '-0.3', '0.6', '-0.3', '0'])
    assert args.xyz == [-0.1, -0.1, -1.1] and args.frame == 'dh_base'
    assert args.method == 'paper' and args.seed == [0, 0, -0.3, 0.6, -0.3, 0]
    args = cli.build_parser().parse_args(['fk', 'left', '0', '0', '0', '0.5', '-0.5', '0'])
    assert args.q == [0, 0, 0, 0.5, -0.5, 0] and args.frame == ''
    assert args.func is cli._fk


def test_workspace_command_writes_a_png(tmp_path, capsys):
    out = tmp_path / 'ws.png'
    assert cli.main(['workspace', '--out', str(out), '--n', '300']) == cli.EXIT_OK
    assert out.read_bytes()[:4] == b'\x89PNG'
    assert 'wrote:' in capsys.readouterr().out


def test_clear_error_when_the_node_is_not_running():
    # This package's test domain has no node outside test_node.py's fixture; use another id.
    env = child_env('hubo_kinematics.cli', {'ROS_DOMAIN_ID': str(int(
        child_env('hubo_kinematics.cli')['ROS_DOMAIN_ID']) + 100)})
    out = subprocess.run([sys.executable, '-m', 'hubo_kinematics.cli', 'fk', 'left', '0', '0',
                          '0', '0', '0', '0', '--wait', '0.5'], env=env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == cli.EXIT_NO_SERVICE
    assert 'not available' in out.stderr and 'is the node running' in out.stderr
