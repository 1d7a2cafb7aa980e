"""
What the suite consists of: nodes, their modules, services and topics (pure Python, no rclpy).

One table used by the entry script (which processes to start, what to wait for), the recorder
(which topics to record, with which type and QoS) and the report.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import sys

from hubo_description import registry

CONFIG_FILE_NAME = 'hubo.yaml'
PACKAGE_NAME = 'hubo_bringup'


@dataclass(frozen=True)
class NodeInfo:
    """
    One node of the suite: ROS node name, Python module (``main()``), services, streams.

    ``streams``: the topics it publishes continuously while the trajectory node runs (the
    entry script waits until the recorder receives each before it plays a motion).
    """

    key: str
    name: str
    module: str
    services: tuple = ()
    streams: tuple = ()


NODES = {
    'kinematics': NodeInfo('kinematics', registry.NODE_KINEMATICS, 'hubo_kinematics.node',
                           (registry.COMPUTE_FK, registry.SOLVE_IK)),
    'trajectory': NodeInfo('trajectory', registry.NODE_TRAJECTORY, 'hubo_trajectory.node',
                           (registry.PLAY_MOTION,), (registry.JOINT_STATES,)),
    'dynamics': NodeInfo('dynamics', registry.NODE_DYNAMICS, 'hubo_dynamics.node', (),
                         (registry.JOINT_TORQUES,)),
    'vibration': NodeInfo('vibration', registry.NODE_VIBRATION, 'hubo_vibration.node',
                          (registry.INJECT_DISTURBANCE,),
                          (registry.VIBRATION_STATE, registry.VIBRATION_OPEN_LOOP)),
    'balance': NodeInfo('balance', registry.NODE_BALANCE, 'hubo_dynamics.balance_node', (),
                        (registry.BALANCE, registry.LOADED_TORQUES)),
}
RECORDER = NodeInfo('recorder', registry.NODE_RECORDER, 'hubo_bringup.recorder', ())
DASHBOARD = NodeInfo('dashboard', registry.NODE_DASHBOARD, 'hubo_dashboard.node', ())
SINGLE_PROCESS = NodeInfo('suite', 'hubo_suite', 'hubo_bringup.single_process', ())


@dataclass(frozen=True)
class TopicInfo:
    """A topic of the suite: name, rosbags/ROS type name, whether it is transient-local."""

    name: str
    msgtype: str
    latched: bool = False


TOPICS = (
    TopicInfo(registry.JOINT_STATES, 'sensor_msgs/msg/JointState'),
    TopicInfo(registry.TRAJECTORY, 'trajectory_msgs/msg/JointTrajectory', latched=True),
    TopicInfo(registry.TRAJECTORY_TORQUES, 'trajectory_msgs/msg/JointTrajectory', latched=True),
    TopicInfo(registry.JOINT_TORQUES, 'sensor_msgs/msg/JointState'),
    TopicInfo(registry.VIBRATION_STATE, 'sensor_msgs/msg/JointState'),
    TopicInfo(registry.VIBRATION_OPEN_LOOP, 'sensor_msgs/msg/JointState'),
    TopicInfo(registry.BALANCE, 'hubo_interfaces/msg/Balance'),
    TopicInfo(registry.BALANCE_PLAN, 'hubo_interfaces/msg/BalancePlan', latched=True),
    TopicInfo(registry.LOADED_TORQUES, 'sensor_msgs/msg/JointState'),
    TopicInfo(registry.BRINGUP_MOTION, 'std_msgs/msg/String', latched=True),
)
# Published by hubo-bringup at every /hubo/play_motion request it makes: the motion's name.
# Published by the recorder (std_msgs/String, JSON): bag path and message counts per topic.
TOPICS_BY_NAME = {t.name: t for t in TOPICS}


def select_nodes(only=None, without=None):
    """
    Node keys to start, in the suite's order, from ``--only`` / ``--without`` lists.

    >>> select_nodes(without=['vibration', 'balance'])
    ['kinematics', 'trajectory', 'dynamics']
    >>> select_nodes(only=['dynamics', 'trajectory'])
    ['trajectory', 'dynamics']
    """
    keys = list(NODES)
    for given in (only or []) + (without or []):
        if given not in NODES:
            raise ValueError(f'unknown node {given!r}; known: {", ".join(NODES)}')
    if only:
        keys = [k for k in keys if k in only]
    if without:
        keys = [k for k in keys if k not in without]
    return keys


def parse_motions(text):
    """
    Motion names from a comma-separated list; ``all`` = stand, swing, kick, walk, walk_balanced.

    >>> parse_motions('walk')
    ['walk']
    >>> parse_motions('all')
    ['stand', 'swing', 'kick', 'walk', 'walk_balanced']
    """
    names = [m.strip() for m in str(text).split(',') if m.strip()]
    if names == ['all']:
        return list(registry.MOTIONS)
    bad = [m for m in names if m not in registry.MOTIONS]
    if bad or not names:
        known = ', '.join(registry.MOTIONS)
        raise ValueError(f'unknown motion(s) {bad or text!r}; known: {known}, all')
    return names


def default_params_file():
    """
    Locate the default parameter file.

    The source tree's ``config/hubo.yaml`` when this module runs from the source tree (so an
    edit there takes effect without a rebuild), else the installed
    ``share/hubo_bringup/config/hubo.yaml``.
    """
    source = Path(__file__).resolve().parents[1] / 'config' / CONFIG_FILE_NAME
    if source.is_file():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(PACKAGE_NAME)) / 'config' / CONFIG_FILE_NAME
    except Exception:  # noqa: B902 - ament index missing or package not installed
        return source


def node_command(module, node_name, params_file, extra_ros_args=(), python=None):
    """
    Command line of one node process (``python -m module --ros-args ...``).

    >>> node_command('hubo_dynamics.node', 'hubo_dynamics', '/p.yaml', python='py')[:4]
    ['py', '-m', 'hubo_dynamics.node', '--ros-args']
    """
    cmd = [python or sys.executable, '-m', module, '--ros-args', '-r', f'__node:={node_name}']
    if params_file:
        cmd += ['--params-file', str(params_file)]
    return cmd + list(extra_ros_args)


def child_environment(domain_id=None, base=None, static_peers=None):
    """
    Environment for the children: the suite's DDS settings, the domain id when given.

    DDS stays on loopback (:func:`hubo_common.dds.environment`: the suite's profile, or the
    stock LOCALHOST settings with ``HUBO_DDS=localhost``). ``static_peers`` (addresses of the
    machines running the rest of a split suite) is the only way beyond this machine: discovery
    then goes to 127.0.0.1 and those addresses, never multicast (see docs/distributed.md).

    The source tree of every suite package found on ``sys.path`` is kept on PYTHONPATH, so the
    children run the same code as this process.
    """
    from hubo_common import dds
    env = dds.environment(os.environ if base is None else base, static_peers or ())
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(int(domain_id))
    env['PYTHONUNBUFFERED'] = '1'
    paths = [p for p in sys.path if p and Path(p, PACKAGE_NAME).is_dir()]
    if paths:
        env['PYTHONPATH'] = os.pathsep.join(paths + [env.get('PYTHONPATH', '')]).rstrip(
            os.pathsep)
    return env


def module_available(module):
    """Tell whether ``module`` can be imported (without importing it)."""
    import importlib.util
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False
