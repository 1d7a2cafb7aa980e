"""
Test helpers of the dashboard (standard library; selenium only in :func:`chromium`).

``post_json`` calls the dashboard's JSON API, ``until`` polls what the page shows;
``chromium`` starts Debian's chromium headless under chromedriver, or says why it cannot: the
package tests and the system test of the whole suite drive the page with it. Browser tests
skip, with the reason, when the browser is missing, except in CI (``CI=true``), where they
fail.

``python -m hubo_dashboard.testing --port P`` serves the real page on a :class:`FakeSuite`
(no ROS): the package's web and browser tests run it as a process, since NiceGUI keeps one
app per process.
"""

import argparse
import contextlib
import json
import math
import os
import shutil
import signal
import socket
import threading
import time
import urllib.error
import urllib.request

from .settings import page_answers, STAMP_ROW

BROWSER = shutil.which('chromium') or shutil.which('chromium-browser')
DRIVER = shutil.which('chromedriver')


def free_port():
    """Return a TCP port of 127.0.0.1 that is free now (for a dashboard under test)."""
    with socket.socket() as sock:
        sock.bind(('127.0.0.1', 0))
        return sock.getsockname()[1]


def until(read, predicate, timeout=30.0):
    """Poll ``read()`` until ``predicate`` holds of it or ``timeout`` [s]; return the last read."""
    from hubo_common.testing import wait_for
    wait_for(lambda: predicate(read()), timeout)
    return read()


def post_json(url, body, timeout=30.0):
    """POST ``body`` (a JSON-able object, or bytes as they are); return (status, JSON reply)."""
    data = body if isinstance(body, bytes) else json.dumps(body).encode()
    request = urllib.request.Request(url, data=data, method='POST',
                                     headers={'Content-Type': 'application/json'})
    try:
        with urllib.request.urlopen(request, timeout=timeout) as reply:
            return reply.status, json.loads(reply.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())


