"""
Loop configuration from flat (ROS-parameter-like) values, validated: plants, gains, step.

Pure Python; the node's parameter callback calls :func:`loop_config` with the would-be values
and rejects the change with the :class:`~hubo_vibration.controller.DesignError` message.
"""

from dataclasses import dataclass

from .controller import design_pd, DesignError
from .plant import AXES, AxisPlant, PlantError
from .simulation import SampledLoop

DEFAULTS = {
    'closed_loop_frequency': 30.0,      # [rad/s], both axes (>= w_n roll 22.3 rad/s)
    'derivative_filter_tau': 0.002,     # [s], well below 1/wc = 33 ms
    'feedforward': 'inverse',
    'rate': 1000.0,                     # [Hz]
}
"""Design defaults; the plant coefficients come from the model (``plant_defaults``)."""


@dataclass(frozen=True)
class LoopConfig:
    """A validated configuration: plants and gains per axis, loop period dt [s]."""

    plants: dict
    gains: dict
    dt: float


def plant_defaults(model):
    """{'roll_num': .., 'roll_den': .., 'pitch_num': .., 'pitch_den': ..} from the model."""
    return {f'{axis}_{k}': float(model.vibration_plant[axis][k])
            for axis in AXES for k in ('num', 'den')}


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
