"""Plant of section F: frequencies, DC gains, the roll transposition, open-loop oscillation."""

import math

from hubo_description.model import load_model
from hubo_vibration.controller import OPEN_LOOP
from hubo_vibration.plant import AxisPlant, PlantError, plants_from_model, roll_interpretations
from hubo_vibration.simulation import SampledLoop, simulate
import numpy as np
import pytest

TOL = 1e-9


def zero_crossing_times(t, y):
    """Linearly interpolated times [s] where y changes sign."""
    i = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def test_plants_come_from_the_model():
    plants = plants_from_model(load_model())
    vp = load_model().vibration_plant
    for axis, plant in plants.items():
        assert (plant.num, plant.den) == (vp[axis]['num'], vp[axis]['den'])


def test_natural_frequencies_and_dc_gains():
    plants = plants_from_model(load_model())
    assert plants['roll'].natural_frequency_hz == pytest.approx(math.sqrt(496.4) / (2 * math.pi),
                                                                rel=TOL)
    assert round(plants['roll'].natural_frequency_hz, 2) == 3.55
    assert round(plants['pitch'].natural_frequency_hz, 2) == 2.86
    assert plants['roll'].dc_gain == pytest.approx(469.4 / 496.4, rel=TOL)
    assert round(plants['roll'].dc_gain, 4) == 0.9456
    assert plants['pitch'].dc_gain == 1.0


def test_roll_interpretations():
    r = roll_interpretations(469.4, 496.4)
    assert [(p.num, p.den) for p in r.values()] == [(469.4, 496.4), (496.4, 496.4),
                                                    (469.4, 469.4)]
    assert [round(p.dc_gain, 4) for p in r.values()] == [0.9456, 1.0, 1.0]
    assert round(r['as_printed'].natural_frequency_hz, 3) == 3.546
    assert round(r['numerator_typo'].natural_frequency_hz, 3) == 3.546
    assert round(r['denominator_typo'].natural_frequency_hz, 3) == 3.448


@pytest.mark.parametrize('num,den', [(0.0, 1.0), (1.0, -2.0), (math.nan, 1.0), (1.0, math.inf)])
def test_bad_coefficients_raise(num, den):
    with pytest.raises(PlantError):
        AxisPlant(num=num, den=den)


def test_free_response_solves_the_ode():
    p = AxisPlant(num=469.4, den=496.4)
    t = np.linspace(0.0, 1.0, 101)
    h = 1e-5
    th, om = p.free_response(t, theta0=0.03, omega0=-0.4, u=0.2)
    th_p, om_p = p.free_response(t + h, theta0=0.03, omega0=-0.4, u=0.2)
    th_m, om_m = p.free_response(t - h, theta0=0.03, omega0=-0.4, u=0.2)
    np.testing.assert_allclose((th_p - th_m) / (2 * h), om, atol=1e-7)
    np.testing.assert_allclose((om_p - om_m) / (2 * h), -p.den * th + p.num * 0.2, atol=1e-4)
    assert th[0] == pytest.approx(0.03, abs=1e-15) and om[0] == pytest.approx(-0.4, abs=1e-15)


@pytest.mark.parametrize('axis', ['roll', 'pitch'])
def test_open_loop_oscillates_at_the_plant_frequency(axis):
    plant = plants_from_model(load_model())[axis]
    dt = 1e-4
    n = 50000
    states = simulate(SampledLoop(plant, OPEN_LOOP, dt), [0.05, 0.0, 0.05], np.zeros(n))
    t = np.arange(n + 1) * dt
    # exact discretisation of the undamped plant: equals the closed form, no damping
    np.testing.assert_allclose(states[:, 0], plant.free_response(t, theta0=0.05)[0], atol=1e-11)
    crossings = zero_crossing_times(t, states[:, 0])
    period = 2.0 * np.mean(np.diff(crossings))
    assert 1.0 / period == pytest.approx(math.sqrt(plant.den) / (2 * math.pi), rel=1e-6)
    assert np.max(np.abs(states[-2000:, 0])) == pytest.approx(0.05, rel=1e-3)
