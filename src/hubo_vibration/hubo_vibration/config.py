"""
The node's parameters and the loop configuration from their flat values, validated.

:data:`SPECS` is the parameter table; :data:`DEFAULTS` are the values of
``config/hubo_vibration.yaml`` (installed to ``share/hubo_vibration/config``, the one place they
are written), the plant coefficients come from the model (:func:`plant_defaults`). Pure Python;
the node's parameter callback calls :func:`design_reason` with the would-be values and rejects
the change with the :class:`~hubo_vibration.controller.DesignError` message of
:func:`loop_config`.
"""

from dataclasses import dataclass
from pathlib import Path

from hubo_common.params import BOOL, by_name, coerce, DOUBLE, ParamSpec, STRING
from hubo_description import registry
import yaml

from .controller import design_pd, DesignError, FEEDFORWARD_MODES
from .plant import AXES, AxisPlant, PlantError
from .reference import SWING_MODES
from .simulation import SampledLoop

CONFIG_FILE = 'hubo_vibration.yaml'
PLANT_KEYS = {f'{axis}_{k}': (axis, k) for axis in AXES for k in ('num', 'den')}
"""Parameter name -> (axis, coefficient) of the plant theta/u = num / (s^2 + den)."""

SPECS = (
    ParamSpec('rate', DOUBLE, 'loop rate [Hz]', 10.0, 20000.0, read_only=True),
    ParamSpec('publish_rate', DOUBLE, 'state publish rate [Hz] (<= rate, decimated)', 1.0,
              20000.0, read_only=True),
    ParamSpec('control_enabled', BOOL, 'PD loop on (else u = r)'),
    ParamSpec('closed_loop_frequency', DOUBLE, 'closed-loop natural frequency wc [rad/s] of both '
              'axes (double pole at -wc); must exceed the plant w_n', 0.0, 1000.0),
    ParamSpec('derivative_filter_tau', DOUBLE,
              'dirty-derivative time constant [s] (0: ideal rate), < 1/(2 wc)', 0.0, 1.0),
    ParamSpec('feedforward', STRING,
              "'dynamic' (the plant's inverse on the reference: r, r' and r'' fed forward), "
              "'inverse' (Kff = den/num, zero static error) or 'unity' (Kff = 1)",
              choices=FEEDFORWARD_MODES),
    ParamSpec('swing_leg', STRING, "'auto' (hip moving most), 'left', 'right'",
              choices=SWING_MODES),
    *(ParamSpec(key, DOUBLE, f'plant {key}: theta/u = num/(s^2 + den) [1/s^2] (default from '
                'the model)', 0.0, 1e6) for key in PLANT_KEYS),
)
"""The node's parameters, in declaration order."""


def config_file():
    """Locate ``hubo_vibration.yaml``: the source tree's, else the installed share/ one."""
    source_tree = Path(__file__).resolve().parents[1] / 'config' / CONFIG_FILE
    if source_tree.is_file():
        return source_tree
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('hubo_vibration')) / 'config' / CONFIG_FILE


def _load_defaults(path):
    with open(path, encoding='utf-8') as stream:
        values = yaml.safe_load(stream)[registry.NODE_VIBRATION]['ros__parameters']
    table = by_name(SPECS)
    return {name: coerce(table[name], value) for name, value in values.items()}


DEFAULTS = _load_defaults(config_file())
"""The defaults of the YAML file: every parameter but the plant's (a plant value there wins)."""


@dataclass(frozen=True)
class LoopConfig:
    """A validated configuration: plants and gains per axis, loop period dt [s]."""

    plants: dict
    gains: dict
    dt: float


def plant_defaults(model):
    """{'roll_num': .., 'roll_den': .., 'pitch_num': .., 'pitch_den': ..} from the model."""
    return {key: float(model.vibration_plant[axis][k]) for key, (axis, k) in PLANT_KEYS.items()}


def defaults(model):
    """Return the default of every :data:`SPECS` entry: the model's plant, then DEFAULTS."""
    return {**plant_defaults(model), **DEFAULTS}


def design_reason(values):
    """Return None if ``values`` make a valid loop (:func:`loop_config`), else the reason."""
    try:
        loop_config(values)
    except (DesignError, TypeError, ValueError) as exc:
        return str(exc)
    return None


def loop_config(values):
    """
    Validate ``values`` (keys of :data:`DEFAULTS` and :func:`plant_defaults`) into a LoopConfig.

    Raises DesignError with the reason: bad plant coefficients, a design that would need a
    negative gain or be unstable, or a sampled loop that is unstable at this rate.

    >>> cfg = loop_config({'roll_num': 469.4, 'roll_den': 496.4, 'pitch_num': 322.3,
    ...                    'pitch_den': 322.3, 'closed_loop_frequency': 30.0,
    ...                    'derivative_filter_tau': 0.0, 'feedforward': 'inverse', 'rate': 1000.0})
    >>> round(cfg.gains['pitch'].kp, 4), cfg.dt
    (1.7924, 0.001)
    """
    rate = float(values['rate'])
    if not rate > 0.0:
        raise DesignError(f'rate must be > 0 Hz, got {rate!r}')
    plants, gains = {}, {}
    for axis in AXES:
        try:
            plants[axis] = AxisPlant(num=float(values[f'{axis}_num']),
                                     den=float(values[f'{axis}_den']))
        except PlantError as exc:
            raise DesignError(f'{axis}: {exc}') from None
        try:
            gains[axis] = design_pd(plants[axis], float(values['closed_loop_frequency']),
                                    float(values['derivative_filter_tau']),
                                    str(values['feedforward']))
        except DesignError as exc:
            raise DesignError(f'{axis}: {exc}') from None
        rho = SampledLoop(plants[axis], gains[axis], 1.0 / rate).spectral_radius
        if not rho < 1.0:
            raise DesignError(f'{axis}: sampled loop unstable at {rate:g} Hz (spectral radius '
                              f'{rho:.4f}); raise the rate or lower the gains')
    return LoopConfig(plants=plants, gains=gains, dt=1.0 / rate)
