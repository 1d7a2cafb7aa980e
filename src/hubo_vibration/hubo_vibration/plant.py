"""
Swing-leg hip vibration plant of the report's section F, one hip axis at a time.

Model (report, section F): the swinging leg hangs from a flexible hip frame, a spring-mass
system ``m l^2 theta'' = -(theta - u)`` per hip axis (roll, pitch), with the transfer functions

    G_roll(s) = 469.4 / (s^2 + 496.4),   G_pitch(s) = 322.3 / (s^2 + 322.3)

from the commanded hip angle u [rad] (the position-controlled joint) to the actual hip angle
theta [rad]. Here an axis is ``theta'' = -den theta + num u``, i.e. G(s) = num / (s^2 + den),
state x = [theta [rad], theta_dot [rad/s]]. The numbers are read from the robot model
(``load_model().vibration_plant``), never written in code.

What the numbers imply
----------------------
* Natural frequency w_n = sqrt(den): roll 22.28 rad/s = 3.546 Hz, pitch 17.95 rad/s = 2.857 Hz.
  Undamped: an initial deflection oscillates forever at that frequency.
* DC gain num / den: pitch 1 (exactly what ``m l^2 theta'' = -(theta - u)`` gives, since that
  form has G(s) = k / (s^2 + k) with k = 1/(m l^2)), roll 469.4 / 496.4 = 0.9456. The spring-mass
  form cannot give a DC gain other than 1, so one of the roll numbers is probably a transposition
  of the same digits (469.4 <-> 496.4). :func:`roll_interpretations` lists the three readings:

  ==============  =====  =====  =======  ======  =========================================
  reading          num    den   DC gain  f_n Hz  note
  ==============  =====  =====  =======  ======  =========================================
  as printed      469.4  496.4   0.9456   3.546  default (the report's numbers)
  numerator typo  496.4  496.4   1        3.546  same frequency, unit DC gain
  denominator     469.4  469.4   1        3.448  3 % lower frequency, unit DC gain
  ==============  =====  =====  =======  ======  =========================================

  The choice changes the natural frequency (only if the denominator is the typo), the DC gain,
  hence the feed-forward needed for zero tracking error, and the PD gains (Kp = (wc^2 - den)/num,
  Kd = 2 wc / num in the ideal design): see :mod:`hubo_vibration.controller`. In the node, the
  ``roll_num`` / ``roll_den`` parameters select the reading (default: as printed).
"""

from dataclasses import dataclass
import math

import numpy as np

AXES = ('roll', 'pitch')


class PlantError(ValueError):
    """The plant coefficients are not a valid undamped second-order system."""


@dataclass(frozen=True)
class AxisPlant:
    """
    One hip axis ``theta'' = -den theta + num u`` (G(s) = num / (s^2 + den)).

    ``num`` [1/s^2] is the input gain, ``den`` [1/s^2] the stiffness over inertia (w_n^2).

    >>> p = AxisPlant(num=322.3, den=322.3)
    >>> round(p.natural_frequency_hz, 4), p.dc_gain
    (2.8573, 1.0)
    """

    num: float
    den: float

    def __post_init__(self):
        """Check that both coefficients are finite and positive."""
        for name in ('num', 'den'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise PlantError(
                    f'plant {name} must be a finite number > 0 [1/s^2], got {value!r}')

    @property
    def natural_frequency(self):
        """Undamped natural frequency w_n = sqrt(den) [rad/s]."""
        return math.sqrt(self.den)

    @property
    def natural_frequency_hz(self):
        """Undamped natural frequency f_n = sqrt(den) / (2 pi) [Hz]."""
        return self.natural_frequency / (2.0 * math.pi)

    @property
    def dc_gain(self):
        """Return the static gain G(0) = num / den [rad/rad]."""
        return self.num / self.den

    def state_space(self):
        """Continuous (A, B): x' = A x + B u, x = [theta, theta_dot], u [rad]."""
        A = np.array([[0.0, 1.0], [-self.den, 0.0]])
        B = np.array([[0.0], [self.num]])
        return A, B

    def free_response(self, t, theta0=0.0, omega0=0.0, u=0.0):
        """
        Closed-form open-loop response to a constant input ``u`` [rad] from (theta0, omega0).

        ``t`` [s] array; returns (theta [rad], theta_dot [rad/s]) arrays. With x_ss = num u / den:
        theta = x_ss + (theta0 - x_ss) cos(w_n t) + omega0 / w_n sin(w_n t).

        >>> th, _ = AxisPlant(num=322.3, den=322.3).free_response(np.array([0.0]), theta0=0.1)
        >>> float(th[0])
        0.1
        """
        t = np.asarray(t, dtype=float)
        wn = self.natural_frequency
        x_ss = self.dc_gain * u
        c, s = np.cos(wn * t), np.sin(wn * t)
        theta = x_ss + (theta0 - x_ss) * c + omega0 / wn * s
        omega = -(theta0 - x_ss) * wn * s + omega0 * c
        return theta, omega


def plants_from_model(model):
    """Return {'roll': AxisPlant, 'pitch': AxisPlant} from ``model.vibration_plant``."""
    return {axis: AxisPlant(num=float(model.vibration_plant[axis]['num']),
                            den=float(model.vibration_plant[axis]['den'])) for axis in AXES}


def roll_interpretations(num, den):
    """
    List the three readings of a roll plant whose DC gain is not 1 (report: 469.4 vs 496.4).

    Returns a dict name -> AxisPlant: 'as_printed' (num, den), 'numerator_typo' (den, den) and
    'denominator_typo' (num, num). Both corrected readings have the spring-mass DC gain 1.

    >>> r = roll_interpretations(469.4, 496.4)
    >>> [round(p.dc_gain, 4) for p in r.values()]
    [0.9456, 1.0, 1.0]
    >>> round(r['denominator_typo'].natural_frequency_hz, 3)
    3.448
    """
    return {
        'as_printed': AxisPlant(num=num, den=den),
        'numerator_typo': AxisPlant(num=den, den=den),
        'denominator_typo': AxisPlant(num=num, den=num),
    }
