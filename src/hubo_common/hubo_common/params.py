"""
Parameter tables: one typed spec per ROS parameter, its validation, and the rclpy glue.

A node's parameters are one table (a tuple) of :class:`ParamSpec`, kept in the package's core
next to the defaults: name, type, description (units in brackets), range or choices, default,
read-only. The table, :func:`reason`, :func:`validate` and :func:`defaults` are pure Python:
a core checks its own settings with them, without ROS. :class:`NodeParameters` declares a table
on a node (one ParameterDescriptor each: description, range, the choices as additional
constraints, read-only), keeps the values current in a dict and validates every set-parameters
request; it imports the rcl_interfaces messages only when it is used.

rclpy rejects a wrong type, a number outside the descriptor's range (NaN included) and a
read-only parameter before the table's check runs; :func:`reason` checks those too, so a core's
settings get the same answers without ROS.
"""

from dataclasses import dataclass
import math
import numbers
import reprlib

BOOL, INTEGER, DOUBLE, STRING, DOUBLE_ARRAY = 'bool', 'integer', 'double', 'string', 'double_array'
_SHORT = reprlib.Repr()
_SHORT.maxstring = 40


@dataclass(frozen=True)
class ParamSpec:
    """
    One parameter: its type ``kind``, the range or choices it must keep, where its default is.

    ``low``/``high``: the range of a number (both set: the descriptor's range), or of every
    element of an array. ``default``: the value declared unless the node is given one;
    ``key``/``degrees``: the path of the default in a configuration mapping (YAML) and whether it
    is written there in degrees (the parameter is in rad), see :func:`defaults`.
    """

    name: str
    kind: str
    description: str
    low: float = None
    high: float = None
    choices: tuple = None
    length: int = None
    default: object = None
    read_only: bool = False
    key: tuple = None
    degrees: bool = False


def by_name(specs):
    """Return ``{name: spec}`` of a table."""
    return {spec.name: spec for spec in specs}


def reason(spec, value):
    """
    Return None if ``value`` is acceptable for ``spec``, else why not (a sentence).

    >>> rate = ParamSpec('rate', DOUBLE, '[Hz] publish rate', 1.0, 2000.0)
    >>> reason(rate, 0.0), reason(rate, 500.0)
    ('rate = 0.0 outside [1.0, 2000.0]', None)
    >>> reason(ParamSpec('masses', DOUBLE_ARRAY, '[kg]', low=0.0, length=2), [1.0, -2.0])
    'masses[1] = -2.0 outside [0.0, inf]'
    """
    name = spec.name
    if spec.kind == DOUBLE_ARRAY:
        return _array_reason(spec, value)
    if spec.kind in (DOUBLE, INTEGER):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return f'{name} must be a number'
        if spec.kind == INTEGER and not isinstance(value, numbers.Integral):
            return f'{name} must be an integer, got {value!r}'
        if not math.isfinite(value):
            return f'{name} must be finite, got {value}'
        return _range_reason(spec, name, value)
    if spec.kind == BOOL:
        return None if isinstance(value, bool) else f'{name} must be true or false'
    if not isinstance(value, str):
        return f'{name} must be a string'
    if spec.choices is not None and value not in spec.choices:
        return (f'{name} = {_SHORT.repr(value)} not one of '
                + ', '.join(repr(c) for c in spec.choices))
    return None


def _array_reason(spec, value):
    name = spec.name
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError(name)
        values = [float(v) for v in value]
    except (TypeError, ValueError):
        return f'{name} must be a list of numbers'
    if spec.length is not None and len(values) != spec.length:
        return f'{name} must have {spec.length} values, got {len(values)}'
    if not all(map(math.isfinite, values)):
        return f'{name} contains NaN or inf'
    for i, v in enumerate(values):
        why = _range_reason(spec, f'{name}[{i}]', v)
        if why:
            return why
    return None


def _range_reason(spec, label, value):
    low = -math.inf if spec.low is None else spec.low
    high = math.inf if spec.high is None else spec.high
    return None if low <= value <= high else f'{label} = {value} outside [{low}, {high}]'


