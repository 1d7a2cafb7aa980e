"""
The page in a real browser on a fake suite: Debian's chromium, headless, under chromedriver.

The page goes live and shows the suite's joints and the feet where the DH FK puts them (the
3D view's model is the URDF's, read by pinocchio); a bad number box is refused by the server
with the field's name and nothing is sent; two tabs at once each update at least 20 times a
second; the page reconnects by itself when the dashboard restarts. Needs ``apt install
chromium chromium-driver`` (scripts/bootstrap installs them as root); without them this test is
skipped, with the reason, except in CI, where it fails.
"""

import math
import time

from hubo_dashboard.testing import (browser_missing, chromium, fake_dashboard, FAKE_Q,
                                    figure_points, free_port, live_table,
                                    must_skip_browser_tests, type_into, until)
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pytest

MODEL = load_model()
WAIT_S = 30.0
TORQUE_PANELS = (0, 1)     # the figure's plots of the left and right leg torques

if must_skip_browser_tests():
    pytest.skip(browser_missing(), allow_module_level=True)


@pytest.fixture(scope='module')
def browser():
    with chromium() as driver:
        yield driver


@pytest.fixture(scope='module')
def dashboard():
    with fake_dashboard() as proc:
        yield proc
    assert 'Traceback' not in proc.output, proc.output


def text(driver, css):
    return driver.find_element('css selector', css).text


def open_live(driver, url):
    driver.get(url)
    assert until(lambda: text(driver, '.hubo-status'), lambda t: t == 'live', WAIT_S) == 'live'


def test_the_page_shows_the_joints_and_the_feet_of_the_suite(dashboard, browser):
    open_live(browser, dashboard.url)
    rows = until(lambda: live_table(browser), lambda r: r.get('hip_yaw [deg]', [''])[0], WAIT_S)
    for k, leg in enumerate(registry.LEGS):
        model = MODEL.leg(leg)
        q = np.asarray(FAKE_Q[6 * k:6 * k + 6])
        for j, name in enumerate(model.joint_names):
            shown = rows[name.removeprefix(model.prefix) + ' [deg]'][k]
            assert float(shown) == pytest.approx(math.degrees(q[j]), abs=0.006), name
        T = frames.transform_from_dh_base(forward_kinematics(leg, q), registry.FRAME_BASE_LINK)
        feet = [float(rows[f'foot {axis} [m] (base_link)'][k]) for axis in 'xyz']
        np.testing.assert_allclose(feet, T[:3, 3], atol=6e-5)
    # The figures draw the streams.
    lengths = until(lambda: figure_points(browser, TORQUE_PANELS),
                    lambda n: len(n) == 12 and min(n) > 20, WAIT_S)
    assert len(lengths) == 12 and min(lengths) > 20


def test_a_bad_box_is_refused_and_a_good_one_sends_radians(dashboard, browser):
    open_live(browser, dashboard.url)
    browser.find_element('css selector', '.hubo-fk-left').click()
    first = until(lambda: text(browser, '.hubo-fk-message'), lambda t: '#' in t, WAIT_S)
    sent = int(first.split('#')[1])
    type_into(browser, 'fk-left-0', 'abc')
    browser.find_element('css selector', '.hubo-fk-left').click()
    message = until(lambda: browser.find_element('css selector', '.hubo-fk-message'),
                    lambda e: 'not a number' in e.text, WAIT_S)
    assert message.text == "joint 1: 'abc' is not a number"
    assert 'error' in message.get_attribute('class')
    type_into(browser, 'fk-left-0', '90')
    type_into(browser, 'fk-left-3', '40')
    browser.find_element('css selector', '.hubo-fk-left').click()
    assert until(lambda: text(browser, '.hubo-fk-message'), lambda t: t != message.text,
                 WAIT_S) == f'fake fk #{sent + 1}'             # the refused click sent nothing
    q = np.radians([90.0, 0.0, 0.0, 40.0, -30.0, 0.0])
    T = frames.transform_from_dh_base(forward_kinematics('left', q), registry.FRAME_BASE_LINK)
    shown = [float(browser.find_element('id', f'fk-{axis}').get_attribute('value'))
             for axis in 'xyz']
    np.testing.assert_allclose(shown, T[:3, 3], atol=1e-6)
    # A failing service reads as its error; the other panels say what was sent.
    browser.find_element('css selector', '.hubo-ik-solve').click()
    assert 'solver exploded' in until(lambda: text(browser, '.hubo-ik-message'), bool, WAIT_S)
    type_into(browser, 'play-speed', 'fast')
    browser.find_element('css selector', '.hubo-play-walk').click()
    assert until(lambda: text(browser, '.hubo-play-message'), bool,
                 WAIT_S) == "speed: 'fast' is not a number"


# Two windows: three pages drawing in software on this machine's two cores overload the
# browser until a tab's connection times out (bench/dashboard measures what a page costs).
TABS = 2
# Counts the live table's updates that reach the page: NiceGUI's "update" messages for it.
START_COUNTING = """
const id = document.querySelector('.hubo-live').id.slice(1);
window.hubo_updates = 0;
window.socket.on('update', (msg) => { if (id in msg) window.hubo_updates += 1; });
"""


@pytest.fixture(scope='module')
def light_dashboard():
    """Serve the fake suite's page drawing the 3D view and the figures once a second."""
    with fake_dashboard(args=['--rates', '25', '1', '1']) as proc:
        yield proc
    assert 'Traceback' not in proc.output, proc.output


def test_two_tabs_at_once_each_update_20_times_a_second(light_dashboard, browser):
    """
    The server feeds each of two tabs at the update rate (the live table, 25 a second).

    The tabs draw little here: two windows drawing at the default rates in software, beside the
    rest of a CI run on two cores, starved one window's page of CPU (0 updates read in 4.6 s).
    What drawing costs a browser is bench/dashboard's to measure.
    """
    dashboard = light_dashboard
    open_live(browser, dashboard.url)
    first = browser.current_window_handle
    tabs = [first]
    for _ in range(TABS - 1):
        browser.switch_to.new_window('window')
        open_live(browser, dashboard.url)
        tabs.append(browser.current_window_handle)
    try:
        for tab in tabs:
            browser.switch_to.window(tab)
            browser.execute_script(START_COUNTING)
        start = time.monotonic()
        time.sleep(3.0)
        counts = []
        for tab in tabs:
            browser.switch_to.window(tab)
            counts.append(browser.execute_script('return window.hubo_updates'))
        seconds = time.monotonic() - start
        assert min(counts) >= 20 * 3.0, (counts, seconds)     # each of them, the same 3 s
    finally:
        for tab in tabs[1:]:
            browser.switch_to.window(tab)
            browser.close()
        browser.switch_to.window(first)


def test_the_page_reconnects_when_the_dashboard_restarts(browser):
    port = free_port()
    with fake_dashboard(port) as first:
        open_live(browser, first.url)
        client = browser.execute_script('return window.clientId')
        first.kill()
        assert until(lambda: browser.execute_script(
            "return document.getElementById('popup').ariaHidden"), lambda v: v == 'false',
            WAIT_S) == 'false'                                # "connection lost"
        time.sleep(1.0)
    with fake_dashboard(port) as second:
        assert until(lambda: browser.execute_script('return window.clientId'),
                     lambda c: c and c != client, WAIT_S) != client   # the page reloaded
        assert until(lambda: text(browser, '.hubo-status'), lambda t: t == 'live',
                     WAIT_S) == 'live'
        assert second.poll() is None
