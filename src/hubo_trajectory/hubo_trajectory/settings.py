"""
Settings of the trajectory node and its motions: one table of typed, ranged parameters.

The defaults come from ``config/motions.yaml`` and ``config/gait.yaml`` (installed to
``share/hubo_trajectory/config``); the table below (:class:`hubo_common.params.ParamSpec`) only
holds types, units, ranges, descriptions and where each default is in those files. The node
declares one ROS parameter per spec, validated on every change; the motion builders receive a
plain ``dict`` name -> value, checked with :func:`validate`.

Angles in the YAML files are in degrees (keys ending in ``_deg``); the settings (and the ROS
parameters) are in rad.
"""

import functools
import os
from pathlib import Path

from hubo_common import params
from hubo_common.params import DOUBLE, DOUBLE_ARRAY, INTEGER, ParamSpec, STRING
from hubo_description import registry
from hubo_description.hermite import Interpolation
import yaml

from .exceptions import PlanError

CONFIG_DIR_ENV = 'HUBO_TRAJECTORY_CONFIG_DIR'
MOTIONS_FILE = 'motions.yaml'
GAIT_FILE = 'gait.yaml'


def _d(name, description, low, high, key=None, default=None):
    return ParamSpec(name, DOUBLE, description, low, high, key=key, default=default)


SPECS = (
    _d('rate', '[Hz] /joint_states publish rate', 1.0, 2000.0, default=200.0),
    ParamSpec('initial_motion', STRING, 'motion played at start-up ("" = hold the stand pose)',
              choices=('',) + registry.MOTIONS, default='stand'),
    ParamSpec('interpolation', STRING, 'joint-space segments: cubic (report) or quintic',
              choices=tuple(m.name.lower() for m in Interpolation), key=('interpolation',)),
    _d('blend_duration', '[s] blend from the current state to a new motion', 0.05, 60.0,
       ('blend_duration',)),
    _d('plan_dt', '[s] time step of the plan published on /hubo/trajectory', 0.0005, 0.1,
       ('plan_dt',)),
    _d('stand.duration', '[s] stand hold time', 0.05, 3600.0, ('stand', 'duration')),
    ParamSpec('swing.legs', STRING, 'legs that swing (the other one stands)',
              choices=registry.LEGS + ('both',), key=('swing', 'legs')),
    ParamSpec('swing.target_left', DOUBLE_ARRAY, '[rad] left swing target, DH order', length=6,
              key=('swing', 'target_left_deg'), degrees=True),
    ParamSpec('swing.target_right', DOUBLE_ARRAY, '[rad] right swing target, DH order',
              length=6, key=('swing', 'target_right_deg'), degrees=True),
    _d('swing.duration', '[s] stand -> target (and target -> stand)', 0.05, 60.0,
       ('swing', 'duration')),
    _d('swing.hold', '[s] hold at the target', 0.0, 60.0, ('swing', 'hold')),
    ParamSpec('kick.leg', STRING, 'kicking leg', choices=registry.LEGS, key=('kick', 'leg')),
    ParamSpec('kick.frame', STRING, 'frame of kick.start and kick.target',
              choices=(registry.FRAME_BASE_LINK, registry.FRAME_DH_BASE), key=('kick', 'frame')),
    ParamSpec('kick.start', DOUBLE_ARRAY, '[m] foot-tip start of the kick line', length=3,
              key=('kick', 'start')),
    ParamSpec('kick.target', DOUBLE_ARRAY, '[m] foot-tip target of the kick line', length=3,
              key=('kick', 'target')),
    _d('kick.chamber_duration', '[s] stand -> kick start pose (and back)', 0.05, 60.0,
       ('kick', 'chamber_duration')),
    _d('kick.duration', '[s] foot on the line start -> target', 0.05, 60.0, ('kick', 'duration')),
    _d('kick.hold', '[s] hold at the target', 0.0, 60.0, ('kick', 'hold')),
    _d('kick.return_duration', '[s] foot on the line target -> start', 0.05, 60.0,
       ('kick', 'return_duration')),
    ParamSpec('kick.samples', INTEGER, 'IK samples along the kick line', 5, 5000,
              key=('kick', 'samples')),
    _d('walk.step_length', '[m] distance between the feet when the support changes', 0.0, 1.0,
       ('gait', 'step_length')),
    _d('walk.step_height', '[m] swing sole height above the ground at mid-swing', 0.001, 0.5,
       ('gait', 'step_height')),
    _d('walk.crouch', '[m] ground above the straight-leg sole height', 0.0, 0.5,
       ('gait', 'crouch')),
    _d('walk.pose_duration', '[s] time between successive gait poses', 0.05, 30.0,
       ('gait', 'pose_duration')),
    _d('walk.crouch_duration', '[s] stand -> crouch before the walk, crouch -> stand after it',
       0.05, 60.0, ('gait', 'crouch_duration')),
)
SPEC_BY_NAME = params.by_name(SPECS)


def config_dir():
    """Directory of motions.yaml and gait.yaml: $HUBO_TRAJECTORY_CONFIG_DIR, source, share/."""
    env = os.environ.get(CONFIG_DIR_ENV)
    if env:
        return Path(env)
    source_tree = Path(__file__).resolve().parents[1] / 'config'
    if (source_tree / MOTIONS_FILE).is_file():
        return source_tree
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('hubo_trajectory')) / 'config'


@functools.lru_cache(maxsize=4)
def _load_yaml(path):
    with open(path, encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def load_gait(path=None):
    """Return the raw gait description (dict) of ``gait.yaml``."""
    return _load_yaml(str(path or config_dir() / GAIT_FILE))


def default_settings(directory=None):
    """Return a dict name -> default value of every :data:`SPECS` entry (angles in rad)."""
    directory = Path(directory) if directory else config_dir()
    raw = {'gait': load_gait(directory / GAIT_FILE)}
    raw.update(_load_yaml(str(directory / MOTIONS_FILE)))
    return params.defaults(SPECS, raw)


def motion_settings(values):
    """Return the entries of ``values`` that the motions read: all but the node's own (no key)."""
    return {name: value for name, value in values.items() if SPEC_BY_NAME[name].key is not None}


def validate(name, value):
    """
    Return None if ``value`` is acceptable for setting ``name``, else the reason (str).

    >>> validate('rate', 0.0)
    'rate = 0.0 outside [1.0, 2000.0]'
    >>> validate('rate', 500.0) is None
    True
    """
    return params.validate(SPEC_BY_NAME, name, value)


def check_settings(settings):
    """Raise :class:`PlanError` on the first invalid entry of ``settings`` (dict)."""
    for name, value in settings.items():
        reason = validate(name, value)
        if reason:
            raise PlanError(reason)