def validate(table, name, value):
    """Return None if ``value`` is acceptable for ``name`` of ``table`` (by_name), else why."""
    spec = table.get(name)
    return f'unknown parameter {name!r}' if spec is None else reason(spec, value)


def coerce(spec, value):
    """Convert a YAML/ROS value to the parameter's Python type (list of float, float, ...)."""
    if spec.kind == DOUBLE_ARRAY:
        values = [float(v) for v in value]
        return [math.radians(v) for v in values] if spec.degrees else values
    return {DOUBLE: float, INTEGER: int, BOOL: bool}.get(spec.kind, str)(value)


def defaults(specs, raw=None):
    """
    Return ``{name: default}`` of every spec: at its ``key`` path in mapping ``raw``, else its own.

    >>> specs = (ParamSpec('a', DOUBLE_ARRAY, '[rad]', key=('x', 'a_deg'), degrees=True),
    ...          ParamSpec('b', INTEGER, 'count', default=3))
    >>> defaults(specs, {'x': {'a_deg': [180.0]}})
    {'a': [3.141592653589793], 'b': 3}
    """
    out = {}
    for spec in specs:
        if spec.key is None:
            out[spec.name] = spec.default
            continue
        value = raw
        for part in spec.key:
            value = value[part]
        out[spec.name] = coerce(spec, value)
    return out


def plain(value):
    """Return a parameter value as stored in a values dict: arrays as lists, the rest as is."""
    return value if isinstance(value, (str, bool, int, float)) else list(value)


def descriptor(spec):
    """Build the ParameterDescriptor of ``spec``: type, description, range, choices, read-only."""
    from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                    ParameterType)
    kinds = {BOOL: ParameterType.PARAMETER_BOOL, INTEGER: ParameterType.PARAMETER_INTEGER,
             DOUBLE: ParameterType.PARAMETER_DOUBLE, STRING: ParameterType.PARAMETER_STRING,
             DOUBLE_ARRAY: ParameterType.PARAMETER_DOUBLE_ARRAY}
    d = ParameterDescriptor(description=spec.description, type=kinds[spec.kind],
                            read_only=spec.read_only)
    ranged = spec.low is not None and spec.high is not None
    if spec.kind == DOUBLE and ranged:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                     to_value=float(spec.high))]
    elif spec.kind == INTEGER and ranged:
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    if spec.choices:
        d.additional_constraints = 'one of: ' + ', '.join(repr(c) for c in spec.choices)
    return d


class NodeParameters:
    """
    The parameters of a table declared on a node: their current values, validated changes.

    ``defaults`` (``{name: value}``) overrides the specs' own defaults. A set-parameters request
    is refused, with the reason, when a value of the table fails :func:`reason` or the would-be
    values fail ``check`` (``check(values)`` returns None or the reason: cross-parameter rules);
    parameters outside the table (``use_sim_time``) are left to rclpy. After a change
    :attr:`values` (``{name: value}``, arrays as lists; the same dict for the node's lifetime)
    holds the new values and ``on_change(names)`` is called with the names that changed.
    """

    def __init__(self, node, specs, defaults=None, check=None, on_change=None):
        """Declare every spec of ``specs`` on ``node`` and register the callbacks."""
        from rcl_interfaces.msg import SetParametersResult
        self._result = SetParametersResult
        self.table = by_name(specs)
        self._check, self._on_change = check, on_change
        defaults = defaults or {}
        for spec in specs:
            node.declare_parameter(spec.name, defaults.get(spec.name, spec.default),
                                   descriptor(spec))
        self.values = {spec.name: plain(node.get_parameter(spec.name).value) for spec in specs}
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._changed)

    def _validate(self, params):
        changes = {}
        for p in params:
            spec = self.table.get(p.name)
            if spec is None:
                continue
            why = reason(spec, p.value)
            if why:
                return self._result(successful=False, reason=why)
            changes[p.name] = plain(p.value)
        why = self._check({**self.values, **changes}) if self._check and changes else None
        return self._result(successful=not why, reason=why or '')

    def _changed(self, params):
        changed = {p.name for p in params if p.name in self.table}
        for p in params:
            if p.name in changed:
                self.values[p.name] = plain(p.value)
        if changed and self._on_change:
            self._on_change(changed)