@contextlib.contextmanager
def fake_dashboard(port=None, args=(), timeout=60.0):
    """
    Run ``python -m hubo_dashboard.testing`` on ``port`` (None: a free one); yield its Popen.

    The Popen has ``url``; ``output`` (stdout and stderr) once the block is left.
    """
    import subprocess
    import sys
    port = free_port() if port is None else port
    proc = subprocess.Popen([sys.executable, '-m', 'hubo_dashboard.testing', '--port', str(port),
                             *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    proc.url = f'http://127.0.0.1:{port}/'
    try:
        deadline = time.monotonic() + timeout
        while not page_answers(proc.url):
            assert proc.poll() is None, proc.communicate()[0]
            assert time.monotonic() < deadline, 'the fake dashboard did not come up'
            time.sleep(0.1)
        yield proc
    finally:
        if proc.poll() is None:
            proc.terminate()
        try:
            proc.output = proc.communicate(timeout=10)[0]
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.output = proc.communicate()[0]


def browser_missing():
    """Return why no browser test can run here (None: chromium and chromedriver are there)."""
    if BROWSER is None or DRIVER is None:
        return 'chromium and chromium-driver are not installed (apt; scripts/bootstrap as root)'
    return None


def must_skip_browser_tests():
    """Tell whether browser tests skip here: no browser, outside CI."""
    return browser_missing() is not None and os.environ.get('CI') != 'true'


def type_into(driver, element_id, text):
    """Replace the text of the page's box ``element_id`` by ``text``, as a user types it."""
    from selenium.webdriver.common.keys import Keys
    box = driver.find_element('id', element_id)
    box.send_keys(Keys.CONTROL, 'a')                # clear() is undone by the page's model
    box.send_keys(Keys.BACKSPACE)
    box.send_keys(text)


@contextlib.contextmanager
def chromium(width=1400, height=1100):
    """Yield a selenium WebDriver of headless chromium at ``width`` x ``height`` pixels."""
    reason = browser_missing()
    assert reason is None, reason
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    # No background networking: nothing but the page under test (loopback) is asked for.
    for arg in ('--headless', '--no-sandbox', '--disable-gpu', f'--window-size={width},{height}',
                '--disable-background-networking', '--disable-component-update',
                '--disable-sync', '--no-first-run', '--disable-default-apps'):
        options.add_argument(arg)
    options.binary_location = BROWSER
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    try:
        yield driver
    finally:
        driver.quit()


# Counters in the page: what a tab receives (NiceGUI's messages: the live table's updates, the
# 3D view's poses) and what it draws (the figure's ECharts 'finished' events, the 3D view's
# three.js renders).
_START_COUNTERS = """
const find = (cls) => getElement(document.querySelector(cls));
const c = window.hubo_counts = {table: 0, figures: 0, poses: 0, view: 0,
                                t0: performance.now()};
const table = document.querySelector('.hubo-live').id.slice(1);
const view_id = document.querySelector('.hubo-view').id.slice(1);
const poses = `return runMethod(${view_id}, "run_methods"`;
window.socket.on('update', (msg) => { if (table in msg) c.table += 1; });
window.socket.on('run_javascript', (msg) => { if (msg.code.startsWith(poses)) c.poses += 1; });
find('.hubo-figures').chart.on('finished', () => { c.figures += 1; });
const view = find('.hubo-view'), render = view.renderer.render.bind(view.renderer);
view.renderer.render = (...args) => { c.view += 1; return render(...args); };
"""
_READ_COUNTERS = """
const c = window.hubo_counts, s = (performance.now() - c.t0) / 1000;
return {table: c.table / s, figures: c.figures / s, poses: c.poses / s, view: c.view / s};
"""
_READ_TABLE = """
return [Date.now() / 1000, [...document.querySelectorAll('.hubo-live tbody tr')].map(
  row => [...row.querySelectorAll('td')].map(td => td.textContent))];
"""


def live_table(driver):
    """
    Return {row label: [left, right]} of the page's live table, read at one instant.

    In one script: the page replaces the table at each update, so that elements found by a
    query go stale before a next query reads them.
    """
    return {cells[0]: cells[1:] for cells in driver.execute_script(_READ_TABLE)[1] if cells}


_FIGURE_POINTS = """
const chart = getElement(document.querySelector(arguments[0]))?.chart;
const option = chart?.getOption();
if (!option?.series) return [];
return option.series.map(
  s => [s.xAxisIndex ?? 0, option.dataset[s.datasetIndex ?? 0].source.length]);
"""


def figure_points(driver, panels=None):
    """Return how many points each line of the page's figure draws now (in ``panels``)."""
    return [n for panel, n in driver.execute_script(_FIGURE_POINTS, '.hubo-figures')
            if panels is None or panel in panels]


def page_rates(driver, seconds, poll_s=0.2):
    """
    Measure the open page for ``seconds`` [s]: how often it updates and draws, how far behind.

    Returns per second the live table's updates received (``table``), the figure's redraws
    (``figures``), the 3D view's poses received (``poses``) and frames drawn (``view``), and
    the lag [s] of the
    joint state shown (browser clock minus the state's stamp, read every ``poll_s``):
    ``lag_p50``, ``lag_max`` and ``lag_growth`` (last second's median minus the first's).
    """
    driver.execute_script(_START_COUNTERS)
    lags, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        now, rows = driver.execute_script(_READ_TABLE)
        stamp = next((cells[1] for cells in rows if cells and cells[0] == STAMP_ROW), '')
        if stamp:
            lags.append(now - float(stamp))
        time.sleep(poll_s)
    rates = driver.execute_script(_READ_COUNTERS)
    if not lags:
        return {**rates, 'lag_p50': math.inf, 'lag_max': math.inf, 'lag_growth': math.inf}
    ordered, per_s = sorted(lags), max(1, round(1.0 / poll_s))
    head, tail = sorted(lags[:per_s]), sorted(lags[-per_s:])
    return {**rates, 'lag_p50': ordered[len(ordered) // 2], 'lag_max': ordered[-1],
            'lag_growth': tail[len(tail) // 2] - head[len(head) // 2]}


class FakeSuite:
    """
    The node's side of the server without ROS: a LiveState fed at 100 Hz, calls answered here.

    The joints hold :data:`FAKE_Q` [rad]; the torques are sines. ``fk`` answers with the core's
    DH FK of what passed validation and counts the calls that were sent (``fake fk #n``);
    ``ik`` fails as a broken service would; ``play`` and ``disturb`` say what they got.
    """

    def __init__(self, urdf_after=0.0, rate_hz=100.0):
        """Publish the URDF ``urdf_after`` [s] after the start."""
        from hubo_description.model import load_model
        from .live import LiveState
        self.model, self.live, self.sent = load_model(), LiveState(), 0
        self._urdf_at = time.monotonic() + urdf_after
        self._stop = threading.Event()
        self._period = 1.0 / rate_hz
        threading.Thread(target=self._feed, daemon=True).start()

    def _feed(self):
        names = list(self.model.joint_names)
        hips = ['l_hip_roll', 'l_hip_pitch']
        while not self._stop.wait(self._period):
            t = time.time()
            self.live.joint_state(t, names, FAKE_Q)
            self.live.sample('torques', t, names, [10.0 * math.sin(t + k) for k in range(12)])
            self.live.sample('vibration_state', t, hips, [0.01 * math.sin(3 * t), 0.0])
            self.live.sample('vibration_open_loop', t, hips, [0.02 * math.sin(3 * t), 0.0])

    def latest(self):
        """Return the latest joint state (:meth:`LiveState.latest`)."""
        return self.live.latest()

    def update(self, since):
        """Return what is new for a tab (:meth:`LiveState.update`)."""
        return self.live.update(since)

    def urdf(self):
        """Return the URDF once ``urdf_after`` has passed (None before)."""
        from hubo_description.urdf import robot_urdf
        return robot_urdf(self.model) if time.monotonic() >= self._urdf_at else None

    def fk(self, payload):
        """Foot position [m] in base_link by the core's FK of the validated joints."""
        from hubo_description import frames, registry
        from hubo_kinematics.kinematics import forward_kinematics
        from .inputs import fk_request
        leg, q, _ = fk_request(payload)
        self.sent += 1
        T = frames.transform_from_dh_base(forward_kinematics(leg, q), registry.FRAME_BASE_LINK)
        return {'ok': True, 'message': f'fake fk #{self.sent}', 'frame': 'base_link',
                'position': T[:3, 3].tolist(), 'q_rad': q}

    def ik(self, payload):
        """Fail as a service whose solver raised would."""
        from .inputs import ik_request
        ik_request(payload)
        raise RuntimeError('solver exploded')

    def play(self, payload):
        """Say which motion was asked for."""
        from .inputs import play_request
        motion, loop, speed = play_request(payload)
        return {'ok': True, 'message': f'fake playing {motion} (loop {loop}, speed {speed:g})'}

    def disturb(self, payload):
        """Say which disturbance was asked for."""
        from .inputs import disturbance_request
        axis, kind, magnitude = disturbance_request(payload)
        return {'ok': True, 'message': f'fake {kind} {magnitude:g} on {axis or "both"}'}


FAKE_Q = (0.1, -0.05, -0.4, 0.8, -0.35, 0.05, -0.1, 0.05, 0.3, 0.6, -0.2, -0.05)
"""The fake suite's joint positions [rad], in the model's joint order."""


def main(argv=None):
    """Serve the page on a :class:`FakeSuite` until SIGTERM or SIGINT."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--port', type=int, default=0)
    parser.add_argument('--urdf-after', type=float, default=0.0)
    parser.add_argument('--rates', type=float, nargs=3, default=(25.0, 30.0, 25.0),
                        help='of the live table, the 3D view and the figures [Hz]')
    args = parser.parse_args(argv)
    from .web import DashboardServer
    suite = FakeSuite(args.urdf_after)
    server = DashboardServer('127.0.0.1', args.port, suite, suite,
                             [1.0 / rate for rate in args.rates])
    stop = threading.Event()
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.set())
    server.start()
    print(f'fake dashboard {server.url}', flush=True)
    stop.wait()
    server.stop()


if __name__ == '__main__':
    main()
