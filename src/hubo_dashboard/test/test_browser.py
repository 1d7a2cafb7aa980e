"""
The page in a real browser: Debian's chromium, headless, driven by chromedriver (selenium).

It connects and follows the streams; its own FK from the URDF puts the feet where the suite's
DH FK puts them; a bad number box is refused by the server with the field's name; it
reconnects by itself when the dashboard restarts. Needs ``apt install chromium
chromium-driver`` (scripts/bootstrap installs them as root); without them this test is skipped,
with the reason, except in CI, where it fails.
"""

import math
import threading
import time

from hubo_dashboard.inputs import fk_request
from hubo_dashboard.live import LiveState
from hubo_dashboard.testing import browser_missing, chromium, must_skip_browser_tests, until
from hubo_dashboard.web import DashboardServer
from hubo_description import frames, registry
from hubo_description.model import load_model
from hubo_description.urdf import robot_urdf
from hubo_kinematics.kinematics import forward_kinematics
import numpy as np
import pytest

MODEL = load_model()
Q = np.array([0.1, -0.05, -0.4, 0.8, -0.35, 0.05, -0.1, 0.05, 0.3, 0.6, -0.2, -0.05])
WAIT_S = 20.0

if must_skip_browser_tests():
    pytest.skip(browser_missing(), allow_module_level=True)


class Backend:
    """The node's side of the server, with a fed LiveState and FK answered from the core."""

    def __init__(self):
        self.live, self.sent = LiveState(), []

    def update(self, since):
        return self.live.update(since)

    def urdf(self):
        return robot_urdf(MODEL)

    def fk(self, payload):
        leg, q, frame = fk_request(payload)
        self.sent.append(q)
        T = frames.transform_from_dh_base(forward_kinematics(leg, q), registry.FRAME_BASE_LINK)
        return {'ok': True, 'message': 'fk', 'frame': 'base_link',
                'position': T[:3, 3].tolist()}


@pytest.fixture
def backend():
    backend, stop = Backend(), threading.Event()

    def feed():
        while not stop.is_set():
            t = time.time()
            backend.live.joint_state(t, MODEL.joint_names, Q)
            backend.live.sample('torques', t, MODEL.joint_names, np.sin(t + np.arange(12)))
            stop.wait(0.01)
    feeder = threading.Thread(target=feed, daemon=True)
    feeder.start()
    yield backend
    stop.set()
    feeder.join()


@pytest.fixture
def browser():
    with chromium() as driver:
        yield driver


def text_of(driver, element_id, predicate=bool):
    """Wait until the element's text satisfies ``predicate``; return it (last seen if not)."""
    return until(lambda: driver.find_element('id', element_id).text, predicate, WAIT_S)


def test_the_page_goes_live_and_draws_the_legs_from_the_urdf(backend, browser):
    server = DashboardServer('127.0.0.1', 0, backend, update_period=0.04).start()
    try:
        browser.get(server.url)
        assert text_of(browser, 'status', lambda t: t == 'live') == 'live'
        for name, q in zip(MODEL.joint_names, Q):
            shown = text_of(browser, f'live-{name}')
            assert float(shown) == pytest.approx(math.degrees(q), abs=0.006), name
        for k, side in enumerate(registry.LEGS):
            T = frames.transform_from_dh_base(forward_kinematics(side, Q[6 * k:6 * k + 6]),
                                              registry.FRAME_BASE_LINK)
            shown = text_of(browser, f'foot-{side}')
            xyz = [float(v) for v in shown.split(')')[0].strip('(').split(',')]
            np.testing.assert_allclose(xyz, T[:3, 3], atol=6e-5)
    finally:
        server.stop()


def test_a_bad_box_is_refused_and_a_good_one_sends_radians(backend, browser):
    server = DashboardServer('127.0.0.1', 0, backend, update_period=0.04).start()
    try:
        browser.get(server.url)
        text_of(browser, 'status', lambda t: t == 'live')
        box = browser.find_element('id', 'fk-left-0')
        box.clear()
        box.send_keys('abc')
        browser.find_element('id', 'fk-left').click()
        assert text_of(browser, 'fk-message') == "joint 1: 'abc' is not a number"
        assert backend.sent == []                            # nothing sent
        box.clear()
        box.send_keys('90')
        browser.find_element('id', 'fk-left').click()
        assert text_of(browser, 'fk-message', lambda t: t == 'fk') == 'fk'
        assert backend.sent[0][0] == pytest.approx(math.pi / 2)
        T = frames.transform_from_dh_base(forward_kinematics('left', backend.sent[0]),
                                          registry.FRAME_BASE_LINK)
        shown = [float(browser.find_element('id', f'fk-{axis}').get_attribute('value'))
                 for axis in 'xyz']
        np.testing.assert_allclose(shown, T[:3, 3], atol=1e-6)
    finally:
        server.stop()


def test_the_page_reconnects_when_the_dashboard_restarts(backend, browser):
    server = DashboardServer('127.0.0.1', 0, backend, update_period=0.04).start()
    port = server.server_address[1]
    browser.get(server.url)
    assert text_of(browser, 'status', lambda t: t == 'live') == 'live'
    server.stop()
    assert text_of(browser, 'status', lambda t: t != 'live') == 'reconnecting...'
    server = DashboardServer('127.0.0.1', port, backend, update_period=0.04).start()
    try:
        assert text_of(browser, 'status', lambda t: t == 'live') == 'live'
    finally:
        server.stop()
