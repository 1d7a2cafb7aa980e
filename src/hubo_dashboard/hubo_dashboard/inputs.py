"""
What the dashboard page may ask for: every field checked on the server before anything is sent.

Pure Python, no ROS. Each ``*_request(payload)`` takes the JSON object the page posted and
returns the validated values in SI units (angles [rad], positions [m]), or raises
:class:`InputError` whose text the page shows as it is. Nothing reaches a service unless it
passed here: text in a number box, NaN, infinities and values far outside what the robot can
do are refused with the name of the field.

>>> fk_request({'leg': 'left', 'joints_deg': [0, 0, 0, 30, -30, 0], 'frame': 'base_link'})[1][3]
0.5235987755982988
>>> fk_request({'leg': 'left', 'joints_deg': [0, 0, 'x', 0, 0, 0]})
Traceback (most recent call last):
...
hubo_dashboard.inputs.InputError: joint 3: 'x' is not a number
"""

import math

from hubo_description import registry

N_JOINTS = 6
MAX_JOINT_DEG = 360.0       # a joint box beyond a full turn is a typing error
MAX_TARGET_M = 5.0          # the legs reach about 1.3 m from the hips
MAX_SPEED = 10.0            # PlayMotion speed factor
MAX_DISTURBANCE = 10.0      # [rad] or [rad/s]
IK_METHODS = ('', 'paper')  # robust (default), the report's scheme
FRAMES = ('', registry.FRAME_BASE_LINK, registry.FRAME_DH_BASE)
DISTURBANCE_AXES = ('', 'roll', 'pitch')
DISTURBANCE_KINDS = ('angle', 'impulse')


class InputError(ValueError):
    """A field of a dashboard request that cannot be sent; the text names the field."""


def number(value, field, bound):
    """
    Return ``value`` as a finite float with ``|value| <= bound``; InputError otherwise.

    >>> number('0.25', 'x', 1.0), number(-1, 'x', 1.0)
    (0.25, -1.0)
    >>> number(float('nan'), 'x', 1.0)
    Traceback (most recent call last):
    ...
    hubo_dashboard.inputs.InputError: x: nan is not a finite number
    """
    if isinstance(value, bool):
        raise InputError(f'{field}: {value!r} is not a number')
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f'{field}: {value!r} is not a number') from None
    if not math.isfinite(x):
        raise InputError(f'{field}: {value!r} is not a finite number')
    if abs(x) > bound:
        raise InputError(f'{field}: {x:g} is outside [-{bound:g}, {bound:g}]')
    return x


def choice(value, field, options):
    """Return ``value`` if it is one of ``options`` (strings); InputError otherwise."""
    if not isinstance(value, str) or value not in options:
        shown = ', '.join(repr(o) for o in options)
        raise InputError(f'{field}: {value!r} is not one of {shown}')
    return value


def _payload(payload):
    if not isinstance(payload, dict):
        raise InputError('the request must be a JSON object')
    return payload


def fk_request(payload):
    """Return ``(leg, joint angles [rad] (6), frame)`` of a FK panel request (degrees in)."""
    payload = _payload(payload)
    leg = choice(payload.get('leg'), 'leg', registry.LEGS)
    joints = payload.get('joints_deg')
    if not isinstance(joints, list) or len(joints) != N_JOINTS:
        raise InputError(f'joints_deg: {N_JOINTS} values needed')
    q = [math.radians(number(v, f'joint {k + 1}', MAX_JOINT_DEG)) for k, v in enumerate(joints)]
    return leg, q, choice(payload.get('frame', ''), 'frame', FRAMES)


def ik_request(payload):
    """Return ``(leg, target (x, y, z) [m], frame, method)`` of an IK panel request."""
    payload = _payload(payload)
    leg = choice(payload.get('leg'), 'leg', registry.LEGS)
    target = tuple(number(payload.get(axis), axis, MAX_TARGET_M) for axis in 'xyz')
    frame = choice(payload.get('frame', ''), 'frame', FRAMES)
    method = choice(payload.get('method', ''), 'method', IK_METHODS)
    return leg, target, frame, method


def play_request(payload):
    """Return ``(motion, loop, speed)`` of a motion button."""
    payload = _payload(payload)
    motion = choice(payload.get('motion'), 'motion', registry.MOTIONS)
    loop = payload.get('loop', False)
    if not isinstance(loop, bool):
        raise InputError(f'loop: {loop!r} is not true or false')
    speed = number(payload.get('speed', 1.0), 'speed', MAX_SPEED)
    if speed <= 0.0:
        raise InputError(f'speed: {speed:g} must be > 0')
    return motion, loop, speed


def disturbance_request(payload):
    """Return ``(axis, kind, magnitude)`` of the vibration panel's disturbance button."""
    payload = _payload(payload)
    axis = choice(payload.get('axis', ''), 'axis', DISTURBANCE_AXES)
    kind = choice(payload.get('kind', 'angle'), 'kind', DISTURBANCE_KINDS)
    return axis, kind, number(payload.get('magnitude'), 'magnitude', MAX_DISTURBANCE)
