"""
The dashboard in a real browser against the real suite (Debian's chromium, selenium).

``hubo-bringup --motion none --dashboard`` on its own domain; the browser types joints and
checks the foot shown against FK, types an IK target and checks that the joints shown reach
it, types an unreachable and a malformed target and checks the messages, clicks walk and checks
that the joint boxes change and the torque figures get data, and kills the dashboard process:
the supervisor restarts it and the page reconnects by itself. A screenshot of each state goes to
``out/dashboard/``. Needs ``chromium`` and ``chromium-driver`` (apt; scripts/bootstrap installs
them as root): skipped, with the reason, only outside CI.
"""

import math
from pathlib import Path
import time

from hubo_bringup.suite import default_params_file
from hubo_bringup.testing import EntryScriptRun
from hubo_dashboard.testing import (browser_missing, chromium, figure_points, free_port,
                                    live_table, must_skip_browser_tests, type_into, until)
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pytest
from suite_run import domain
import yaml

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / 'out' / 'dashboard'
DOMAIN_DASHBOARD = 37
MODEL = load_model()
TORQUE_PANELS = (0, 1)     # the figure's plots of the left and right leg torques

if must_skip_browser_tests():
    pytest.skip(browser_missing(), allow_module_level=True)


@pytest.fixture(scope='module')
def suite(tmp_path_factory):
    port = free_port()
    params = yaml.safe_load(Path(default_params_file()).read_text())
    params[registry.NODE_DASHBOARD] = {'ros__parameters': {'port': port}}
    path = tmp_path_factory.mktemp('dashboard') / 'params.yaml'
    path.write_text(yaml.safe_dump(params))
    run = EntryScriptRun('--motion', 'none', '--dashboard', '--params-file', str(path),
                         '--domain-id', str(domain(DOMAIN_DASHBOARD)))
    try:
        assert run.wait_for('ready in', 120.0) is not None, run.text[-3000:]
        url = f'http://127.0.0.1:{port}/'
        assert f'dashboard {url}' in run.text
        yield run, url
        code, _ = run.interrupt()
        assert code == 0, run.text[-3000:]
    finally:
        run.stop()
    for bad in ('Traceback', 'FATAL', 'Exception in'):
        assert bad not in run.text, run.text[-3000:]


@pytest.fixture(scope='module')
def browser():
    OUT.mkdir(parents=True, exist_ok=True)
    with chromium(1400, 1400) as driver:
        yield driver


def text(driver, css):
    return driver.find_element('css selector', css).text


def value(driver, element_id):
    return driver.find_element('id', element_id).get_attribute('value')


def click(driver, css):
    driver.find_element('css selector', css).click()


def live_knee(driver):
    """The left knee's angle shown in the live table [deg] (text)."""
    return live_table(driver).get('knee_pitch [deg]', [''])[0]


def test_the_dashboard_drives_the_suite(suite, browser):
    run, url = suite
    browser.get(url)
    assert until(lambda: text(browser, '.hubo-status'), lambda t: t == 'live') == 'live'

    # FK: joints typed in degrees, the foot shown is the suite's FK.
    q_deg = [4.0, -3.0, -25.0, 50.0, -25.0, 3.0]
    for k, v in enumerate(q_deg):
        type_into(browser, f'fk-left-{k}', str(v))
    click(browser, '.hubo-fk-left')
    until(lambda: text(browser, '.hubo-fk-message'), lambda t: 'foot at' in t)
    shown = [float(value(browser, f'fk-{axis}')) for axis in 'xyz']
    T = frames.transform_from_dh_base(forward_kinematics('left', np.radians(q_deg)),
                                      registry.FRAME_BASE_LINK)
    np.testing.assert_allclose(shown, T[:3, 3], atol=1e-6)
    browser.save_screenshot(str(OUT / 'fk.png'))

    # IK: the joints shown (degrees, 2 decimals) reach the target.
    target = (0.1, -0.15, -1.1)
    browser.find_element('xpath', "//*[contains(@class, 'hubo-ik-leg')]//button[.='right']"
                         ).click()
    for axis, v in zip('xyz', target):
        type_into(browser, f'ik-{axis}', str(v))
    click(browser, '.hubo-ik-solve')
    until(lambda: text(browser, '.hubo-ik-message'), lambda t: t.startswith('robust'))
    q = np.radians([float(value(browser, f'ik-q-{k}')) for k in range(6)])
    T = frames.transform_from_dh_base(forward_kinematics('right', q), registry.FRAME_BASE_LINK)
    assert np.linalg.norm(T[:3, 3] - target) < 1e-3
    assert float(value(browser, 'ik-error')) < 1e-6
    browser.save_screenshot(str(OUT / 'ik.png'))

    # Refusals: the service's words for an unreachable target, the server's for a bad box.
    type_into(browser, 'ik-z', '-3.0')
    click(browser, '.hubo-ik-solve')
    message = until(lambda: browser.find_element('css selector', '.hubo-ik-message'),
                    lambda e: 'error' in e.get_attribute('class') and e.text)
    assert 'error' in message.get_attribute('class') and message.text
    browser.save_screenshot(str(OUT / 'ik_unreachable.png'))
    type_into(browser, 'ik-x', '0.1m')
    click(browser, '.hubo-ik-solve')
    assert until(lambda: text(browser, '.hubo-ik-message'),
                 lambda t: "x: '0.1m' is not a number" in t) == "x: '0.1m' is not a number"
    browser.save_screenshot(str(OUT / 'ik_malformed.png'))

    # Walk: the joint boxes change, the torque figures get data.
    click(browser, '.hubo-play-walk')
    assert until(lambda: text(browser, '.hubo-play-message'), lambda t: 'playing walk' in t)
    first = until(lambda: live_knee(browser), bool)
    assert until(lambda: live_knee(browser), lambda t: t != first) != first
    lengths = until(lambda: figure_points(browser, TORQUE_PANELS), lambda n: n and min(n) > 20)
    assert len(lengths) == 12 and min(lengths) > 20
    time.sleep(2.0)                                  # a few seconds of the figures
    browser.save_screenshot(str(OUT / 'walk.png'))

    # The dashboard process dies: the supervisor restarts it, the page reconnects by itself
    # (NiceGUI shows "connection lost", then reloads the page from the new server).
    client = browser.execute_script('return window.clientId')
    dashboard = run.child(registry.NODE_DASHBOARD)
    assert dashboard is not None
    dashboard.kill()
    popup = "return document.getElementById('popup').ariaHidden"
    assert until(lambda: browser.execute_script(popup), lambda v: v == 'false') == 'false'
    browser.save_screenshot(str(OUT / 'disconnected.png'))
    assert until(lambda: browser.execute_script('return window.clientId'),
                 lambda c: c and c != client, 60.0) != client
    assert until(lambda: text(browser, '.hubo-status'), lambda t: t == 'live', 60.0) == 'live'
    assert run.child(registry.NODE_DASHBOARD, not_pid=dashboard.pid) is not None
    assert math.isfinite(float(until(lambda: live_knee(browser), bool)))
    browser.save_screenshot(str(OUT / 'reconnected.png'))
