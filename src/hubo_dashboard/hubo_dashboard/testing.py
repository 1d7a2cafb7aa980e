"""
Test helpers of the dashboard (standard library; selenium only in :func:`chromium`).

``post_json`` calls the page's JSON API as the page does, ``until`` polls what the page
shows; ``chromium`` starts Debian's chromium headless under chromedriver, or says why it
cannot: the package tests and the system test of the whole suite drive the page with it.
Browser tests skip, with the reason, when the browser is missing, except in CI
(``CI=true``), where they fail.
"""

import contextlib
import json
import os
import shutil
import socket
import urllib.error
import urllib.request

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


def browser_missing():
    """Return why no browser test can run here (None: chromium and chromedriver are there)."""
    if BROWSER is None or DRIVER is None:
        return 'chromium and chromium-driver are not installed (apt; scripts/bootstrap as root)'
    return None


def must_skip_browser_tests():
    """Tell whether browser tests skip here: no browser, outside CI."""
    return browser_missing() is not None and os.environ.get('CI') != 'true'


@contextlib.contextmanager
def chromium(width=1400, height=1100):
    """Yield a selenium WebDriver of headless chromium at ``width`` x ``height`` pixels."""
    reason = browser_missing()
    assert reason is None, reason
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    for arg in ('--headless', '--no-sandbox', '--disable-gpu', f'--window-size={width},{height}'):
        options.add_argument(arg)
    options.binary_location = BROWSER
    driver = webdriver.Chrome(options=options, service=Service(DRIVER))
    try:
        yield driver
    finally:
        driver.quit()
